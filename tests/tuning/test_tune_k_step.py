"""The CasADi K step (k_gradient, k_step): the gradient of the peak scaled bound matches central
differences, and on the default problem (tests/tuning/data/README.md) it reaches the same or a
lower value than the Nelder–Mead K step; a full D-K on the stored data agrees with the Nelder–Mead
D-K and every accepted point is stabilising."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from robust_pi.mu.blocks import BlockStructure
from robust_pi.mu.grid_dstep import fast_dg_step
from robust_pi.tuning.freqdata import FrequencyData, closed_loop_response
from robust_pi.tuning.k_gradient import LoopGradient
from robust_pi.tuning.k_step import KStepMethod, k_step, peak_scaled_bound
from robust_pi.tuning.musyn import MusynOptions, musyn_on_grid
from robust_pi.tuning.stability import StabilityTest

DATA = np.load(Path(__file__).parent / "data" / "default_freqdata.npz")
FD = FrequencyData(omega=DATA["omega"], g11=DATA["g11"], p=DATA["p"], g22=DATA["g22"], c=DATA["c"],
                   period=float(DATA["period"]))
STRUCTURE = BlockStructure.from_blk([list(map(int, b)) for b in DATA["blk"]])
STABLE = StabilityTest(plants=tuple((DATA[f"A{i}"], DATA[f"B{i}"], DATA[f"C{i}"], float(DATA[f"D{i}"]))
                                    for i in range(int(DATA["n_plants"]))), period=float(DATA["period"]))
BASELINE = tuple(float(x) for x in DATA["baseline"])
BOX = dict(kp_range=tuple(DATA["kp_range"]), ki_range=tuple(DATA["ki_range"]))


@pytest.fixture(scope="module")
def scalings():
    return fast_dg_step(closed_loop_response(FD, *BASELINE), STRUCTURE)


def test_q_jacobian_and_peak_gradient_match_central_differences(scalings):
    grad = LoopGradient(FD)
    theta = np.log([20.0, 30.0])
    q, dq = grad.q_and_jacobian(theta)
    kp, ki = np.exp(theta)
    K = -(kp + ki * FD.c)
    assert np.allclose(q, K / (1 - FD.g22 * K), rtol=1e-12)
    value, g, _ = grad.peak(scalings, theta)
    assert value == pytest.approx(peak_scaled_bound(FD, scalings, kp, ki), rel=1e-10)
    h = 1e-6
    for j, e in enumerate(np.eye(2)):
        assert np.allclose((grad.q_and_jacobian(theta + h * e)[0] - grad.q_and_jacobian(theta - h * e)[0]) / (2 * h),
                           dq[:, j], rtol=1e-5, atol=1e-9)
        fd = (grad.peak(scalings, theta + h * e)[0] - grad.peak(scalings, theta - h * e)[0]) / (2 * h)
        assert fd == pytest.approx(g[j], rel=1e-4, abs=1e-8)


def test_casadi_k_step_is_as_good_as_nelder_mead(scalings):
    start_value = peak_scaled_bound(FD, scalings, *BASELINE)
    fast = k_step(FD, scalings, BASELINE, stable=STABLE, method=KStepMethod.CASADI_BFGS, **BOX)
    slow = k_step(FD, scalings, BASELINE, stable=STABLE, method=KStepMethod.NELDER_MEAD, **BOX)
    assert fast.method == KStepMethod.CASADI_BFGS                       # no fallback on this problem
    assert fast.value < start_value * (1 - 0.05)                          # it really moved (measured 1.197 -> 1.007)
    assert fast.value <= slow.value * (1 + 1e-4)
    assert STABLE(*fast.theta)
    assert fast.value == pytest.approx(peak_scaled_bound(FD, scalings, *fast.theta), rel=1e-12)


def test_fallback_is_reported_and_never_worse(scalings):
    """In a box that is a single point BFGS cannot lower f: Nelder–Mead runs, the result says so and
    stays at the start; from a non-stabilising start nothing runs (value +inf, reported)."""
    point = dict(kp_range=(BASELINE[0], BASELINE[0]), ki_range=(BASELINE[1], BASELINE[1]))
    step = k_step(FD, scalings, BASELINE, stable=STABLE, **point)
    assert step.method == KStepMethod.NELDER_MEAD_FALLBACK
    assert step.value == pytest.approx(peak_scaled_bound(FD, scalings, *BASELINE), rel=1e-12)
    unstable = (190.0, 1900.0)
    assert not STABLE(*unstable)
    step = k_step(FD, scalings, unstable, stable=STABLE, **BOX)
    assert step.method == KStepMethod.NELDER_MEAD_FALLBACK and step.value == np.inf


def test_dk_with_the_casadi_k_step_matches_nelder_mead_dk():
    runs = {m: musyn_on_grid(FD, STRUCTURE, starts=[BASELINE], stable=STABLE,
                             options=MusynOptions(restarts=0, dk_iterations=3, k_method=m), **BOX)
            for m in (KStepMethod.CASADI_BFGS, KStepMethod.NELDER_MEAD)}
    fast, slow = runs[KStepMethod.CASADI_BFGS], runs[KStepMethod.NELDER_MEAD]
    assert fast.mu_grid <= slow.mu_grid * (1 + 1e-3)
    assert all(m == KStepMethod.CASADI_BFGS for m in fast.k_steps)
    assert STABLE(fast.kp, fast.ki)
    check = fast_dg_step(closed_loop_response(FD, fast.kp, fast.ki), STRUCTURE).upper     # fresh D step, same gains
    assert np.max(check) <= fast.mu_grid * (1 + 1e-3)


def test_lmi_d_step_option_still_runs_and_is_no_tighter_than_the_fast_step():
    """d_step="lmi" (cvxpy + Clarabel Dinkelbach passes) is kept as an option: its verified peak at
    its own gains is an upper bound no lower than the fast step's (within the fast step's 1e-3)."""
    r = musyn_on_grid(FD, STRUCTURE, starts=[BASELINE], stable=STABLE,
                      options=MusynOptions(restarts=0, dk_iterations=2, d_step="lmi"), **BOX)
    assert STABLE(r.kp, r.ki) and len(r.history) == 2
    fast = fast_dg_step(closed_loop_response(FD, r.kp, r.ki), STRUCTURE).upper
    assert np.max(fast) <= r.mu_grid * (1 + 1e-3)


def test_repeated_starts_are_one_run():
    r = musyn_on_grid(FD, STRUCTURE, starts=[BASELINE, BASELINE, (190.0, 1900.0)], stable=STABLE,
                      options=MusynOptions(restarts=0, dk_iterations=2), **BOX)
    assert r.starts == (BASELINE,) and len(r.runs) == 1          # the unstable start is dropped too
