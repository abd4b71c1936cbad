"""A small self-contained discrete uncertain heading model (a test oracle; tests import it from tests/).

The heading plant of docs/math.md §heading-plant, P(s) = k e^{−sT}/(s(τs + 1)), written directly at the control
period T_c as a sample-level model (not the ZOH-exact one; that is robust_pi.uncertain's job):

    q_{k+1} = v_in,k  (and a chain: the input delay is ``delay`` samples, z^{−d})
    v_k     = k · u_d,k                       (slip efficiency × gyro scale)
    r_{k+1} = p r_k + (1 − p) v_k,  p = e^{−T_c/τ}   (wheel-loop lag, ZOH of 1/(τs+1))
    ψ_{k+1} = ψ_k + T_c r_k                   (yaw integrates the yaw rate)
    y_k     = ψ_k,   v_in = u (1 + W_m Δ_c)   (input multiplicative unmodelled dynamics)

with k = k0 + s_k δ_k and p = p0 + s_p δ_p (|δ| ≤ 1, midpoint normalisation). Pulled out as an
upper LFT (Zhou, Doyle & Glover 1996, ch. 10): δ_k and δ_p each enter once (1×1 real blocks) and
Δ_c is a 1×1 complex block, so the structure is [[-1,0],[-1,0],[1,1]]. Inputs [w_k, w_p, w_c, u],
outputs [z_k, z_p, z_c, y]; Δ closes z → w. Tests use it as an independent model of the same loop as the identified
plant (robust_pi.uncertain), small enough to check by hand.
"""

from __future__ import annotations

import itertools

import control
import numpy as np

from robust_pi.tuning.loop import UncertainLoop
from robust_pi.tuning.weights import TransferWeight

W_M_REFERENCE = TransferWeight(num=(0.0155, 0.01), den=(0.0062, 1.0))  # docs/math.md §reference-prototype cover


def dev_loop(*, period: float = 0.005, k_range=(0.658, 1.06), tau_range=(0.01, 0.05), delay: int = 1,
             w_m: TransferWeight = W_M_REFERENCE) -> UncertainLoop:
    """The development model as an ``UncertainLoop`` (LFT, blocks, corners, nominal)."""
    k0, sk = _mid(k_range)
    p0, sp = _mid(tuple(np.exp(-period / np.asarray(tau_range))[::-1]))
    lft = _lft(period, k0, sk, p0, sp, delay, w_m.discrete(period))
    corners = tuple(_direct(period, k0 + sk * a, p0 + sp * b, delay)
                    for a, b in itertools.product((-1.0, 1.0), repeat=2))
    return UncertainLoop(lft=lft, blk=((-1, 0), (-1, 0), (1, 1)), names=("k", "p", "unmodelled"),
                         corners=corners, nominal=_direct(period, k0, p0, delay), period=period)


def _mid(rng) -> tuple[float, float]:
    lo, hi = float(rng[0]), float(rng[1])
    return 0.5 * (lo + hi), 0.5 * (hi - lo)


def _lft(T, k0, sk, p0, sp, d, wm: control.StateSpace) -> control.StateSpace:
    """States [q_1..q_d, r, ψ, x_wm]; inputs [w_k, w_p, w_c, u]; outputs [z_k, z_p, z_c, y]."""
    nw = wm.nstates
    n = d + 2 + nw
    A, B = np.zeros((n, n)), np.zeros((n, 4))
    C, D = np.zeros((4, n)), np.zeros((4, 4))
    r, psi, xw = d, d + 1, slice(d + 2, n)
    B[0, 2], B[0, 3] = 1.0, 1.0                     # q_1+ = w_c + u
    for i in range(1, d):
        A[i, i - 1] = 1.0                           # delay chain
    qd = d - 1
    # v = k0 q_d + w_k ;  r+ = (1 − p0) v + p0 r + w_p ;  ψ+ = ψ + T r
    A[r, qd], A[r, r], B[r, 0], B[r, 1] = (1 - p0) * k0, p0, 1 - p0, 1.0
    A[psi, psi], A[psi, r] = 1.0, T
    A[xw, xw], B[xw, 3] = wm.A, wm.B[:, 0]          # W_m driven by u
    C[0, qd] = sk                                   # z_k = s_k q_d
    C[1, r], C[1, qd], D[1, 0] = sp, -sp * k0, -sp  # z_p = s_p (r − v)
    C[2, xw], D[2, 3] = wm.C[0, :], wm.D[0, 0]      # z_c = W_m u
    C[3, psi] = 1.0                                 # y = ψ
    return control.ss(A, B, C, D, T)


def _direct(T, k, p, d) -> control.StateSpace:
    """The same model at given k, p with Δ_c = 0, built without the LFT (test oracle)."""
    z = control.tf([1, 0], [1], T)
    return control.ss(k * (1 - p) * T / ((z - 1) * (z - p) * z ** d))


def dev_problem(formulation):
    """A ``TuneProblem`` on the development loop with ``formulation``'s weights: design grid of 16
    points on 0.01..600 rad/s, stability over the corners and the nominal, baseline (5, 2); no scenario."""
    from robust_pi.tuning.freqdata import design_grid
    from robust_pi.tuning.genplant import build_generalised_plant
    from robust_pi.tuning.pipeline import TuneProblem
    from robust_pi.tuning.stability import StabilityTest

    loop = dev_loop()
    w = formulation.weights
    gp = build_generalised_plant(loop, w.performance, w.effort, w.uncertainty_scale)
    return TuneProblem(scenario=None, formulation=formulation, loop=loop, gp=gp,
                       stable=StabilityTest.of(loop.corners + (loop.nominal,), loop.period),
                       omega=design_grid(0.01, 600.0, 16, loop.period), baseline=(5.0, 2.0))
