r"""The batch kernel: every run of a batch, control period by control period, in parallel.

For each run: start at rest at the origin; for k = 0..steps-1
run the firmware at t_k (control.py), record, then integrate the plant over [t_k, t_k + T_c] with
``substeps`` ROS2 steps of h = T_c / substeps (ros2.py), so every ZOH discontinuity falls on a
step boundary; after each step the gyro's low-pass state follows (sensors.dlpf_step). A run whose state becomes non-finite is stopped, its remaining outputs are NaN
and its status is 1 (0 = completed).

The runs of a batch are independent, so ``run_batch`` hands them to ``numba.get_num_threads()``
Python threads, each calling the compiled ``run_one``, which releases the GIL (``nogil=True``).
Every run is the same compiled code on the same inputs as a single run, so a batch gives the bits
its runs give one at a time. (A ``parallel=True`` ``prange`` kernel would do the same work, but
compiling its parallel wrapper adds about a quarter to the engine's one-time compile,
benchmarks/README.md "First run of the main job".)
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numba
import numpy as np
from numba import njit

from robust_pi.model.engine import layout as L
from robust_pi.model.engine.control import control_update, init_firmware
from robust_pi.model.engine.ros2 import ros2_step
from robust_pi.model.sensors import dlpf_step


@njit(cache=True, nogil=True)
def run_one(par, lat, geo, mask, mup, cmd, u_ext, weak, unload, noise, heading_on, substeps,
            out, flags, stages, stages_on, axes, tables, sched_on):
    """Simulate one run into out (steps, NOUT) and flags (steps, NFLAG); returns its status.

    ``stages``/``stages_on``: the optional heading filter and controller, ``axes``, ``tables``,
    ``sched_on`` the optional gain schedule (control.control_update)."""
    steps = cmd.shape[0]
    y = np.zeros(L.NSTATE)
    fw = np.zeros(L.NFW)
    hold = np.zeros(L.NHOLD)
    normal = np.zeros(4)
    yaw_hist = np.zeros(steps)
    vec = np.zeros((6, L.NSTATE))
    mat = np.zeros((2, L.NVEL, L.NVEL))
    small = np.zeros((3, L.NVEL))
    tmp = np.zeros((3, 4))
    lx = np.zeros((L.NLTI, max(stages[0].shape[0], stages[1].shape[0])))
    h = par[L.TC] / substeps
    init_firmware(y, par, fw)
    for k in range(steps):
        control_update(k, y, par, lat, fw, yaw_hist, noise[k], cmd[k], u_ext[k], weak[k],
                       unload[k], heading_on, hold, normal, geo, mask, mup, vec, mat, tmp,
                       out[k], flags[k], stages, stages_on, lx, axes, tables, sched_on)
        for _ in range(substeps):
            w0 = y[L.WZ]
            ros2_step(y, h, par, hold, normal, geo, mask, mup, vec, mat, small)
            fw[L.FGYRO] = dlpf_step(fw[L.FGYRO], w0, y[L.WZ], h, par[L.GTAUF])
        if not np.all(np.isfinite(y)):
            out[k + 1:, :] = np.nan
            return 1
    return 0


def run_batch(par, lat, geo, mask, mup, cmd, u_ext, weak, unload, noise, heading_on, substeps,
              out, flags, status, stages, stages_on, axes, tables, sched_on):
    """All runs: par (B, NPAR), lat (B,) float samples, mup (B, P), u_ext (B, steps), noise (B, steps, NNOISE);
    run j writes out[j], flags[j] and status[j] (module docstring: one thread per numba thread)."""
    def one(j):
        status[j] = run_one(par[j], lat[j], geo, mask, mup[j], cmd, u_ext[j], weak, unload,
                            noise[j], heading_on, substeps, out[j], flags[j], stages, stages_on,
                            axes, tables, sched_on)

    workers = max(1, min(numba.get_num_threads(), par.shape[0]))
    if workers == 1:
        for j in range(par.shape[0]):
            one(j)
        return
    with ThreadPoolExecutor(max_workers=workers) as pool:
        for _ in pool.map(one, range(par.shape[0])):
            pass
