"""Sweeps against brute-force stability margins of small real-parametric and mixed systems.

The closed loop of M(s) = C (sI - A)^{-1} B with Delta = diag(delta_i) is A + B Delta C (D = 0).
The margin k* is the smallest k for which some Delta with every |delta_i| <= k is destabilising
(continuous: an eigenvalue with Re >= 0; discrete: |lambda| >= 1). Brute force: the box (real
entries) or box x disc (complex entries) is gridded and k bisected; the k returned always has a
destabilising grid point, verified by its eigenvalues, so it is >= k*. The theorem of mu
(nominally stable loop, margin = 1 / sup_w mu(M(jw))) then says a certified peak upper bound u
must satisfy 1/u <= k* <= k_brute: that is what is asserted, with no tolerance (a claimed margin
above a verified destabilising perturbation's size is a false certificate).
"""

import numpy as np
import pytest

from robust_pi.mu.blocks import BlockStructure
from robust_pi.mu.sweep import mu_sweep
from robust_pi.mu.system import StateSpace


def _random_loop(seed: int, n: int = 4, r: int = 2, dt: float | None = None) -> StateSpace:
    rng = np.random.default_rng(seed)
    a = 2.0 * rng.standard_normal((n, n))
    if dt is None:
        a -= (np.max(np.linalg.eigvals(a).real) + rng.uniform(0.05, 0.5)) * np.eye(n)
    else:
        a *= rng.uniform(0.6, 0.95) / np.max(np.abs(np.linalg.eigvals(a)))
    return StateSpace(a=a, b=rng.standard_normal((n, r)), c=rng.standard_normal((r, n)), d=np.zeros((r, r)), dt=dt)


def _deltas(kinds: list[str], grid: int) -> np.ndarray:
    """Unit-box points: real entries on [-1, 1], complex ones on the closed unit disc."""
    axes = []
    for kind in kinds:
        if kind == "real":
            axes.append(np.linspace(-1.0, 1.0, grid))
        else:
            rho, phi = np.meshgrid(np.linspace(0.0, 1.0, grid // 3 + 2), np.linspace(0, 2 * np.pi, 2 * grid, endpoint=False))
            axes.append(np.unique(np.round((rho * np.exp(1j * phi)).ravel(), 14)))
    mesh = np.meshgrid(*axes, indexing="ij")
    return np.stack([m.ravel() for m in mesh], axis=1)


def _unstable(system: StateSpace, points: np.ndarray) -> np.ndarray:
    loops = system.a[None] + np.einsum("ij,kj,jl->kil", system.b, points, system.c)
    eig = np.linalg.eigvals(loops)
    return eig.real.max(axis=1) >= 0 if system.dt is None else np.abs(eig).max(axis=1) >= 1


def brute_margin(system: StateSpace, kinds: list[str], grid: int = 41, k_max: float = 100.0) -> float:
    """A verified destabilising size k >= k* (module docstring); inf if none up to k_max."""
    unit = _deltas(kinds, grid)
    if not _unstable(system, k_max * unit).any():
        return np.inf
    low, high = 0.0, k_max
    for _ in range(30):
        mid = 0.5 * (low + high)
        low, high = (low, mid) if _unstable(system, mid * unit).any() else (mid, high)
    assert _unstable(system, high * unit).any()
    return high


# seeds whose loops go unstable at a nonzero frequency (0.7-3.5 rad/s); 7 needs a raised level
CONTINUOUS_REAL = [14, 7, pytest.param(6, marks=pytest.mark.slow), pytest.param(26, marks=pytest.mark.slow)]


@pytest.mark.parametrize("seed", CONTINUOUS_REAL)
def test_real_parametric_margin_never_above_the_true_one(seed):
    system = _random_loop(seed)
    result = mu_sweep(system, BlockStructure.from_blk([[-1, 0], [-1, 0]]))
    assert system.stable()
    k = brute_margin(system, ["real", "real"])
    assert result.peak_upper is not None, [(i.low, i.high) for i in result.unproven]
    assert 1.0 / result.peak_upper <= k
    assert result.peak_lower <= result.peak_upper


@pytest.mark.parametrize("seed", [1, pytest.param(3, marks=pytest.mark.slow)])
def test_discrete_real_parametric_margin_never_above_the_true_one(seed):
    system = _random_loop(seed, dt=0.1)
    result = mu_sweep(system, BlockStructure.from_blk([[-1, 0], [-1, 0]]))
    k = brute_margin(system, ["real", "real"])
    if result.peak_upper is not None:
        assert 1.0 / result.peak_upper <= k
    else:  # then the CLI exits 1: the result must name what is unproven
        assert result.unproven and result.to_json()["coverage"]["unproven_intervals"]
        assert "upper" not in result.to_json()["peak"]


@pytest.mark.parametrize("seed,dt", [(2, None), (4, 0.1), pytest.param(5, None, marks=pytest.mark.slow)])
def test_mixed_margin_is_certified_on_every_frequency_and_tight(seed, dt):
    """One real and one complex scalar: mu is continuous in frequency (well posed), so coverage
    must be proven everywhere at the level (1 + 1e-3) x the grid peak, and the certified margin
    must not exceed the brute-force one."""
    system = _random_loop(seed, dt=dt)
    result = mu_sweep(system, BlockStructure.from_blk([[-1, 0], [1, 0]]))
    assert result.covers_every_frequency
    assert result.peak_upper <= 1.01 * result.peak.upper
    k = brute_margin(system, ["real", "complex"], grid=15)
    assert 1.0 / result.peak_upper <= k
    doc = result.to_json()
    assert doc["coverage"]["all_frequencies"] and doc["peak"]["upper"] == result.peak_upper


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(10))
def test_many_real_parametric_margins(seed):
    # the first nominally stable loop of the seed's sequence (seed, seed + 100, ...): every case asserts
    system = next(s for s in (_random_loop(seed + 100 * i) for i in range(50)) if s.stable())
    result = mu_sweep(system, BlockStructure.from_blk([[-1, 0], [-1, 0]]))
    k = brute_margin(system, ["real", "real"])
    assert result.peak_upper is None or 1.0 / result.peak_upper <= k


@pytest.mark.parametrize("seed", [5, 8])
def test_dc_lower_bound_of_a_mixed_structure_includes_real_perturbations(seed):
    """M(0) is real: perturbations with every scalar block real are in the mixed set, so the
    lower bound at w = 0 is at least the one found for the all-real structure (it was 0.57
    against an upper 1.33 for seed 5 when only the complex sub-problem was searched there)."""
    from robust_pi.mu.sweep import SweepOptions

    system = _random_loop(seed)
    options = SweepOptions(coverage=False, peak_rounds=0)
    mixed = mu_sweep(system, BlockStructure.from_blk([[-1, 0], [1, 0]]), np.array([0.0, 1.0]), options)
    real = mu_sweep(system, BlockStructure.from_blk([[-1, 0], [-1, 0]]), np.array([0.0, 1.0]), options)
    assert mixed.points[0].frequency == 0.0
    assert mixed.points[0].lower >= real.points[0].lower * (1 - 1e-9) > 0
