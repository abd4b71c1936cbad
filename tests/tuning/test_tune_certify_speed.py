"""The GKYP cover on a loop whose μ peak is at low frequency (tests/tuning/data/README.md): pieces
are refined in log frequency near 0, the certificate passes the exact checker, and the level it
proves is within 3 % of the design-grid bound."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from robust_pi.certificate import certificate_to_json, certify_cover, check_certificate
from robust_pi.certificate.solve.cover import LOW_BAND, _too_narrow, split
from robust_pi.certificate.solve.piece import sample_frequencies
from robust_pi.errors import NegativeVerdict

DATA = np.load(Path(__file__).parent / "data" / "default_loop_abcd.npz")
DT = float(DATA["dt"])
NYQUIST = np.pi / DT


def test_low_band_splits_are_geometric_and_the_piece_at_zero_shrinks():
    assert split((0.0, 0.01 * NYQUIST), DT) == [(0.0, 0.01 * NYQUIST / 8), (0.01 * NYQUIST / 8, 0.01 * NYQUIST)]
    lo, hi = 0.1, 10.0
    assert split((lo, hi), DT)[0][1] == pytest.approx(1.0)
    assert split((0.5 * NYQUIST, NYQUIST), DT)[0][1] == pytest.approx(0.75 * NYQUIST)   # high band: arithmetic
    assert split((0.0, NYQUIST / 4), DT)[0][1] == pytest.approx(NYQUIST / 8)             # above the low band
    assert not _too_narrow((0.04, 0.041), DT, 1e-3) and _too_narrow((0.04, 0.04002), DT, 1e-3)
    assert _too_narrow((0.0, 1e-7 * NYQUIST), DT, 1e-3) and not _too_narrow((0.0, 1e-5 * NYQUIST), DT, 1e-3)
    assert LOW_BAND * NYQUIST > 0.04                   # the test loop's peak lies in the low band
    assert min(sample_frequencies((0.0, 1.0), DATA["A"], DT)) > 0    # never M(1) for the block scaling


def test_low_frequency_peak_is_certified_and_rechecked_exactly():
    blocks = [list(map(int, b)) for b in DATA["blk"]]
    peak = float(np.max(DATA["grid_mu"]))
    beta = 1.03 * peak
    cert = certify_cover(DATA["A"], DATA["B"], DATA["C"], DATA["D"], blocks, beta, dt=DT, kind="robust-performance",
                         names=["k", "tau", "unmodelled", "performance"])
    report = check_certificate(certificate_to_json(cert))
    assert report.valid, report.lines
    pieces = cert.proof.pieces
    assert pieces[0].interval[0] == 0.0 and pieces[-1].interval[1] is None
    assert all(a.interval[1] == b.interval[0] for a, b in zip(pieces[:-1], pieces[1:]))   # no gap


def test_level_below_the_grid_bound_is_refused():
    """At 0.9 × the grid peak no cover exists: the fast D/G bound there is within 1e-3 of the D-G LMI
    optimum (tests/mu/test_mu_grid_dstep.py), so no constant D, G satisfy the frequency-wise inequality at the
    peak frequency at this level, and the search must end with a negative verdict (not a certificate)."""
    blocks = [list(map(int, b)) for b in DATA["blk"]]
    with pytest.raises(NegativeVerdict):
        certify_cover(DATA["A"], DATA["B"], DATA["C"], DATA["D"], blocks, 0.9 * float(np.max(DATA["grid_mu"])), dt=DT,
                      kind="robust-performance", names=["k", "tau", "unmodelled", "performance"])


def test_a_nearby_built_problem_is_reused():
    """Adjacent pieces whose block-scaling exponents differ by <= NEARBY_EXPONENT share one built
    (compiled) problem; a piece whose scaling is far builds its own."""
    from robust_pi.certificate.solve.certificate import piece_solver, validated_system
    from robust_pi.certificate.solve.piece import NEARBY_EXPONENT

    blocks = [list(map(int, b)) for b in DATA["blk"]]
    system, structure = validated_system(DATA["A"], DATA["B"], DATA["C"], DATA["D"], blocks, None)
    solver = piece_solver(system, structure, dt=DT, eps=1e-6, bits=48)
    beta = 1.03 * float(np.max(DATA["grid_mu"]))
    a, b, far = (2.454369260617026, 19.634954084936208), (19.634954084936208, 39.269908169872416), (0.0, 0.3)
    ea, eb, ef = (solver.scaling_for(i).exponents for i in (a, b, far))
    assert max(abs(x - y) for x, y in zip(ea, eb)) <= NEARBY_EXPONENT < max(abs(x - y) for x, y in zip(ea, ef))
    solver.solve(a, beta)
    piece = solver.solve(b, beta)
    assert len(solver.cache) == 1 and piece.slack <= -1e-6
    solver.solve(far, beta)
    assert len(solver.cache) == 2


def test_low_band_initial_cover_tiles_and_certifies_with_fewer_solves():
    """CoverOptions(low_band_splits=3) (what certify_gains uses) starts with the octaves the low-band
    refinement reaches anyway: the same frequencies covered, a certificate the checker accepts."""
    from robust_pi.certificate.solve.cover import CoverOptions, initial_cover

    pieces = initial_cover(DATA["A"], DT, CoverOptions(low_band_splits=3))
    assert pieces[0][0] == 0.0 and pieces[-1][1] is None
    assert all(a[1] == b[0] for a, b in zip(pieces[:-1], pieces[1:]))
    assert pieces[1] == (NYQUIST / 4 / 64, NYQUIST / 4 / 8)
    blocks = [list(map(int, b)) for b in DATA["blk"]]
    cert = certify_cover(DATA["A"], DATA["B"], DATA["C"], DATA["D"], blocks, 1.03 * float(np.max(DATA["grid_mu"])),
                         dt=DT, kind="robust-performance", names=["k", "tau", "unmodelled", "performance"],
                         cover=CoverOptions(low_band_splits=3))
    assert check_certificate(certificate_to_json(cert)).valid
