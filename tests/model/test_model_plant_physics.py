"""Pieces of the plant model: normal loads, friction limits, floor map, sensors, firmware."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from robust_pi.model.engine import layout as L
from robust_pi.model.engine.pack import pack
from robust_pi.model.engine.physics import floor_mu, normal_loads, rhs
from robust_pi.model.firmware import heading_pi, speed_pi
from robust_pi.model.params import (FirmwareParams, FloorMap, FloorPatch, ManoeuvreSpec,
                                    PlantParams, SensorParams)
from robust_pi.model.sensors import encoder_count, encoder_speed


def _row(plant=None, firmware=None, floor=FloorMap()):
    packed = pack(plant or PlantParams.nominal(), firmware or FirmwareParams(), SensorParams(),
                  floor, ManoeuvreSpec(name="x", duration=0.1), None)
    return packed, packed.par[0]


def _loads(par, ax=0.0, ay=0.0, factors=(1.0, 1.0, 1.0, 1.0)):
    hold = np.zeros(L.NHOLD)
    hold[L.HN0:L.HN0 + 4] = factors
    hold[L.HAX], hold[L.HAY] = ax, ay
    out = np.zeros(4)
    normal_loads(par, hold, out)
    return out


def test_static_loads_balance_weight_and_com_moment():
    plant = dataclasses.replace(PlantParams.nominal(), cx=0.02, cy=-0.01)
    _, par = _row(plant)
    n = _loads(par)
    x = np.array([1, 1, -1, -1]) * plant.b
    y = np.array([1, -1, 1, -1]) * plant.a
    mg = plant.mass * plant.g
    np.testing.assert_allclose(n.sum(), mg, rtol=1e-12)
    np.testing.assert_allclose([n @ x, n @ y], [mg * plant.cx, mg * plant.cy], rtol=1e-12)


def test_load_transfer_warp_unload_and_clipping():
    plant = PlantParams.nominal()
    _, par = _row(plant)
    n0 = _loads(par)
    accel = _loads(par, ax=3.0)  # forward acceleration unloads the front wheels
    assert np.all(accel[:2] < n0[:2]) and np.all(accel[2:] > n0[2:])
    np.testing.assert_allclose(accel.sum(), n0.sum(), rtol=1e-12)
    w = 0.5 * plant.mass * plant.g / 4
    _, par_w = _row(dataclasses.replace(plant, warp=w))
    np.testing.assert_allclose(_loads(par_w) - n0, np.array([1, -1, -1, 1]) * w / 4, rtol=1e-12)
    np.testing.assert_allclose(_loads(par, factors=(0.0, 1, 1, 0.5)), n0 * [0, 1, 1, 0.5])
    _, par_big = _row(dataclasses.replace(plant, warp=-8 * plant.mass * plant.g))
    lifted = _loads(par_big)
    assert lifted[0] == 0.0 and lifted[3] == 0.0 and np.all(lifted >= 0)


def test_contact_force_never_exceeds_mu_n():
    """Whatever the slip, |sum F| <= sum (mu + mu_rr) N and a lifted wheel exerts nothing."""
    _, par = _row()
    rng = np.random.default_rng(5)
    normal = _loads(par, factors=(0.0, 1, 1, 1))
    mu = np.full(4, par[L.MU0])
    hold = np.zeros(L.NHOLD)
    dy, damp = np.zeros(L.NSTATE), np.zeros((L.NVEL, L.NVEL))
    bound = np.sum((mu + par[L.MURR]) * normal)
    for _ in range(50):
        y = np.zeros(L.NSTATE)
        y[L.VX:] = rng.normal(scale=[1, 1, 3, 30, 30, 30, 30])
        ax, ay = rhs(y, par, hold, normal, mu, dy, damp, True)
        assert np.hypot(ax, ay) * par[L.MASS] <= bound * (1 + 1e-12)
        full = np.tril(damp) + np.tril(damp, -1).T  # body block (lower) and wheel diagonal
        full[:3, 3:], full[3:, :3] = damp[:3, 3:], damp[:3, 3:].T  # body-wheel couplings
        assert np.all(np.linalg.eigvalsh(full) >= -1e-9 * np.abs(full).max())  # D is PSD
        # the lifted FL wheel only feels its motor: J_w w' = tau (no contact torque)
        w = y[L.W0]
        th = np.tanh(w / par[L.OMEPS])
        tau = -par[L.ETA] * par[L.KE] ** 2 * w / par[L.RES] - par[L.TAUC] * th - par[L.BV] * w
        np.testing.assert_allclose(dy[L.W0], tau / par[L.JW], rtol=1e-12)


def test_floor_patch_applies_to_listed_wheels_inside_it_last_wins():
    floor = FloorMap(patches=(FloorPatch(x0=0.0, x1=1.0, y0=0.0, y1=1.0, mu=0.1, wheels=(0, 1)),
                              FloorPatch(x0=0.0, x1=1.0, y0=0.0, y1=1.0, mu=0.2, wheels=(1,))))
    packed, par = _row(floor=floor)
    y = np.zeros(L.NSTATE)
    y[L.X], y[L.Y] = 0.5, 0.05  # FL at (0.585, 0.145) inside; FR at (0.585, -0.045) outside
    mu = np.zeros(4)
    floor_mu(y, par, packed.geo, packed.mask, packed.mup[0], mu)
    np.testing.assert_allclose(mu, [0.1, par[L.MU0], par[L.MU0], par[L.MU0]])
    y[L.PSI] = np.pi  # turned around: FR at (0.415, 0.145) inside, FL at (0.415, -0.045) outside
    floor_mu(y, par, packed.geo, packed.mask, packed.mup[0], mu)
    np.testing.assert_allclose(mu, [par[L.MU0], 0.2, par[L.MU0], par[L.MU0]])


def test_encoder_counts_and_speed_quantum():
    cpr = 1560.0
    assert encoder_count(2 * np.pi, cpr) == 1560
    assert encoder_count(-1e-9, cpr) == -1  # floor, not truncation
    assert encoder_count(2 * np.pi * 10.5 / cpr, cpr) == 10
    np.testing.assert_allclose(encoder_speed(11.0, 10.0, cpr, 0.005), 2 * np.pi / (cpr * 0.005))


def test_heading_pi_is_the_incremental_form_with_clamp():
    """value_k = value_{k-1} + Kp (e_k - e_{k-1}) + Ki T e_k with e_{-1} = e_0 (no kick on the first call);
    u = -value; clamp on value."""
    _, par = _row(firmware=FirmwareParams(heading_kp=2.0, heading_ki=10.0, heading_clamp=0.3))
    fw = np.zeros(L.NFW)
    errs = [0.01, 0.02, 0.02, -0.01]
    value, e_prev = 0.0, errs[0]
    for e in errs:
        u, clipped = heading_pi(fw, e, 0.0, par)
        value += 2.0 * (e - e_prev) + 10.0 * 0.005 * e
        e_prev = e
        assert u == pytest.approx(-value, abs=1e-15) and not clipped
    u, clipped = heading_pi(fw, 1.0, 0.0, par)  # a large error hits the clamp
    assert clipped and u == pytest.approx(-0.3)


def test_speed_pi_outputs_integer_counts_and_clamps():
    _, par = _row(firmware=FirmwareParams(pwm_clamp=3000))
    fw, counts = np.zeros(L.NFW), np.zeros(4)
    clipped = speed_pi(fw, np.array([0.1, -0.1, 1.0, 100.0]), np.zeros(4), par, counts)
    expected = (1140.0 + 5640.0 * 0.005) * np.array([0.1, -0.1, 1.0, 100.0])
    np.testing.assert_array_equal(counts, np.clip(np.round(expected), -3000, 3000))
    assert clipped


def test_firmware_wheel_targets_use_the_kinematic_matrix():
    from robust_pi.model.firmware import wheel_targets
    from robust_pi.model.kinematics import inverse_jacobian

    plant = PlantParams.nominal()
    _, par = _row(plant)
    out = np.zeros(4)
    for v in np.random.default_rng(2).normal(size=(10, 3)):
        wheel_targets(par, v[0], v[1], v[2], out)
        np.testing.assert_allclose(out, inverse_jacobian(plant.r, plant.a, plant.b) @ v,
                                   rtol=1e-13, atol=1e-12)
