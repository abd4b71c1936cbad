"""Dynamic D-G multipliers: the augmented-system identity, certificates, and tampering.

The identity test evaluates both sides at a frequency with random multipliers: the quadratic form
of Pi~ on H(j w) u equals u^* (M^* D_L M + j (G M - M^* G^H) - beta^2 D_R) u built directly from
D_i(j w) = (psi (x) I)^* X_i (psi (x) I), G_i likewise (independent numpy code).
"""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from helpers_dynamic import certify_dynamic, to_float
from robust_pi.certificate.check.certificate import check_certificate
from robust_pi.certificate.check.dynamic import augmented_system, dynamic_multiplier
from robust_pi.certificate.check.exact import CMat, to_fmpq
from robust_pi.certificate.check.kyp import real_cmat
from robust_pi.certificate.check.schema import certificate_to_json
from robust_pi.certificate.check.structure import parse_blk
from robust_pi.errors import NegativeVerdict
from robust_pi.mu.blocks import BlockStructure
from test_cert_certify import MIXED, mixed_peak


def _herm(rng, k):
    Z = rng.standard_normal((k, k)) + 1j * rng.standard_normal((k, k))
    return 0.5 * (Z + Z.conj().T)


def test_augmented_system_reproduces_the_dynamic_mixed_mu_quantity():
    rng = np.random.default_rng(4)
    blk = [[-2, 0], [1, 0], [1, 2]]
    structure, blocks = BlockStructure.from_blk(blk), parse_blk(blk, "t", "blocks")
    p, q = structure.matrix_shape
    n, poles, beta = 3, [-0.7, -2.5], 1.3
    A = rng.standard_normal((n, n)) - 3 * np.eye(n)
    B, C, Dm = rng.standard_normal((n, q)), rng.standard_normal((p, n)), rng.standard_normal((p, q))
    r = len(poles)
    X = [_herm(rng, (r + 1) * b.d_size) for b in blocks]
    Y = [_herm(rng, (r + 1) * b.m) if b.kind == "real" else None for b in blocks]
    H = [to_float(m) for m in augmented_system(*(real_cmat(x) for x in (A, B, C, Dm)), [to_fmpq(x) for x in poles])]
    Pi = dynamic_multiplier(blocks, [CMat.from_complex(x) for x in X],
                            [None if y is None else CMat.from_complex(y) for y in Y], to_fmpq(beta) ** 2, r)
    Pi = np.array([[float(Pi.re[i, j]) + 1j * float(Pi.im[i, j]) for j in range(Pi.shape[1])]
                   for i in range(Pi.shape[0])])
    w = 0.8
    Hw = H[2] @ np.linalg.solve(1j * w * np.eye(H[0].shape[0]) - H[0], H[1]) + H[3]
    lhs = Hw.conj().T @ Pi @ Hw
    psi = np.concatenate([[1.0], 1.0 / (1j * w - np.array(poles))])[:, None]
    M = C @ np.linalg.solve(1j * w * np.eye(n) - A, B) + Dm
    D_blocks = [(np.kron(psi, np.eye(b.d_size))).conj().T @ x @ np.kron(psi, np.eye(b.d_size)) for b, x in zip(blocks, X)]
    G_blocks = [None if y is None else np.kron(psi, np.eye(b.m)).conj().T @ y @ np.kron(psi, np.eye(b.m))
                for b, y in zip(blocks, Y)]
    D_L, D_R = structure.block_diag(D_blocks, "left"), structure.block_diag(D_blocks, "right")
    G = structure.g_matrix(G_blocks)
    rhs = M.conj().T @ D_L @ M + 1j * (G @ M - M.conj().T @ G.conj().T) - beta ** 2 * D_R
    assert np.allclose(lhs, rhs, rtol=1e-10, atol=1e-10)


@pytest.fixture(scope="module")
def dynamic_cert():
    A, B, C, D = MIXED
    cert = certify_dynamic(A, B, C, D, [[-1, 0], [1, 1]], 1.02 * mixed_peak())
    return json.loads(json.dumps(certificate_to_json(cert)))


def test_one_dynamic_piece_certifies_near_mu_where_constant_scalings_fail(dynamic_cert):
    """Constant D, G fail at 1.5 x the mu lower bound (test_cert_certify); one dynamic piece with one
    pole certifies 1.02 x, exactly checked; below the lower bound nothing can (0.98 x)."""
    report = check_certificate(dynamic_cert)
    assert report.valid and len(dynamic_cert["proof"]["pieces"]) == 1
    assert dynamic_cert["proof"]["method"] == "kyp-dynamic-dg"
    A, B, C, D = MIXED
    with pytest.raises(NegativeVerdict):
        certify_dynamic(A, B, C, D, [[-1, 0], [1, 1]], 0.98 * mixed_peak(), poles=[-0.5, -1.0, -2.0])


def test_dynamic_certificate_tampering_is_rejected(dynamic_cert):
    def check(edit):
        doc = copy.deepcopy(dynamic_cert)
        edit(doc)
        return check_certificate(doc)

    def negate_positivity(doc):
        m = doc["proof"]["pieces"][0]["dynamic"]["positivity"][0]
        m["re"] = [[-x for x in row] for row in m["re"]]
    assert not check(negate_positivity).valid

    def unstable_pole(doc):
        doc["proof"]["pieces"][0]["dynamic"]["poles"][0] *= -1
    report = check(unstable_pole)
    assert not report.valid and any("basis poles" in f for f in report.failures)

    def lower_beta(doc):
        doc["claim"]["beta"] *= 0.9
        doc["claim"]["margin"] /= 0.9
    assert any("augmented system" in f for f in check(lower_beta).failures)


def test_discrete_dynamic_certificate_on_the_stored_heading_loop():
    """The stored heading loop (data/heading-dev-cert.json, an 11-piece cover at beta ~ 0.635):
    one dynamic piece with the default pole certifies the same beta."""
    from pathlib import Path

    doc = json.loads((Path(__file__).parent / "data" / "heading-dev-cert.json").read_text())
    A, B, C, D = (np.array(doc["system"][k]) for k in "ABCD")
    cert = certify_dynamic(A, B, C, D, doc["claim"]["uncertainty"]["blocks"], doc["claim"]["beta"],
                           dt=doc["claim"]["time"]["dt"])
    assert check_certificate(certificate_to_json(cert)).valid and len(cert.proof.pieces) == 1


def test_dynamic_certificate_margin_is_sound(dynamic_cert):
    """No random constant structured Delta with sigma_max = 0.999 x margin destabilises the loop."""
    A, B, C, D = MIXED
    structure = BlockStructure.from_blk([[-1, 0], [1, 1]])
    margin = dynamic_cert["claim"]["margin"]
    rng = np.random.default_rng(9)
    worst = -np.inf
    for _ in range(3000):
        delta = structure.random_delta(rng, 0.999 * margin)
        closed = A + B @ delta @ np.linalg.solve(np.eye(2) - D @ delta, C)
        worst = max(worst, np.max(np.linalg.eigvals(closed).real))
    assert worst < 0
