"""The certificate of a tuned-style discrete closed loop passes the exact checker; tampering with
its claim or its system makes it fail (docs/formats.md §certificate certificate@1)."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from robust_pi.certificate import certificate_to_json, certify_cover, check_certificate
from dev_heading import dev_loop
from robust_pi.tuning.genplant import build_generalised_plant, closed_loop
from robust_pi.tuning.weights import TransferWeight


@pytest.fixture(scope="module")
def certificate_doc():
    loop = dev_loop()
    gp = build_generalised_plant(loop, TransferWeight(num=(1.0, 4.0), den=(1.0, 0.004)),
                                 TransferWeight(num=(0.1,), den=(1.0,)))
    M = closed_loop(gp, 5.0, 5.0)
    cert = certify_cover(M.A, M.B, M.C, M.D, [list(b) for b in gp.blk_robust_performance], 1.5, dt=0.005,
                         kind="robust-performance", names=["k", "p", "unmodelled", "performance"])
    return certificate_to_json(cert)


def test_certificate_passes_the_exact_check(certificate_doc):
    report = check_certificate(copy.deepcopy(certificate_doc))
    assert report.valid, report.lines


def _find_margin(doc):
    return doc["claim"]["margin"]


def test_raised_margin_is_rejected(certificate_doc):
    doc = copy.deepcopy(certificate_doc)
    doc["claim"]["margin"] = _find_margin(doc) * 1.5
    assert not _valid(doc)


def test_changed_system_entry_is_rejected(certificate_doc):
    doc = copy.deepcopy(certificate_doc)
    A = np.array(doc["system"]["A"], dtype=float)
    i = np.unravel_index(np.argmax(np.abs(A)), A.shape)
    A[i] *= 1.5
    doc["system"]["A"] = A.tolist()
    assert not _valid(doc)


def _valid(doc) -> bool:
    try:
        return check_certificate(doc).valid
    except Exception:          # a malformed certificate is also not a valid one
        return False
