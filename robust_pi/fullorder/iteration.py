"""The study's baseline: full-order μ-synthesis by classical D-K iteration.

1. **w-plane.** The discrete generalised plant G (robust-performance channels, ``genplant``) is
   mapped by z = (α + s)/(α − s), α = 2/T (``w_plane``; exact: the unit circle maps onto the jν
   axis, ν = α tan(ωT/2), so H∞ norms and μ peaks are kept).
2. **Integrator, explicitly.** The heading plant integrates (z = 1 ↦ s = 0). SB10FD (Glover–Doyle
   formulas) needs the rank conditions [A − jνI, B₂; C₁, D₁₂] full column rank and
   [A − jνI, B₁; C₂, D₂₁] full row rank for all ν, not an A free of imaginary-axis poles: the
   integrator is controllable from u, driven by the slip d and seen by z_p = W_p y, so both hold at
   ν = 0 and the plant is used **unshifted** (ε = 0, the default). Only if SB10FD admits no γ is
   the w-plane state matrix shifted, A − εI, for ε in ``FALLBACK_SHIFTS`` (docs/math.md §full-order-dk: 1e-3 worked
   with SB10AD, 1e-4 did not); the ε used is in the result. Every controller is **re-verified on
   the true, unshifted discrete plant**; nothing of a shifted design is reported. (With the old
   ε = 1e-3 the first K step's verified μ was 2.20, unshifted 1.78: the shift costs low-frequency
   performance, W_p(0) = 1000.)
3. **K step** (``hinf``): γ-suboptimal H∞ synthesis of the D-scaled shifted plant by our own
   bounded bisection on γ over SLICOT SB10FD (python-control ``hinfsyn``/SB10AD hung on the scaled
   plant), mapped back by Tustin (the inverse of step 1).
4. **Verification**: closed-loop stability by eigenvalues (spectral radius < 1) and the **mixed**
   μ upper bound (real blocks real, D-G scalings, ``mu.grid_lmi.dg_step`` with 3 Dinkelbach passes — the same
   evaluation ``pipeline.grid_mu`` gives the structured PI) on the same frequency grid.
5. **D step** (``scale``, ``fit``): per-frequency diagonal complex D of the verified closed
   loop, fitted per channel by stable minimum-phase F(s) of order 0..2 (log-magnitude fit),
   absorbed as diag(F) P diag(F)⁻¹. Classical D-K: no G is fitted (the real blocks are complex in
   the D and K steps; only the verification treats them as real).
6. Iterate until the verified μ has not decreased by more than ``stall`` (relative) for
   ``patience`` iterations, or ``iterations``; keep the best verified controller. The first K step
   is unscaled (D = I) unless ``initial_pi`` is given: then the first D step is taken on that PI's
   closed loop (like musyn's initial controller), so the first H∞ problem already contains a
   controller as good as the PI in the fitted-D scaled norm; optionally reduce it by balanced truncation (re-verified,
   kept only if its μ is within 1 % of the full controller's).
"""

from __future__ import annotations

import enum
import sys
import time
from dataclasses import dataclass, field

import control
import numpy as np

from robust_pi.errors import NumericalFailure
from robust_pi.mu.grid_lmi import level_lmi
from robust_pi.fullorder.hinf import HinfOptions, hinf_bisection
from robust_pi.fullorder.scale import channels_of, d_data, fit_scalings, scaled_plant
from robust_pi.tuning.freqdata import design_grid
from robust_pi.fullorder.verify import reduce_controller, verify
from robust_pi.fullorder.wplane import w_frequency, w_plane  # noqa: F401  (re-exported)
from robust_pi.tuning.genplant import GeneralisedPlant, pi_controller


FALLBACK_SHIFTS = (1e-6, 1e-4, 1e-3)


class DkStatus(enum.Enum):
    STALLED = "mu stopped decreasing"
    MAX_ITERATIONS = "iteration limit reached"
    NO_STABLE_CONTROLLER = "no controller stabilised the true discrete plant"


@dataclass(frozen=True, kw_only=True)
class DkOptions:
    iterations: int = 6
    epsilon: float = 0.0
    fit_order: int = 2
    fit_tolerance: float = 0.05
    stall: float = 1e-3
    patience: int = 1                    # stop after this many iterations without a decrease > stall
    initial_pi: tuple[float, float] | None = None   # (Kp, Ki): first D step from this PI's loop
    reduce: bool = True
    hinf: HinfOptions = field(default_factory=HinfOptions)
    progress: bool = False


@dataclass(frozen=True, kw_only=True)
class FullOrderResult:
    mu_peak: float                       # verified mixed μ upper bound (grid) of the kept controller
    order: int                           # order of the kept controller
    full_order: int                      # order of the best D-K controller before reduction
    reduced: tuple[int, float] | None    # (order, verified μ) of the balanced truncation tried, if any
    iterations: int
    epsilon: float
    history: tuple[float, ...]           # verified μ of each iteration's controller (inf: unstable)
    gammas: tuple[float, ...]            # H∞ norm of each K step's scaled, shifted closed loop
    fit_orders: tuple[tuple[int, ...], ...]   # D fit order per channel used by each K step
    status: DkStatus
    seconds: float
    note: str


def full_order_dk(gp: GeneralisedPlant, omega: np.ndarray, *, iterations: int | None = None,
                  epsilon: float | None = None, options: DkOptions = DkOptions()) -> FullOrderResult:
    """D-K iteration as in the module docstring; the best verified result."""
    return full_order_dk_controller(gp, omega, iterations=iterations, epsilon=epsilon, options=options)[0]


def full_order_controller(problem, *, options: DkOptions = DkOptions()):
    """(FullOrderResult, A, B, C, D) for a ``pipeline.TuneProblem``: the kept discrete controller
    (dt = control period) from the heading error e to the PI's ``value`` (yaw-rate correction
    = −value, as the firmware PI of docs/firmware.md §conventions and ``genplant.pi_controller``). ``NumericalFailure``
    if no iterate stabilised the true discrete plant."""
    result, K = full_order_dk_controller(problem.gp, problem.omega, options=options)
    if K is None:
        raise NumericalFailure("full-order D-K", f"{result.status.value} (verified mu per iteration: "
                               f"{list(result.history)})", "check the generalised plant's stabilisability")
    return result, np.asarray(K.A), np.asarray(K.B), -np.asarray(K.C), -np.asarray(K.D)


def full_order_dk_controller(gp: GeneralisedPlant, omega: np.ndarray, *, iterations: int | None = None,
                             epsilon: float | None = None, options: DkOptions = DkOptions()):
    """(FullOrderResult, K): K the kept discrete controller u = K e (u = −value), or None."""
    began = time.perf_counter()
    n_it = options.iterations if iterations is None else iterations
    eps = options.epsilon if epsilon is None else epsilon
    T = gp.period
    Aw, Bw, Cw, Dw = w_plane(gp.system, T)
    shifted = lambda e: control.ss(Aw - e * np.eye(Aw.shape[0]), Bw, Cw, Dw)  # noqa: E731
    channels = channels_of(gp.blocks(performance=True))
    mixed = level_lmi(gp.blocks(performance=True))
    nu = w_frequency(omega, T)
    fits, best, history, gammas, orders, status = None, None, [], [], [], DkStatus.MAX_ITERATIONS
    if options.initial_pi is not None:           # first D step from a given PI's loop (musyn's initial K)
        _, Ms0 = verify(gp, pi_controller(*options.initial_pi, T), omega, mixed)
        if Ms0 is not None:
            fits = _fits(nu, Ms0, channels, options)
    stale = 0
    for it in range(n_it):
        h, eps = _k_step(shifted, fits, channels, eps, options)
        K = control.c2d(h.controller, T, method="tustin")
        mu, Ms = verify(gp, K, omega, mixed)
        history.append(mu)
        gammas.append(h.gamma)
        orders.append(tuple(f.order for f in fits) if fits else ())
        _say(options, f"D-K {it + 1}: gamma {h.gamma:.4g}, order {K.nstates}, verified mu {mu:.4g}")
        previous = best[0] if best else np.inf
        if np.isfinite(mu) and mu < previous:
            best = (mu, K, Ms)
        stale = 0 if mu < previous * (1.0 - options.stall) else stale + 1
        if best is None:
            status = DkStatus.NO_STABLE_CONTROLLER
            break
        if stale >= options.patience:
            status = DkStatus.STALLED
            break
        fits = _fits(nu, Ms if Ms is not None else best[2], channels, options)   # D of this K's loop
    if best is None:
        return _result(np.inf, -1, -1, None, history, gammas, orders, status, eps, began), None
    mu, K, reduced = best[0], best[1], None
    full = K.nstates
    if options.reduce:
        truncated = reduce_controller(gp, K, omega, mixed)
        if truncated is not None:
            Kr, mu_r = truncated
            reduced = (Kr.nstates, mu_r)
            _say(options, f"balanced truncation to order {Kr.nstates}: verified mu {mu_r:.4g}")
            if mu_r <= 1.01 * mu:
                K, mu = Kr, mu_r
    return _result(mu, K.nstates, full, reduced, history, gammas, orders, status, eps, began), K


def _fits(nu, Ms, channels, options):
    return fit_scalings(nu, d_data(Ms, channels), Ms, channels, max_order=options.fit_order,
                        tolerance=options.fit_tolerance)


def _k_step(shifted, fits, channels, eps, options):
    """hinf_bisection of the (scaled) plant shifted by ε; larger shifts only if none is admissible."""
    for e in (eps,) + tuple(f for f in FALLBACK_SHIFTS if f > eps):
        P = shifted(e)
        try:
            return hinf_bisection(P if fits is None else scaled_plant(P, fits, channels), options=options.hinf), e
        except NumericalFailure:
            if e == max((eps,) + FALLBACK_SHIFTS):
                raise
    raise AssertionError("unreachable")


def _result(mu, order, full, reduced, history, gammas, orders, status, eps, began) -> FullOrderResult:
    how = ("kept exactly in the w-plane (no shift: SB10FD's rank conditions hold at s = 0)" if eps == 0 else
           f"shifted by -{eps:g} in the w-plane for the K step (SB10FD admitted no gamma with less)")
    note = (f"full-order classical D-K: plant integrator {how}; K step SB10FD with our own bounded gamma "
            "bisection; every controller re-verified on the unshifted discrete "
            "plant (eigenvalues; mixed mu, real blocks real, on the design grid); D step: diagonal complex D per "
            "channel fitted by stable minimum-phase transfer functions of order <= 2 in the w-plane, no G fitted")
    return FullOrderResult(mu_peak=float(mu), order=int(order), full_order=int(full), reduced=reduced,
                           iterations=len(history), epsilon=eps, history=tuple(history), gammas=tuple(gammas),
                           fit_orders=tuple(orders), status=status, seconds=time.perf_counter() - began, note=note)


def _say(options: DkOptions, text: str) -> None:
    if options.progress:
        print(text, file=sys.stderr, flush=True)


def default_grid(gp: GeneralisedPlant, lo: float, hi: float, points: int) -> np.ndarray:
    return design_grid(lo, hi, points, gp.period)
