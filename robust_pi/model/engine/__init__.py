"""The compiled plant engine (numba): layout of the flat arrays, the right-hand side, the ROS2
integrator, one firmware period, the batch kernel, the packer from params.py, and an independent
scipy reference integrator. Call it through ``robust_pi.model.experiments``.

Not modelled (documented limits): motor inductance (electrics quasi-static), roller-gap ripple
and effective-radius variation, the DLPF's exact (undocumented) filter structure (it is modelled as a
first-order low-pass at its configured bandwidth: sensors.py), DMP start-up wander, suspension / vertical dynamics (normal loads are quasi-static), current
limits of the motor driver. (The gyro bias random walk is modelled: SensorParams.gyro_bias_walk.)

Maintenance: numba's on-disk cache (``cache=True``) is keyed by each function's own source file,
so editing a jitted helper (physics.py, ros2.py, ...) does not invalidate the cached callers in
other files (kernel.py, control.py). After editing the engine, delete the ``*.nbi`` / ``*.nbc``
files under ``robust_pi/model/**/__pycache__``. A fresh install has no stale cache.
"""
