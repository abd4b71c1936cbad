"""Stable API of the nonlinear plant: closed-loop manoeuvres, open-loop yaw experiments, metrics.

All arrays are recorded at the control instants t_k = k T_c (k = 0..steps-1), before the
firmware's output for period k takes effect on the plant state. Angles in rad, the metrics in
degrees as their names say.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robust_pi.errors import BadInputError
from robust_pi.model.engine import layout as L
from robust_pi.model.engine.kernel import run_batch, run_one
from robust_pi.model.engine.pack import Packed, pack
from robust_pi.model.engine import precompile
from robust_pi.model.metrics import heading_metrics
from robust_pi.model.params import (FirmwareParams, FloorMap, IntegratorOptions, ManoeuvreSpec,
                                    PlantParams, Profile, SensorParams)
from robust_pi.model.noise_streams import run_noise
from robust_pi.model.sensors import gyro_noise


@dataclass(frozen=True, kw_only=True)
class Trajectory:
    """Recorded runs. Per-run arrays are (batch, steps); per-wheel ones (batch, steps, 4).

    ``heading_output`` is the yaw-rate correction u (rad/s) added to the yaw-rate command (the
    heading PI's -value plus any external input, through the heading filter F(z) when one is given); ``psi_measured`` the yaw the firmware used;
    ``duty`` the commanded PWM duty round(value)/levels (before a motor-weakness factor);
    ``pwm_saturated`` any wheel's speed PI clipped, ``heading_saturated`` the heading PI clipped;
    ``status`` 0 completed, 1 stopped on a non-finite state (its remaining samples are NaN).
    """

    t: np.ndarray
    X: np.ndarray
    Y: np.ndarray
    psi_true: np.ndarray
    psi_measured: np.ndarray
    yaw_rate: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    wheel_speed: np.ndarray
    duty: np.ndarray
    pwm_saturated: np.ndarray
    heading_saturated: np.ndarray
    heading_output: np.ndarray
    heading_setpoint: np.ndarray
    command: np.ndarray
    status: np.ndarray

    @property
    def batch(self) -> int:
        return self.X.shape[0]


def _run(packed: Packed, noise: np.ndarray, u_ext: np.ndarray, heading_on: bool,
         options: IntegratorOptions) -> Trajectory:
    nb, steps = packed.par.shape[0], packed.t.size
    if options.substeps < 1:
        raise BadInputError("must be >= 1", source="engine inputs", key="substeps")
    out = np.empty((nb, steps, L.NOUT))
    flags = np.zeros((nb, steps, L.NFLAG), dtype=np.bool_)
    status = np.zeros(nb, dtype=np.int64)
    args = (packed.geo, packed.mask)
    precompile.wait()   # a background compile of the kernels, if one runs, fills the cache first
    if nb == 1:  # no thread pool for a single run
        status[0] = run_one(packed.par[0], packed.lat[0], *args, packed.mup[0], packed.cmd,
                            u_ext[0], packed.weak, packed.unload, noise[0], bool(heading_on),
                            int(options.substeps), out[0], flags[0], packed.stages, packed.stages_on,
                            *packed.schedule, packed.schedule_on)
    else:
        run_batch(packed.par, packed.lat, *args, packed.mup, packed.cmd, u_ext, packed.weak,
                  packed.unload, noise, bool(heading_on), int(options.substeps), out, flags,
                  status, packed.stages, packed.stages_on, *packed.schedule, packed.schedule_on)
    return Trajectory(
        t=packed.t, X=out[..., L.OX], Y=out[..., L.OY], psi_true=out[..., L.OPSI],
        psi_measured=out[..., L.OPSIM], yaw_rate=out[..., L.OWZ], vx=out[..., L.OVX],
        vy=out[..., L.OVY], wheel_speed=out[..., L.OW0:L.OW0 + 4],
        duty=out[..., L.OD0:L.OD0 + 4], pwm_saturated=flags[..., L.FPWMSAT],
        heading_saturated=flags[..., L.FHSAT], heading_output=out[..., L.OU],
        heading_setpoint=packed.cmd[:, 3].copy(), command=packed.cmd[:, :3].copy(),
        status=status)


def simulate(plant: PlantParams, firmware: FirmwareParams, sensors: SensorParams,
             floor: FloorMap, manoeuvre: ManoeuvreSpec, *, seed: int, batch: int | None = None,
             first_run: int | None = None, options: IntegratorOptions | None = None,
             noise_rows: tuple[int, np.ndarray] | None = None) -> Trajectory:
    """Closed-loop manoeuvre (heading PI as ``firmware.heading_enabled`` says) for a batch.

    The batch size is that of the array-valued parameters (or ``batch`` to repeat scalar ones,
    e.g. for gyro-noise Monte Carlo). Gyro noise: with ``first_run`` an index, row i is run
    ``first_run + i`` of the job seeded ``seed`` and gets that run's own stream
    (robust_pi.model.noise_streams), so its result depends on its parameters, ``seed`` and its
    run index only, not on the batch it is part of; with ``first_run`` None, the batch's one
    stream ``sensors.gyro_noise(seed, batch, steps)`` (deterministic for a given seed and batch
    size; what the tune validation, robust_pi.validation.outcome, and its benchmarks use).
    ``noise_rows = (n, rows)`` (with ``first_run`` None): run j gets row ``rows[j]`` of the noise a
    batch of n runs with this seed gets, e.g. so that several gain sets in one batch see the same noise.
    """
    packed = pack(plant, firmware, sensors, floor, manoeuvre, batch)
    nb, steps = packed.par.shape[0], packed.t.size
    if first_run is not None:
        noise = run_noise(seed, first_run, nb, steps)
    elif noise_rows is None:
        noise = gyro_noise(seed, nb, steps)
    else:
        n, rows = noise_rows
        rows = np.asarray(rows, dtype=np.int64)
        if rows.shape != (nb,) or rows.min() < 0 or rows.max() >= n:
            raise BadInputError(f"need {nb} row indices in [0, {n}), got shape {rows.shape}",
                                source="engine inputs", key="noise_rows")
        noise = np.ascontiguousarray(gyro_noise(seed, n, steps)[rows])
    return _run(packed, noise, np.zeros((nb, steps)), firmware.heading_enabled, options or IntegratorOptions())


def open_loop_yaw_experiment(plant: PlantParams, firmware: FirmwareParams,
                             sensors: SensorParams, floor: FloorMap, *, cruise_vx: float,
                             u_sequence: np.ndarray, duration: float, seed: int,
                             batch: int | None = None,
                             options: IntegratorOptions | None = None) -> Trajectory:
    """Heading PI off; yaw-rate correction ``u_sequence`` (rad/s, one value per control period,
    (steps,) or (batch, steps)) added to the yaw-rate command while cruising at ``cruise_vx``
    (commanded from t = 0 as a step). For identifying the plant from u to ``psi_measured``.
    The gyro noise is the batch stream ``sensors.gyro_noise(seed, batch, steps)`` (the identified
    plants, and the gains tuned on them, are defined by that realisation).
    """
    spec = ManoeuvreSpec(name="open-loop-yaw", duration=duration,
                         vx=Profile.constant(cruise_vx))
    packed = pack(plant, firmware, sensors, floor, spec, batch)
    nb, steps = packed.par.shape[0], packed.t.size
    u = np.asarray(u_sequence, dtype=float)
    if u.shape not in ((steps,), (nb, steps)):
        raise BadInputError(f"shape {u.shape}, expected ({steps},) or ({nb}, {steps})",
                            source="engine inputs", key="u_sequence")
    u_ext = np.ascontiguousarray(np.broadcast_to(u, (nb, steps)))
    return _run(packed, gyro_noise(seed, nb, steps), u_ext, False, options or IntegratorOptions())


def metrics(trajectory: Trajectory, manoeuvre: ManoeuvreSpec) -> list[dict]:
    """Per-run metrics (list of dicts, one per run); definitions in robust_pi.model.metrics."""
    return heading_metrics(trajectory, manoeuvre)
