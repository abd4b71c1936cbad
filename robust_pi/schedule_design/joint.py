r"""Joint design of all cells of a gain schedule (a formulation's ``[schedule.joint]``), with CasADi / IPOPT.

Unknowns: x_c = (log Kp_c, log Ki_c) for every node c = (i, j) of the grid over (|e_y|, |Δe_y|).
Each cell's frozen-point robust objective is the ``robust-stability-max-kp`` one (robust_pi.tuning.migo:
as much gain as robust stability of the identified set allows) with that cell's own uncertainty: the
cell's correction amplitude U_c = Kp_c b_i (b_i its |e_y| breakpoint) meets the output clamp, PWM
saturation and the traction limit, which multiply the loop gain by an unknown κ ∈ [κ_lo(U_c), κ_hi(U_c)]
measured on the model (gain_curve.py). A static factor κ at the plant input is the same loop as the
PI with gains (κ Kp, κ Ki), so the cell is robustly stable (frozen, describing-function view) when

    μ_RS(κ Kp_c, κ Ki_c) <= ℓ_c · bound   for κ ∈ {κ_lo(U_c), (κ_lo κ_hi)^½, κ_hi(U_c)}

with μ_RS the robust-stability map (rs_map.py; log μ_RS by a B-spline in log gains) and ℓ_c the cell's level:
1 is the identified set's limit, and an outer loop on the nonlinear outcome (outer.py) may let a row of large
errors go above it (then that row's frozen-point robust stability is no longer what the set proves). The joint
problem is

    maximise  Σ_c [a_c log(κ_lo Kp_c) + w_c log(κ_lo Ki_c)]  −  λ Σ_{c~c'} ‖x_c − x_c'‖²
    subject to the constraints above for every cell, x in the formulation's gain box,

(the cell's worst-case effective gains: past the clamp, where κ_lo ∝ 1/U, more nominal gain earns nothing),
c ~ c' the neighbours along either axis (the smoothness penalty between neighbouring cells), a_c and w_c
the per-cell weights of the formulation (``[schedule.joint]``: how much a cell values proportional against
integral gain; e.g. more Kp where |Δe_y| is large (a fast disturbance), more Ki at large |e_y| with small
|Δe_y| (a commanded turn)). IPOPT (Wächter & Biegler, Math. Program. 106, 2006) from a common feasible start
(the best grid point of the map at κ = 1); deterministic for given inputs. The result's constraints are then
re-evaluated exactly at each cell (``exact_rs`` at the effective gains): the interpolated map is a design
model, the exact values are what is reported. Nothing here is a certificate: the frozen-point certificates
are cells.py's; the κ interval is a measured description of the model.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robust_pi.errors import NumericalFailure
from robust_pi.schedule_design.gain_curve import GainCurve
from robust_pi.schedule_design.rs_map import CAP_FACTOR, RsMap

CORRECTIONS = 6          #: re-solves with the map held to a lower level (joint_design)
EXACT_TOLERANCE = 2e-3   #: accepted relative excess of an exact μ_RS over the bound


@dataclass(frozen=True, kw_only=True)
class JointSpec:
    """The design's data from the formulation (``[schedule.joint]``, docs/formats.md)."""

    smoothness: float                      #: λ
    kp_weight: np.ndarray                  #: a_c, shape of the table
    ki_weight: np.ndarray                  #: w_c
    bound: float                           #: μ_RS bound (the formulation's goal / migo.RS_HEADROOM)
    map_points: int = 20
    level: np.ndarray | None = None        #: ℓ_c: cell c is held to μ_RS <= ℓ_c · bound (None: all 1)

    def levels(self) -> np.ndarray:
        return np.ones(self.kp_weight.shape) if self.level is None else np.asarray(self.level, float)


@dataclass(frozen=True, kw_only=True)
class JointResult:
    kp: np.ndarray
    ki: np.ndarray
    kappa_lo: np.ndarray          #: at the designed amplitude U = Kp b_i
    kappa_hi: np.ndarray
    amplitude: np.ndarray
    mu_exact: np.ndarray          #: max over the three κ of the exact μ_RS grid peak at the effective gains
    level: np.ndarray             #: ℓ_c of each cell
    status: str                   #: IPOPT's return status
    objective: float
    target: float                 #: the μ_RS level the interpolated map was held to (<= the bound)


def neighbour_edges(shape: tuple[int, int]) -> list[tuple[int, int]]:
    """Flat-index pairs of neighbouring nodes (row-major), along |e_y| and along |Δe_y|."""
    n, m = shape
    idx = lambda i, j: i * m + j  # noqa: E731
    return ([(idx(i, j), idx(i + 1, j)) for i in range(n - 1) for j in range(m)]
            + [(idx(i, j), idx(i, j + 1)) for i in range(n) for j in range(m - 1)])


def _start(rsm: RsMap, spec: JointSpec) -> tuple[float, float]:
    """The grid point with μ_RS <= min ℓ · bound maximising mean(a) log Kp + mean(w) log Ki."""
    a, w = float(np.mean(spec.kp_weight)), float(np.mean(spec.ki_weight))
    P, I = np.meshgrid(rsm.log_kp, rsm.log_ki, indexing="ij")
    ok = rsm.mu <= spec.bound * float(np.min(spec.levels()))
    if not ok.any():
        raise NumericalFailure("joint schedule design", "no gain pair of the robust-stability map meets the bound")
    score = np.where(ok, a * P + w * I, -np.inf)
    k = np.unravel_index(int(np.argmax(score)), score.shape)
    return float(P[k]), float(I[k])


def joint_design(rsm: RsMap, curve: GainCurve, e_breakpoints, spec: JointSpec, *, kp_range, ki_range,
                 exact=None) -> JointResult:
    """Solve the module docstring's problem. ``exact(pairs) -> μ_RS`` re-evaluates the result (rs_map.exact_rs).

    With ``exact``, the interpolated map's error is taken out: when the largest exact value at the solution
    exceeds the bound by more than ``EXACT_TOLERANCE``, the bound the map is held to is lowered by that ratio and
    the problem solved again (up to ``CORRECTIONS`` times); the reported ``mu_exact`` is the exact value at the
    returned gains either way, and ``target`` the level the map was last held to.
    """
    shape = spec.kp_weight.shape
    b = np.asarray(e_breakpoints, float)
    n = shape[0] * shape[1]
    x0 = np.tile(_start(rsm, spec), n)
    target = spec.bound
    for _ in range(CORRECTIONS + 1):
        xs, status, value = _solve(rsm, curve, b, spec, shape, target, x0, kp_range, ki_range)
        kp, ki = np.exp(xs[0::2]).reshape(shape), np.exp(xs[1::2]).reshape(shape)
        amplitude = kp * b[:, None]
        klo, khi = curve.kappa(amplitude)
        if exact is None:
            return JointResult(kp=kp, ki=ki, kappa_lo=klo, kappa_hi=khi, amplitude=amplitude,
                               mu_exact=np.full(shape, np.nan), status=status, objective=value, target=target,
                               level=spec.levels())
        kappas = np.stack([klo, np.sqrt(klo * khi), khi]).reshape(3, n)
        pairs = [(float(kappas[k, c] * kp.flat[c]), float(kappas[k, c] * ki.flat[c])) for c in range(n) for k in range(3)]
        mu_exact = np.asarray(exact(pairs), float).reshape(n, 3).max(axis=1).reshape(shape)
        worst = float(np.max(mu_exact / spec.levels()))
        if worst <= spec.bound * (1.0 + EXACT_TOLERANCE):
            break
        target *= spec.bound / worst
    return JointResult(kp=kp, ki=ki, kappa_lo=klo, kappa_hi=khi, amplitude=amplitude, mu_exact=mu_exact,
                       status=status, objective=value, target=target, level=spec.levels())


def _solve(rsm, curve, b, spec, shape, target, x0, kp_range, ki_range):
    """One IPOPT solve with the map held to ``target``; returns (x, status, objective value)."""
    import casadi as ca

    cap = CAP_FACTOR * spec.bound * float(np.max(spec.levels()))
    mu = ca.interpolant("log_mu_rs", "bspline", [rsm.log_kp, rsm.log_ki], rsm.capped_log(cap).ravel(order="F"))
    lo, hi = curve.interpolants()
    n = shape[0] * shape[1]
    x = ca.MX.sym("x", 2 * n)               # [log Kp_0, log Ki_0, log Kp_1, ...] row-major nodes
    log_level = np.log(spec.levels()).ravel()
    objective, terms = 0, []
    for c in range(n):
        i, j = divmod(c, shape[1])
        lp, li = x[2 * c], x[2 * c + 1]
        if b[i] == 0.0:
            klo = khi = 0
        else:
            lu = ca.fmin(ca.fmax(lp + np.log(b[i]), float(curve.log_u[0])), float(curve.log_u[-1]))
            klo, khi = lo(lu), hi(lu)
        objective += float(spec.kp_weight[i, j]) * (lp + klo) + float(spec.ki_weight[i, j]) * (li + klo)
        if b[i] == 0.0:      # κ = 1: one constraint, two inactive constants in the other slots (no degenerate copies)
            terms += [mu(ca.vertcat(lp, li)) - log_level[c], ca.MX(-1.0), ca.MX(-1.0)]
        else:
            terms += [mu(ca.vertcat(lp + k, li + k)) - log_level[c] for k in (klo, 0.5 * (klo + khi), khi)]
    for p, q in neighbour_edges(shape):
        objective -= spec.smoothness * ((x[2 * p] - x[2 * q]) ** 2 + (x[2 * p + 1] - x[2 * q + 1]) ** 2)
    terms = ca.vertcat(*terms)
    solver = ca.nlpsol("joint_schedule", "ipopt", {"x": x, "f": -objective, "g": terms},
                       {"ipopt.print_level": 0, "print_time": False, "ipopt.max_iter": 3000, "ipopt.tol": 1e-8,
                        "ipopt.acceptable_tol": 1e-5, "ipopt.acceptable_iter": 10, "ipopt.sb": "yes"})
    lbx = np.tile(np.log([kp_range[0], ki_range[0]]), n)
    ubx = np.tile(np.log([kp_range[1], ki_range[1]]), n)
    sol = solver(x0=x0, lbx=lbx, ubx=ubx, lbg=-np.inf, ubg=float(np.log(target)))
    status = str(solver.stats()["return_status"])
    if status not in ("Solve_Succeeded", "Solved_To_Acceptable_Level"):
        raise NumericalFailure("joint schedule design", f"IPOPT did not converge ({status})",
                               "change the [schedule.joint] weights or smoothness")
    xs = np.asarray(sol["x"]).ravel()
    return xs, status, float(-sol["f"])
