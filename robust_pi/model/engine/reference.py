"""Independent integration of the same model with scipy's ``solve_ivp``, one control period at a time.

Used as the accuracy reference (tight tolerances) in the tests and as the speed baseline of
benchmarks/bench_plant.py. The firmware step (control.py) and the right-hand side (physics.py)
are the engine's own functions; only the integrator differs: scipy's adaptive implicit Radau IIA
(order 5) or LSODA, restarted at every control instant so each ZOH discontinuity is a segment
boundary. The gyro's low-pass state (sensors.dlpf_step in the kernel) is here one more ODE state,
tau_f w_f' = w_z - w_f, integrated with the plant. One run at a time (no batch), returning the
same outputs as the kernel.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from robust_pi.errors import NumericalFailure
from robust_pi.model.engine import layout as L
from robust_pi.model.engine.control import control_update, init_firmware
from robust_pi.model.engine.pack import Packed
from robust_pi.model.engine.physics import floor_mu, rhs


def _segment_rhs(packed: Packed, j: int, hold: np.ndarray, normal: np.ndarray):
    """f of the augmented state [y, w_f] (the last entry the gyro's low-pass state)."""
    par, mup = packed.par[j], packed.mup[j]
    mu, dy, damp = np.zeros(4), np.zeros(L.NSTATE), np.zeros((L.NVEL, L.NVEL))
    tau_f = par[L.GTAUF]

    def f(_t, x):
        y = x[:L.NSTATE]
        floor_mu(y, par, packed.geo, packed.mask, mup, mu)
        rhs(y, par, hold, normal, mu, dy, damp, False)
        rate = (y[L.WZ] - x[L.NSTATE]) / tau_f if tau_f > 0 else 0.0
        return np.append(dy, rate)

    return f


def run_reference(packed: Packed, j: int, noise: np.ndarray, u_ext: np.ndarray, heading_on: bool,
                  *, method: str = "Radau", rtol: float = 1e-8, atol: float = 1e-10):
    """Run j of a packed batch with solve_ivp; noise (steps, NNOISE) as sensors.gyro_noise(...)[j].

    Returns (out (steps, NOUT), flags (steps, NFLAG))."""
    par, steps = packed.par[j], packed.t.size
    y, fw, hold = np.zeros(L.NSTATE), np.zeros(L.NFW), np.zeros(L.NHOLD)
    normal, yaw_hist = np.zeros(4), np.zeros(steps)
    vec, mat, tmp = np.zeros((6, L.NSTATE)), np.zeros((2, L.NVEL, L.NVEL)), np.zeros((3, 4))
    lx = np.zeros((L.NLTI, max(s.shape[0] for s in packed.stages)))
    out, flags = np.empty((steps, L.NOUT)), np.zeros((steps, L.NFLAG), dtype=np.bool_)
    init_firmware(y, par, fw)
    f = _segment_rhs(packed, j, hold, normal)
    t_c = par[L.TC]
    for k in range(steps):
        control_update(k, y, par, packed.lat[j], fw, yaw_hist, noise[k], packed.cmd[k], u_ext[k],
                       packed.weak[k], packed.unload[k], heading_on, hold, normal, packed.geo,
                       packed.mask, packed.mup[j], vec, mat, tmp, out[k], flags[k], packed.stages,
                       packed.stages_on, lx, *packed.schedule, packed.schedule_on)
        sol = solve_ivp(f, (0.0, t_c), np.append(y, fw[L.FGYRO]), method=method, rtol=rtol, atol=atol)
        if not sol.success:
            raise NumericalFailure("reference solve_ivp", sol.message, "loosen rtol/atol")
        y = sol.y[:L.NSTATE, -1].copy()
        fw[L.FGYRO] = sol.y[L.NSTATE, -1] if par[L.GTAUF] > 0 else y[L.WZ]
    return out, flags
