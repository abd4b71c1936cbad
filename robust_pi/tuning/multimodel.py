"""Multi-model H∞ tuning of the PI over the parameter corners (objective "multi-model-hinf").

    min over (Kp, Ki)  max over corners i  ‖[W_p P_i S_i; W_u T_i]‖∞     (from the slip disturbance d)

with the complex block Δ_c = 0 (MATLAB systune's multi-model form; Apkarian & Noll 2006). The
peak over a frequency grid is minimised by Nelder–Mead over log gains subject to closed-loop
stability of every corner (``stability``); the returned γ is then the H∞ norm of each corner's
closed loop by the Bruinsma–Steinbuch level-set method (robust_pi.synthesis.hamiltonian, the upper
end of its bracket, relative width 2e-10), not the grid value. (python-control ``norm`` returned
inf with a warning once the performance weight had a pole at s = -0.002: z = 0.99999 is "close to
the unit circle" for its check, though the loop is stable.) A multi-model design says nothing about plants between the corners or the
unmodelled dynamics: that is what the robust-performance μ objective and the certificate add.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
import scipy.optimize

from robust_pi.tuning.freqdata import closed_loop_response, frequency_data
from robust_pi.tuning.genplant import lower_lft, pi_controller


@dataclass(frozen=True, kw_only=True)
class MultiModelResult:
    kp: float
    ki: float
    gamma: float                 # exact max over corners of the H∞ norm
    gamma_grid: float            # design value on the grid


def corner_plants(problem) -> list[control.StateSpace]:
    """Generalised plants [d; u] → [z_p; z_u; e] for every corner (Δ channels removed)."""
    out = []
    for corner in problem.loop.corners:
        from robust_pi.tuning.genplant import build_generalised_plant
        from robust_pi.tuning.loop import UncertainLoop

        single = UncertainLoop(lft=_with_dummy_delta(corner), blk=((1, 1),), names=("none",), corners=(corner,),
                               nominal=corner, period=problem.loop.period)
        w = problem.formulation.weights
        g = build_generalised_plant(single, w.performance, w.effort).system
        out.append(control.ss(g.A, g.B[:, 1:], g.C[1:, :], g.D[1:, 1:], g.dt))
    return out


def multimodel_hinf(problem, *, seed: int) -> MultiModelResult:
    """See the module docstring; starts from the baseline PI and seeded stabilising draws."""
    plants = corner_plants(problem)
    fds = [frequency_data(p, problem.omega, problem.loop.period) for p in plants]
    c = problem.formulation.controller
    lo, hi = np.log([c.kp_range[0], c.ki_range[0]]), np.log([c.kp_range[1], c.ki_range[1]])

    def f(x):
        if np.any(x < lo) or np.any(x > hi) or not problem.stable(*np.exp(x)):
            return np.inf
        return max(float(np.max(np.linalg.norm(closed_loop_response(fd, *np.exp(x))[:, :, 0], axis=1))) for fd in fds)

    rng = np.random.default_rng(seed)
    starts = [np.log(problem.baseline)] + [rng.uniform(lo, hi) for _ in range(problem.formulation.solver.restarts)]
    best = None
    for x0 in starts:
        if not np.isfinite(f(x0)):
            continue
        res = scipy.optimize.minimize(f, x0, method="Nelder-Mead", options={"xatol": 1e-6, "fatol": 1e-9, "maxfev": 400})
        if best is None or res.fun < best.fun:
            best = res
    kp, ki = (float(v) for v in np.exp(best.x))
    return MultiModelResult(kp=kp, ki=ki, gamma=exact_gamma(plants, kp, ki, problem.loop.period), gamma_grid=float(best.fun))


def exact_gamma(plants, kp: float, ki: float, period: float) -> float:
    """max over plants of the H∞ norm of the PI-closed loop (upper end of the Bruinsma–Steinbuch bracket)."""
    from robust_pi.synthesis.hamiltonian import hinf_norm_bs

    loops = [lower_lft(p, pi_controller(kp, ki, period), n_meas=1, n_ctrl=1) for p in plants]
    return max(hinf_norm_bs(cl.A, cl.B, cl.C, cl.D, dt=period).upper for cl in loops)


def _with_dummy_delta(plant: control.StateSpace) -> control.StateSpace:
    """The plant with one inert Δ channel (zero gain in and out), so the generalised-plant
    assembly can be reused unchanged."""
    A, B, C, D = (np.asarray(x, dtype=float) for x in (plant.A, plant.B, plant.C, plant.D))
    n = A.shape[0]
    return control.ss(A, np.hstack([np.zeros((n, 1)), B]), np.vstack([np.zeros((1, n)), C]),
                      np.block([[np.zeros((1, 1)), np.zeros((1, 1))], [np.zeros((1, 1)), D]]), plant.dt)
