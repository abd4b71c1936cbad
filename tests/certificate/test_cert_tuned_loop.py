"""Regression: the tuned heading closed loop (data/heading-tuned-closed-loop.json, README there).

Before the power-of-two block scaling of M (io_scaling.py) the GKYP cover failed on this loop with
"optimal_inaccurate" on narrow arcs near Nyquist: sigma_max(M) ~ 3e3 there while mu ~ 0.94, so the
scalings had to spread over ~1e7. The target is a certificate within 3 % of the design-grid mu
upper-bound peak (0.94315, from the tune run that produced the gains).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from robust_pi.certificate.solve.certificate import certify_all_frequencies
from robust_pi.certificate.check.certificate import check_certificate
from robust_pi.certificate.solve.cover import certify_cover
from robust_pi.certificate.solve.io_scaling import IoScaling, osborne_scaling
from robust_pi.certificate.solve.pointwise import frequency_response, pointwise_slack
from robust_pi.certificate.check.schema import certificate_to_json
from robust_pi.mu.blocks import BlockStructure
from robust_pi.mu.bounds import mu_bounds

DATA = Path(__file__).parent / "data" / "heading-tuned-closed-loop.json"


@pytest.fixture(scope="module")
def loop():
    doc = json.loads(DATA.read_text())
    doc["abcd"] = tuple(np.array(doc[k], dtype=float) for k in "ABCD")
    doc["structure"] = BlockStructure.from_blk(doc["blocks"])
    return doc


def _kyp_matrix(A, B, C, D, structure, P, Q, d_blocks, g_blocks, beta, psi):
    """L = E^T (Phi (x) P + Psi (x) Q) E + F^T Pi F, discrete Phi, written out independently of kyp.py."""
    n, q = A.shape[0], B.shape[1]
    DL = structure.block_diag(list(d_blocks), "left")
    DR = structure.block_diag(list(d_blocks), "right")
    rows = []
    for i, (bi, g) in enumerate(zip(structure.blocks, g_blocks)):
        rows.append([g if (i == j and g is not None) else np.zeros((bi.rows, bj.cols))
                     for j, bj in enumerate(structure.blocks)])
    G = np.block(rows)
    Pi = np.block([[DL, -1j * G.conj().T], [1j * G, -beta**2 * DR]])
    X = np.kron(np.array([[1, 0], [0, -1]]), P) + np.kron(psi, Q)
    E = np.block([[A, B], [np.eye(n), np.zeros((n, q))]])
    F = np.block([[C, D], [np.zeros((q, n)), np.eye(q)]])
    return E.T @ X @ E + F.T @ Pi @ F


def test_block_scaling_is_the_stated_congruence(loop):
    """L(scaled system, D/4^k, G/4^k) = T^T L(system, D, G) T with T = diag(I, S_R^-1), for random multipliers."""
    A, B, C, D = loop["abcd"]
    structure = loop["structure"]
    scaling = IoScaling(exponents=(3, -5, -2, 1))
    rng = np.random.default_rng(1)
    n = A.shape[0]
    P = rng.standard_normal((n, n)) + 1j * rng.standard_normal((n, n))
    P = P + P.conj().T
    Q = P @ P.conj().T
    d_blocks = tuple(np.eye(1 if not b.is_scalar else b.rows) * (1 + i) for i, b in enumerate(structure.blocks))
    g_blocks = tuple(np.eye(b.rows) * 0.3 if b.kind == "real" else None for b in structure.blocks)
    psi = np.array([[0, -1], [-1, 1.7]])
    Bs, Cs, Ds = scaling.system(B, C, D, structure)
    scaled = _kyp_matrix(A, Bs, Cs, Ds, structure, P, Q, tuple(d / 4.0 ** k for d, k in zip(d_blocks, scaling.exponents)),
                         tuple(None if g is None else g / 4.0 ** k for g, k in zip(g_blocks, scaling.exponents)), 0.9, psi)
    original = _kyp_matrix(A, B, C, D, structure, P, Q, d_blocks, g_blocks, 0.9, psi)
    _, right = scaling.left_right(structure)
    T = np.diag(np.concatenate([np.ones(n), 1.0 / right]))
    assert np.allclose(scaled, T.T @ original @ T, rtol=1e-12, atol=1e-9 * np.abs(original).max())
    back = scaling.unscale(tuple(d / 4.0 ** k for d, k in zip(d_blocks, scaling.exponents)), structure)
    assert all(np.array_equal(x, y) for x, y in zip(back, d_blocks))   # powers of two: exact


def test_scaled_pointwise_lmi_matches_mu_at_nyquist(loop):
    """At z = -1 the frequency-wise LMI on the scaled M is feasible just above the mu upper bound
    (mu_bounds, robust_pi.mu) and infeasible below its lower bound.

    Infeasibility below the lower bound l is a theorem, not a solver outcome: the witness Delta
    (sigma_max = 1/l, I - M Delta singular, real entries on real blocks) gives u = Delta M u with
    u^* H(D, G) u >= (l^2 - beta^2) |u|^2 for EVERY D >= I and Hermitian G (the G term vanishes for
    real delta, and u_i^* D_i u_i <= (M u)_i^* D_i (M u)_i / l^2 blockwise), so the optimal slack t of
    the LMI is at least l^2 - beta^2. The test checks the witness and that inequality at the solver's
    slack when Clarabel reaches "optimal" (a non-optimal solve proves nothing either way)."""
    A, B, C, D = loop["abcd"]
    structure = loop["structure"]
    M = frequency_response(A, B, C, D, np.pi / loop["dt"], loop["dt"])
    bounds = mu_bounds(M, structure)
    scaling = osborne_scaling([M], structure)
    scaled = scaling.matrix(M, structure)
    assert pointwise_slack(scaled, structure, 1.001 * bounds.upper) < 0
    left, right = scaling.left_right(structure)
    delta = right[:, None] * bounds.perturbation / left[None, :]     # witness of the scaled problem
    ell = bounds.lower
    assert np.linalg.norm(delta, 2) == pytest.approx(1.0 / ell, rel=1e-9)
    loop_gain = scaled @ delta
    residual = np.linalg.svd(np.eye(loop_gain.shape[0]) - loop_gain, compute_uv=False)[-1]
    assert residual <= 1e3 * np.finfo(float).eps * (1.0 + np.linalg.norm(loop_gain, 2))
    for block, rows in zip(structure.blocks, structure.col_slices()):  # real blocks: real delta, no G term
        if block.kind == "real":
            assert np.abs(delta[rows].imag).max() <= 1e-12 * np.abs(delta).max()
    beta = 0.99 * ell
    below = pointwise_slack(scaled, structure, beta)
    if below is not None:
        assert below >= 0.5 * (ell ** 2 - beta ** 2)


def test_narrow_arcs_near_nyquist_certify(loop):
    """The arcs that failed with optimal_inaccurate (a 0.6 rad/s arc at 583 rad/s, and the last piece
    up to Nyquist) certify at 1.03 x the grid peak, and the exact checker accepts them."""
    A, B, C, D = loop["abcd"]
    beta = 1.03 * loop["mu_grid_peak"]
    cert = certify_all_frequencies(A, B, C, D, loop["blocks"], beta, dt=loop["dt"], kind="robust-performance",
                                   eps=loop["certificate_eps"], intervals=[(582.9126993965438, 583.526291711698),
                                                                          (578.0039608753098, 578.6175531904639),
                                                                          (471.23889803846896, None)])
    assert cert.claim.covers != "all-frequencies"
    assert check_certificate(certificate_to_json(cert)).valid


def test_tuned_loop_certified_for_every_frequency_within_3_percent(loop):
    """The whole adaptive cover: every frequency up to Nyquist, beta = 1.03 x grid peak, and beta is
    above an independent mu lower bound at Nyquist (so the claim is not vacuous-by-error)."""
    A, B, C, D = loop["abcd"]
    beta = 1.03 * loop["mu_grid_peak"]
    cert = certify_cover(A, B, C, D, loop["blocks"], beta, dt=loop["dt"], kind="robust-performance",
                         eps=loop["certificate_eps"])
    assert cert.claim.covers == "all-frequencies"
    assert check_certificate(certificate_to_json(cert)).valid
    lower = mu_bounds(frequency_response(A, B, C, D, np.pi / loop["dt"], loop["dt"]), loop["structure"]).lower
    assert lower < beta <= 1.03 * loop["mu_grid_peak"]


@pytest.mark.slow
def test_tuned_loop_certified_within_half_a_percent_of_a_mu_lower_bound(loop):
    """Tight level: the true mu peak lies between design-grid points (an independent mixed-mu lower
    bound at 11.66 rad/s is ~0.9449 > the grid peak 0.9432); the cover certifies 1.005 x that
    lower bound for every frequency (~7 s idle, ~30 s on a loaded machine)."""
    A, B, C, D = loop["abcd"]
    lower = mu_bounds(frequency_response(A, B, C, D, 11.6583, loop["dt"]), loop["structure"]).lower
    assert lower > loop["mu_grid_peak"]
    cert = certify_cover(A, B, C, D, loop["blocks"], 1.005 * lower, dt=loop["dt"], kind="robust-performance",
                         eps=loop["certificate_eps"])
    assert cert.claim.covers == "all-frequencies"
    assert check_certificate(certificate_to_json(cert)).valid


def test_osborne_exponents_balance_the_nyquist_response(loop):
    """At Nyquist sigma_max(M) ~ 3e3 >> mu ~ 0.94; the power-of-two scaling brings it within 2x of mu
    (the performance block keeps k = 0), and the exponents are clipped to a safe range."""
    A, B, C, D = loop["abcd"]
    structure = loop["structure"]
    M = frequency_response(A, B, C, D, np.pi / loop["dt"], loop["dt"])
    scaling = osborne_scaling([M], structure)
    assert scaling.exponents[-1] == 0 and not scaling.identity
    assert np.linalg.norm(M, 2) > 1e3
    assert np.linalg.norm(scaling.matrix(M, structure), 2) < 2.0
    skewed = np.full((6, 5), 1e-30)
    skewed[0, 1], skewed[1, 0] = 1e100, 1e-100     # Osborne alone would ask for |k| ~ 190
    assert osborne_scaling([skewed], structure).exponents[:2] == (-60, 60)
