"""Exact positivity (Sturm) and the weight objects."""

import numpy as np
import pytest
from flint import fmpq, fmpq_poly

from robust_pi.errors import BadInputError
from robust_pi.uncertain.proofs.sturm import positive_on, to_fmpq
from robust_pi.uncertain.weighting.weights import ContinuousWeight, DiscreteWeight, nyquist_boost


def test_positive_on_intervals():
    p = fmpq_poly([2, -3, 1])  # (x - 1)(x - 2)
    assert positive_on(p, fmpq(0), fmpq(9, 10))
    assert not positive_on(p, fmpq(0), fmpq(3, 2))
    assert positive_on(p, fmpq(21, 10), None)
    assert not positive_on(p, fmpq(2), None)          # zero at the endpoint: not strictly positive
    assert not positive_on(fmpq_poly([1, -2, 1]), fmpq(0), fmpq(2))  # double root at 1 inside
    tiny = fmpq_poly([fmpq(1, 10**12), 0, 1])         # x^2 + 1e-12 > 0 everywhere
    assert positive_on(tiny, fmpq(-5), None)
    assert not positive_on(fmpq_poly([-fmpq(1, 10**12), 0, 1]), fmpq(-1), fmpq(1))


def test_to_fmpq_is_exact():
    assert to_fmpq(0.1) == fmpq(3602879701896397, 36028797018963968)
    assert to_fmpq(3) == fmpq(3)


def test_weights_responses_and_realisations():
    w = ContinuousWeight(b1=0.03, b0=0.01, a1=0.012)
    omega = np.logspace(-1, 3, 20)
    np.testing.assert_allclose(w.ss()(1j * omega), w.response(omega), rtol=1e-12)
    d = w.tustin(0.005).times(nyquist_boost(0.8, 0.005))
    z = np.exp(1j * omega * 0.005)
    np.testing.assert_allclose(d.ss()(z), d.response(omega), rtol=1e-10)
    assert abs(nyquist_boost(0.8, 0.005).response(np.pi / 0.005)) == pytest.approx(9.0)
    assert abs(nyquist_boost(0.8, 0.005).response(0.0)) == pytest.approx(1.0)


@pytest.mark.parametrize("kwargs", [dict(b1=0.1, b0=0.0, a1=0.1), dict(b1=0.1, b0=0.1, a1=-1.0)])
def test_bad_continuous_weight(kwargs):
    with pytest.raises(BadInputError, match="b0 > 0"):
        ContinuousWeight(**kwargs)


def test_bad_discrete_weight():
    with pytest.raises(BadInputError, match="stable"):
        DiscreteWeight(num=(1.0, 0.0), den=(-1.5,), dt=0.005)
    with pytest.raises(BadInputError, match="len"):
        DiscreteWeight(num=(1.0,), den=(0.5,), dt=0.005)
