"""The heading LFTs equal the directly built models (frequency responses to 1e-10)."""

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robust_pi.errors import BadInputError
from robust_pi.uncertain.plant.discrete import discrete_heading_model, discretise
from robust_pi.uncertain.plant.heading import heading_model

DELTAS = [(0.0, 0.0, 0.0), (1.0, -1.0, 0.0), (0.3, -0.7, 0.5), (1.0, 1.0, -1.0), (-1.0, -1.0, 0.6 + 0.8j),
          (-0.2, 0.9, -0.6j)]
OMEGA = np.logspace(-2, np.log10(600.0), 80)


def _rel_err(a, b):
    return np.max(np.abs(a - b) / np.abs(b))


@pytest.mark.parametrize("dk, dt, dc", DELTAS)
def test_continuous_lft_equals_direct_model(plant, dk, dt, dc):
    closed = plant.closed(dk, dt, dc).response(OMEGA)[0, 0]
    direct = heading_model(plant.k.value(dk), plant.tau.value(dt))(1j * OMEGA)
    direct = direct * (1.0 + dc * plant.weight.response(OMEGA))
    assert _rel_err(closed, direct) < 1e-10


def test_continuous_api(plant):
    assert plant.blocks == [[-1, 0], [-1, 0], [1, 1]]
    M = plant.lft()
    assert (M.ninputs, M.noutputs) == (4, 4)
    nominal = plant.nominal()
    assert nominal.nstates == 2
    np.testing.assert_allclose((1e-9j * nominal(1e-9j)).real, 0.95, rtol=1e-8)  # s P(s) -> k as s -> 0
    corners = plant.corners()
    assert {c.deltas for c in corners} == {(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)}
    for c in corners:
        direct = heading_model(c.values["k"], c.values["tau"])
        assert _rel_err(c.system(1j * OMEGA), direct(1j * OMEGA)) < 1e-10


def test_delta_outside_unit_ball_rejected(plant):
    with pytest.raises(BadInputError, match="<= 1"):
        plant.closed(1.5, 0.0)


@pytest.mark.parametrize("n", [0, 1, 2, 3])
@pytest.mark.parametrize("dk, da, dc", DELTAS)
def test_discrete_lft_equals_direct_model(plant, n, dk, da, dc):
    Tc = 0.005
    d = discretise(plant, Tc, weight=plant.weight.tustin(Tc), delay_samples=n)
    omega = np.linspace(0.05, np.pi / Tc, 80)
    a, c = d.curve(da)
    direct = discrete_heading_model(d.k.value(dk), a, c, Tc, n)(np.exp(1j * omega * Tc))
    z = np.exp(1j * omega * Tc)
    # rate-additive Delta_c (discrete.py): k G_ref W_d Delta_c with G_ref = Tc z^-n/(z - 1)
    direct = direct + dc * d.k.value(dk) * Tc * z ** (-n) / (z - 1.0) * d.weight.response(omega)
    assert _rel_err(d.closed(dk, da, dc).response(omega)[0, 0], direct) < 1e-10


def test_discrete_corners_are_exact_zoh_with_integer_delay(plant):
    Tc = 0.005
    d = discretise(plant, Tc, weight=plant.weight.tustin(Tc))
    assert d.blocks == [[-1, 0], [-2, 0], [1, 1]]
    assert d.delay_samples == 2 and d.residual_delay == pytest.approx((-0.005, 0.005))
    z = np.exp(1j * np.linspace(0.05, np.pi / Tc, 60) * Tc)
    delay = control.tf([1.0], [1.0, 0.0, 0.0], Tc)
    for c in d.corners():
        zoh = control.sample_system(heading_model(c.values["k"], c.values["tau"]), Tc, "zoh") * delay
        assert _rel_err(c.system(z), zoh(z)) < 1e-10
    nominal = d.nominal()
    assert nominal.nstates == 4 and nominal.dt == Tc
    zoh = control.sample_system(heading_model(0.95, 0.02), Tc, "zoh") * delay
    assert _rel_err(nominal(z), zoh(z)) < 1e-10


@given(dk=st.floats(-1, 1), dt=st.floats(-1, 1), re=st.floats(-0.7, 0.7), im=st.floats(-0.7, 0.7))
@settings(max_examples=40, deadline=None)
def test_lft_property_random_deltas(dk, dt, re, im):
    """Random points of the uncertainty set: continuous LFT = direct model (1e-10)."""
    from robust_pi.uncertain.plant.parameters import UncertainParameter
    from robust_pi.uncertain.plant.heading import UncertainHeadingPlant
    from robust_pi.uncertain.weighting.weights import ContinuousWeight

    plant = UncertainHeadingPlant(
        k=UncertainParameter(name="k", nominal=0.95, lo=0.70, hi=1.06, unit="1"),
        tau=UncertainParameter(name="tau", nominal=0.02, lo=0.01, hi=0.05, unit="s"),
        delay_lo=0.005, delay_hi=0.015, neglected_lag=0.008, weight=ContinuousWeight(b1=0.03, b0=0.01, a1=0.012))
    dc = complex(re, im)
    direct = heading_model(plant.k.value(dk), plant.tau.value(dt))(1j * OMEGA) * (1 + dc * plant.weight.response(OMEGA))
    assert _rel_err(plant.closed(dk, dt, dc).response(OMEGA)[0, 0], direct) < 1e-10
