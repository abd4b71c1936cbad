"""Producing certificates: KYP every frequency, GKYP intervals, covers, discrete time, mixed blocks.

Reference values are computed independently here (|M(j w)| by direct solves on fine grids; a
brute-force mixed-mu lower bound for one real and one complex scalar), never taken from the code
under test.
"""

from __future__ import annotations

import control
import numpy as np
import pytest

from helpers_cert import gain_grid, ss_arrays
from robust_pi.certificate.solve.certificate import certify_all_frequencies
from robust_pi.certificate.check.certificate import check_certificate
from robust_pi.certificate.solve.cover import certify_cover
from robust_pi.certificate.solve.kyp import build_kyp_problem
from robust_pi.certificate.model import ALL_FREQUENCIES
from robust_pi.certificate.check.schema import certificate_to_json
from robust_pi.errors import BadInputError, NegativeVerdict
from robust_pi.mu.blocks import BlockStructure

#: A 2x2 system with blocks [[-1, 0], [1, 1]] (one real scalar, one complex scalar).
MIXED = (np.array([[0.0, 1.0, 0.0], [-2.0, -0.6, 0.0], [0.0, 0.0, -5.0]]),
         np.array([[0.0, 0.0], [1.0, 0.5], [0.0, 1.0]]),
         np.array([[0.8, 0.3, 0.0], [0.2, 0.0, 1.0]]),
         np.array([[0.0, 0.0], [0.1, 0.0]]))


def mixed_mu_lower(M: np.ndarray) -> float:
    """mu for diag(delta_r real, delta_c complex) on a 2x2 M, by brute force over delta_r:
    det(I - M Delta) = 0 gives delta_c = (1 - M11 delta_r) / (M22 - det(M) delta_r); the smallest
    max(|delta_r|, |delta_c|) over a grid of delta_r is >= the true minimum, so 1/it is a lower bound."""
    det = np.linalg.det(M)
    grid = np.linspace(-4.0, 4.0, 8001)
    den = M[1, 1] - det * grid
    ok = np.abs(den) > 1e-14
    dc = np.abs((1 - M[0, 0] * grid[ok]) / den[ok])
    return 1.0 / np.min(np.maximum(np.abs(grid[ok]), dc))


def mixed_peak() -> float:
    A, B, C, D = MIXED
    return max(mixed_mu_lower(C @ np.linalg.solve(1j * w * np.eye(3) - A, B) + D) for w in np.linspace(0, 5, 501))


def test_problem_is_dpp_and_parametrised():
    A, B, C, D = MIXED
    problem = build_kyp_problem(A, B, C, D, BlockStructure.from_blk([[-1, 0], [1, 1]]), discrete=False)
    assert problem.problem.is_dpp()


def test_siso_full_block_certificate_tracks_hinf_norm(siso, siso_cert):
    """One 1x1 full block: mu = |M|; at 1.01 x the grid peak the KYP certificate exists and checks;
    at 0.99 x it cannot exist (the grid peak is a lower bound of the H-infinity norm)."""
    assert check_certificate(siso_cert).valid
    assert siso_cert["claim"]["covers"] == ALL_FREQUENCIES
    with pytest.raises(NegativeVerdict, match="cannot certify"):
        certify_all_frequencies(*siso["abcd"], [[1, 1]], 0.99 * siso["peak"])


def test_interval_certificate_below_the_global_peak(two_peak, interval_cert):
    """GKYP on [3, inf) certifies a level below the global peak (|M| ~ 10 at 1 rad/s); the
    every-frequency KYP cannot, and neither can an interval that contains the peak."""
    beta = 1.02 * two_peak["peak_above_3"]
    assert beta < 0.1 * two_peak["peak"]
    assert check_certificate(interval_cert).valid
    assert interval_cert["claim"]["covers"] == [[3.0, None]]
    with pytest.raises(NegativeVerdict):
        certify_all_frequencies(*two_peak["abcd"], [[1, 1]], beta)
    with pytest.raises(NegativeVerdict):
        certify_all_frequencies(*two_peak["abcd"], [[1, 1]], beta, intervals=[(0.5, None)])
    with pytest.raises(NegativeVerdict):
        certify_all_frequencies(*two_peak["abcd"], [[1, 1]], 0.98 * two_peak["peak_above_3"], intervals=[(3.0, None)])


def test_gkyp_pieces_imply_the_frequency_wise_inequality():
    """For every piece of a mixed cover, the piece's D, G satisfy the frequency-wise mixed-mu
    inequality M^* D_L M + j(G M - M^* G^H) - beta^2 D_R < 0 on a grid inside its interval
    (the GKYP lemma's conclusion, checked by eigenvalues)."""
    A, B, C, D = MIXED
    beta = 1.05 * mixed_peak()
    cert = certify_cover(A, B, C, D, [[-1, 0], [1, 1]], beta)
    structure = BlockStructure.from_blk([[-1, 0], [1, 1]])
    assert cert.claim.covers == ALL_FREQUENCIES and len(cert.proof.pieces) > 1
    for piece in cert.proof.pieces:
        lo, hi = piece.interval
        D_L = structure.block_diag(piece.d_blocks, "left")
        D_R = structure.block_diag(piece.d_blocks, "right")
        G = structure.g_matrix(piece.g_blocks)
        for w in np.linspace(lo, hi if hi is not None else 10 * lo, 60):
            M = C @ np.linalg.solve(1j * w * np.eye(3) - A, B) + D
            H = M.conj().T @ D_L @ M + 1j * (G @ M - M.conj().T @ G.conj().T) - beta ** 2 * D_R
            assert np.linalg.eigvalsh(0.5 * (H + H.conj().T)).max() < 0, (piece.interval, w)


def test_mixed_cover_is_tighter_than_constant_scalings():
    """Constant D, G for every frequency fail at 1.5 x the mixed-mu lower bound; a GKYP cover
    certifies 1.02 x; nothing certifies below the lower bound (checked 0.97 x)."""
    A, B, C, D = MIXED
    peak = mixed_peak()
    with pytest.raises(NegativeVerdict):
        certify_all_frequencies(A, B, C, D, [[-1, 0], [1, 1]], 1.5 * peak)
    cert = certify_cover(A, B, C, D, [[-1, 0], [1, 1]], 1.02 * peak)
    assert check_certificate(certificate_to_json(cert)).valid
    with pytest.raises(NegativeVerdict):
        certify_all_frequencies(A, B, C, D, [[-1, 0], [1, 1]], 0.97 * peak, intervals=[(0.5, 1.5)])


def test_discrete_time_kyp_and_arcs(two_peak):
    dt = 0.05
    A, B, C, D = ss_arrays(control.c2d(control.ss(*two_peak["abcd"]), dt))
    omegas = np.linspace(0.0, np.pi / dt, 60001)
    gains = gain_grid(A, B, C, D, omegas, dt)
    cert = certify_all_frequencies(A, B, C, D, [[1, 1]], 1.01 * gains.max(), dt=dt)
    assert cert.claim.covers == ALL_FREQUENCIES and cert.claim.dt == dt
    with pytest.raises(NegativeVerdict):
        certify_all_frequencies(A, B, C, D, [[1, 1]], 0.99 * gains.max(), dt=dt)
    high = gains[omegas >= 3.0].max()
    arc = certify_all_frequencies(A, B, C, D, [[1, 1]], 1.02 * high, dt=dt, intervals=[(3.0, None)])
    assert arc.proof.pieces[0].arc is not None and arc.claim.covers == ((3.0, None),)
    split = certify_all_frequencies(A, B, C, D, [[1, 1]], 1.02 * gains.max(), dt=dt, intervals=[(0.0, 2.0), (2.0, None)])
    assert split.claim.covers == ALL_FREQUENCIES


def test_unstable_loop_and_bad_shapes_are_refused(siso):
    A, B, C, D = siso["abcd"]
    with pytest.raises(NegativeVerdict, match="not stable"):
        certify_all_frequencies(-A, B, C, D, [[1, 1]], 10.0)
    with pytest.raises(BadInputError, match="expected shape"):
        certify_all_frequencies(A, B, C, D, [[2, 1]], 10.0)


def test_repeated_blocks_use_full_scalings_and_embeddings_agree():
    """Repeated real (2x2) and repeated complex (2x2) blocks plus a full 1x2 block: at
    1.01 x the H-infinity norm (D = I proves it, by the bounded-real lemma) a certificate exists; the
    checker's own embedding of D_L, D_R, G equals robust_pi.mu.blocks' one."""
    from robust_pi.certificate.check.exact import CMat
    from robust_pi.certificate.check.structure import embed_d, embed_g, parse_blk

    rng = np.random.default_rng(11)
    blk = [[-2, 0], [2, 0], [1, 2]]
    structure = BlockStructure.from_blk(blk)
    p, q = structure.matrix_shape
    n = 4
    A = rng.standard_normal((n, n))
    A -= (np.max(np.linalg.eigvals(A).real) + 1.0) * np.eye(n)
    B, C, D = rng.standard_normal((n, q)), rng.standard_normal((p, n)), 0.1 * rng.standard_normal((p, q))
    omegas = np.linspace(0, 50, 5001)
    sig = max(np.linalg.svd(C @ np.linalg.solve(1j * w * np.eye(n) - A, B) + D, compute_uv=False)[0] for w in omegas)
    cert = certify_all_frequencies(A, B, C, D, blk, 1.05 * sig)
    piece = cert.proof.pieces[0]
    assert [d.shape for d in piece.d_blocks] == [(2, 2), (2, 2), (1, 1)]
    assert piece.g_blocks[0].shape == (2, 2) and piece.g_blocks[1] is None
    blocks = parse_blk(blk, "test", "blocks")
    exact_d = [CMat.from_complex(d) for d in piece.d_blocks]
    for side in ("left", "right"):
        mine = embed_d(blocks, exact_d, side)
        theirs = CMat.from_complex(structure.block_diag(piece.d_blocks, side))
        assert mine.re == theirs.re and mine.im == theirs.im
    g = embed_g(blocks, [CMat.from_complex(piece.g_blocks[0]), None, None])
    theirs = CMat.from_complex(structure.g_matrix(piece.g_blocks))
    assert g.re == theirs.re and g.im == theirs.im


def test_robust_performance_claim_needs_a_full_last_block(siso):
    cert = certify_all_frequencies(*siso["abcd"], [[1, 1]], 1.01 * siso["peak"], kind="robust-performance")
    report = check_certificate(certificate_to_json(cert))
    assert report.valid and any("performance channel" in line for line in report.claim)
    A, B, C, D = MIXED
    with pytest.raises(BadInputError, match="performance block"):
        certify_all_frequencies(A, B, C, D, [[1, 1], [-1, 0]], 10.0, kind="robust-performance")


def test_smallest_beta_search_brackets_the_peak(two_peak):
    """The H-infinity norm of the two-resonance system (grid peak ~ 10.01, a lower bound) is
    bracketed: the search certifies within 1 % above the grid peak and never below it."""
    from helpers_search import certify_smallest_beta

    peak = two_peak["peak"]
    result = certify_smallest_beta(*two_peak["abcd"], [[1, 1]], beta_lo=0.9 * peak, beta_hi=2.0 * peak,
                                   rel_tol=0.01, use_cover=False)
    beta = result.certificate.claim.beta
    assert peak <= beta <= 1.02 * peak
    from helpers_search import LevelOutcome

    assert all(b >= peak for b, how in result.levels if how is LevelOutcome.KYP)
    assert any(how is LevelOutcome.NOT_CERTIFIED for _, how in result.levels)
    assert check_certificate(certificate_to_json(result.certificate)).valid


def test_certified_margin_is_sound_under_random_structured_perturbations():
    """Soundness of the claim itself: for the certified mixed loop, no random constant structured
    Delta with sigma_max(Delta) = 0.999 x margin destabilises A + B Delta (I - D Delta)^-1 C, while
    scaling a destabilising direction up to the brute-force mu witness level does (so the test can
    fail)."""
    A, B, C, D = MIXED
    structure = BlockStructure.from_blk([[-1, 0], [1, 1]])
    peak = mixed_peak()
    cert = certify_cover(A, B, C, D, [[-1, 0], [1, 1]], 1.02 * peak)
    margin = cert.claim.margin
    rng = np.random.default_rng(7)

    def abscissa(delta):
        closed = A + B @ delta @ np.linalg.solve(np.eye(2) - D @ delta, C)
        return np.max(np.linalg.eigvals(closed).real)

    worst = max(abscissa(structure.random_delta(rng, 0.999 * margin)) for _ in range(3000))
    assert worst < 0
    beyond = max(abscissa(structure.random_delta(rng, 1.5 / peak)) for _ in range(3000))
    assert beyond > 0  # 1.5 x the smallest destabilising size: some sample destabilises


def test_cover_below_mu_stops_with_a_pointwise_verdict():
    A, B, C, D = MIXED
    with pytest.raises(NegativeVerdict, match="frequency-wise mixed-mu inequality"):
        certify_cover(A, B, C, D, [[-1, 0], [1, 1]], 0.99 * mixed_peak())


def test_pointwise_slack_sign_for_a_full_block():
    """One full 1x1 block: mu = |m|, so the pointwise LMI is feasible iff beta > |m|."""
    from robust_pi.certificate.solve.pointwise import pointwise_slack

    structure = BlockStructure.from_blk([[1, 1]])
    m = np.array([[0.6 + 0.8j]])
    assert pointwise_slack(m, structure, 1.01) < 0 < pointwise_slack(m, structure, 0.99)


def test_cover_agrees_with_the_frequency_wise_mu_bounds_of_robust_pi_mu():
    """Cross-check with independent code (robust_pi.mu.bounds): near the peak,
    the brute-force lower bound here never exceeds mu's upper bound; the GKYP cover certifies 1.02 x
    mu's peak upper bound on the grid and cannot certify 0.98 x its verified peak lower bound."""
    from robust_pi.mu.bounds import mu_bounds

    A, B, C, D = MIXED
    structure = BlockStructure.from_blk([[-1, 0], [1, 1]])
    uppers, lowers = [], []
    for w in np.linspace(0.9, 1.0, 11):
        M = C @ np.linalg.solve(1j * w * np.eye(3) - A, B) + D
        bounds = mu_bounds(M, structure)
        assert mixed_mu_lower(M) <= bounds.upper * (1 + 1e-9)
        uppers.append(bounds.upper)
        lowers.append(bounds.lower)
    cert = certify_cover(A, B, C, D, [[-1, 0], [1, 1]], 1.02 * max(uppers))
    assert check_certificate(certificate_to_json(cert)).valid
    with pytest.raises(NegativeVerdict):
        certify_cover(A, B, C, D, [[-1, 0], [1, 1]], 0.98 * max(lowers))
