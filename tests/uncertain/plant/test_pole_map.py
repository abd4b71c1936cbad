"""The rational pole map (robust_pi.uncertain.plant.pole_map): same set, no pole at z = 1 for any real delta, no mu floor."""

import math

import control
import numpy as np
import pytest

from robust_pi.formulation.loader import load_formulation
from robust_pi.mu.grid_dstep import fast_dg_step
from robust_pi.tuning.freqdata import closed_loop_response, frequency_data
from robust_pi.tuning.genplant import build_generalised_plant
from robust_pi.tuning.loop import close_upper, uncertain_loop
from robust_pi.uncertain.plant.discrete import discretise
from robust_pi.uncertain.plant.pole_map import FloorFreeHeadingPlant, RationalPoleMap

TC = 0.005


@pytest.fixture
def pair(plant):
    base = discretise(plant, TC, weight=plant.weight.tustin(TC))
    return base, FloorFreeHeadingPlant.of(base)


def test_map_keeps_the_set_and_never_reaches_the_unit_circle(pair):
    base, ff = pair
    m = ff.pole_map
    assert m.pole(-1.0) == pytest.approx(base.pole.lo, rel=1e-12)
    assert m.pole(1.0) == pytest.approx(base.pole.hi, rel=1e-12)
    inside = np.array([m.phi(d) for d in np.linspace(-1.0, 1.0, 201)])
    assert np.all(np.diff(inside) > 0) and inside[0] == pytest.approx(-1.0) and inside[-1] == pytest.approx(1.0)
    wide = np.array([m.pole(d) for d in np.linspace(-1e3, 1e3, 20001)])
    assert np.all(wide >= 0.0) and np.all(wide < 1.0)
    for phi in (-1.0, -0.3, 0.0, 0.7, 1.0):
        assert m.phi(m.delta_of_phi(phi)) == pytest.approx(phi, abs=1e-12)
    # the linear coordinate reaches a = 1 at phi* = (1 - a0)/s, just outside the set
    assert base.pole.centre + base.pole.scale * ((1 - base.pole.centre) / base.pole.scale) == pytest.approx(1.0)


@pytest.mark.parametrize("dk, d, dc", [(0.3, 0.5, 0.2), (-1.0, -1.0, -0.5), (0.7, 1.0, 0.9 + 0.1j), (0.1, 1.8, 0.3),
                                       (-0.4, -1.4, -0.2j)])
def test_lft_equals_the_linear_lft_at_the_mapped_pole(pair, dk, d, dc):
    base, ff = pair
    phi = ff.pole_map.phi(d)
    new = close_upper(ff.lft(), np.diag([dk, d, d, d, d, 0.0]))
    old = close_upper(base.lft(), np.diag([dk, phi, phi, 0.0]))
    z = np.exp(1j * np.array([0.01, 1.0, 15.0, 200.0, 600.0]) * TC)
    for zi in z:
        rn, ro = complex(new(zi)), complex(old(zi))
        assert abs(rn - ro) <= 1e-9 * abs(ro)
    # the complex channel too: the unmodelled block's input/output rows are the same channels
    assert ff.lft().ninputs == base.lft().ninputs + 2 and ff.blocks == [[-1, 0], [-4, 0], [1, 1]]


def _dc_mu(disc, kp, ki):
    """Grid upper bound of mu over the uncertainty blocks at omega = 1e-4 rad/s (W_d scaled to ~0)."""
    w = load_formulation("formulations/robust-pi-v1.toml").weights
    loop = uncertain_loop(disc)
    gp = build_generalised_plant(loop, w.performance, w.effort, 1e-6)
    fd = frequency_data(gp.system, np.array([1e-4]), gp.period)
    Ms = gp.uncertainty_part(closed_loop_response(fd, kp, ki))
    return float(fast_dg_step(Ms, gp.blocks(False)).upper[0])


@pytest.mark.parametrize("kp, ki", [(2.0, 1.0), (20.0, 10.0)])
def test_the_linear_map_has_a_controller_independent_dc_floor_the_rational_map_has_not(pair, kp, ki):
    """Linear: mu(omega -> 0) = 1/phi* = s/(1 - a0) for any PI (pole_map docstring): the bound is attained,
    since at phi = phi* the loop with any integrating PI has a closed-loop pole at z = 1. Rational: well below."""
    base, ff = pair
    phi_star = (1.0 - base.pole.centre) / base.pole.scale
    assert _dc_mu(base, kp, ki) == pytest.approx(1.0 / phi_star, rel=1e-6)
    plant = close_upper(base.lft(), np.diag([0.0, phi_star, phi_star, 0.0]))
    pi = control.tf([kp + ki * TC, -kp], [1.0, -1.0], TC)
    poles = np.linalg.eigvals(control.feedback(control.ss(pi) * plant, 1).A)
    assert np.min(np.abs(poles - 1.0)) < 1e-6
    assert _dc_mu(ff, kp, ki) < 0.8 / phi_star


def test_map_rejects_a_pole_range_touching_the_unit_interval_ends():
    class P:
        lo, hi, centre, scale = 0.0, 0.9, 0.45, 0.45

    with pytest.raises(Exception, match="strictly inside"):
        RationalPoleMap.of(P())
    assert math.isfinite(RationalPoleMap(a0=0.5, s=0.2, x0=1.0, xs=0.5).pole(3.0))
