"""UncertainParameter: normalisation p = centre + scale*delta and its inverse."""

import pytest
from hypothesis import given
from hypothesis import strategies as st

from robust_pi.errors import BadInputError
from robust_pi.uncertain.plant.parameters import UncertainParameter


def test_asymmetric_range_is_centred_at_midpoint():
    p = UncertainParameter(name="k", nominal=0.95, lo=0.7, hi=1.06, unit="1")
    assert p.value(-1.0) == pytest.approx(0.7, abs=1e-15)
    assert p.value(1.0) == pytest.approx(1.06, abs=1e-15)
    assert p.value(0.0) == pytest.approx(0.88, abs=1e-15)
    assert p.nominal_delta == pytest.approx((0.95 - 0.88) / 0.18, abs=1e-14)
    assert p.block == [-1, 0]


@given(st.floats(-1.0, 1.0))
def test_round_trip(delta):
    p = UncertainParameter(name="tau", nominal=0.02, lo=0.01, hi=0.05, unit="s", repeats=2)
    assert p.to_delta(p.value(delta)) == pytest.approx(delta, abs=1e-12)
    assert p.block == [-2, 0]


def test_scaled_keeps_centre():
    p = UncertainParameter(name="k", nominal=1.0, lo=0.8, hi=1.0, unit="1").scaled(2.0)
    assert (p.lo, p.hi) == pytest.approx((0.7, 1.1))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(nominal=2.0, lo=0.0, hi=1.0), "lo <= nominal <= hi"),
        (dict(nominal=0.5, lo=1.0, hi=0.0), "lo <= nominal <= hi"),
        (dict(nominal=float("nan"), lo=0.0, hi=1.0), "finite"),
        (dict(nominal=0.5, lo=0.0, hi=1.0, repeats=0), "repeats"),
    ],
)
def test_bad_parameters_rejected(kwargs, match):
    with pytest.raises(BadInputError, match=match):
        UncertainParameter(name="x", unit="1", **kwargs)


def test_out_of_range_values_rejected():
    p = UncertainParameter(name="x", nominal=0.5, lo=0.0, hi=1.0, unit="1")
    with pytest.raises(BadInputError, match="outside the range"):
        p.to_delta(1.5)
    with pytest.raises(BadInputError, match=r"\[-1, 1\]"):
        p.value(1.5)
