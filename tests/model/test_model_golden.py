"""The engine without the optional heading stages is bit-identical to commit f1e4f0d (helpers_model.py)."""

from __future__ import annotations

import dataclasses

import numpy as np

from robust_pi.model.lti import LtiStage
from robust_pi.model.params import FirmwareParams

from helpers_model import GOLDEN, golden_runs

FW = dataclasses.replace(FirmwareParams.nominal(), heading_kp=12.0, heading_ki=60.0)


def test_engine_without_stages_is_bit_identical_to_the_saved_runs():
    saved = np.load(GOLDEN)
    now = golden_runs(FW)
    assert set(saved.files) == set(now)
    for name in saved.files:
        np.testing.assert_array_equal(now[name], saved[name], err_msg=name)


def test_an_explicit_identity_filter_changes_nothing():
    """F(z) = 1 (no states) runs the filter step and gives the same bits as no filter."""
    plain, ident = golden_runs(FW), golden_runs(dataclasses.replace(FW, heading_filter=LtiStage()))
    for name in plain:
        np.testing.assert_array_equal(ident[name], plain[name], err_msg=name)
