"""Directional corners of the box from a one-at-a-time sensitivity table (robust_pi.uncertain.identification.corners)."""

import numpy as np

from robust_pi.uncertain.identification.corners import Sensitivity, directional_corners, influential


def _row(path, dk, dtau, dT):
    return Sensitivity(path=path, lo=0.0, hi=1.0, at_lo=(1.0, 0.02, 0.003), at_hi=(1.0 + dk, 0.02 + dtau, 0.003 + dT))


TABLE = (_row("gain", 0.1, 0.0, 0.0), _row("slow", 0.0, 0.05, 0.0), _row("late", 0.0, 0.0, 0.002),
         _row("noise", 1e-5, 1e-6, 1e-7), _row("mixed", 0.05, -0.02, 0.0))


def test_negligible_parameters_stay_nominal_and_every_sign_pattern_is_reached():
    mask = influential(TABLE)
    assert not mask[3].any() and mask[0, 0] and mask[1, 1] and mask[2, 2]
    corners = directional_corners(TABLE)
    assert len(corners) == 8 and len({c.name for c in corners}) == 8
    for c in corners:
        assert "noise" not in c.values                                   # held nominal
        sk, st, sd = c.direction
        assert c.values["gain"] == (1.0 if sk > 0 else 0.0)              # a pure mover goes with its coordinate
        assert c.values["slow"] == (1.0 if st > 0 else 0.0)
        assert c.values["late"] == (1.0 if sd > 0 else 0.0)


def test_corner_scores_are_extreme_in_the_linearised_image():
    """Each corner maximises sum_i s_i fit_i / spread_i over the box's vertices (linearised fits)."""
    import itertools

    effects = np.array([r.effect for r in TABLE]) * influential(TABLE)
    spread = np.abs(effects).sum(axis=0)
    for c in directional_corners(TABLE):
        weights = np.asarray(c.direction) / spread
        chosen = sum(effects[i] @ weights * c.values.get(r.path, 0.5) for i, r in enumerate(TABLE))
        best = max(sum(effects[i] @ weights * v for i, v in enumerate(vertex))
                   for vertex in itertools.product((0.0, 1.0), repeat=len(TABLE)))
        assert chosen >= best - 1e-12


def test_the_yaw_latency_is_screened_and_its_ends_are_corners():
    """On the default scenario the ranged yaw latency (1-2 samples) moves the fitted delay by about
    one control period and k, tau by little; the delay+ corners take its top, the delay- its bottom."""
    from robust_pi.scenario import default_scenario_path, load_scenario
    from robust_pi.uncertain.identification.identify import screen_corners

    scenario = load_scenario(default_scenario_path())
    table, corners = screen_corners(scenario, seed=0)
    latency = next(s for s in table if s.path == "sensors.yaw_latency")
    dk, dtau, dT = latency.effect
    tc = scenario.firmware.control_period.value
    assert abs(dT - tc) < 0.2 * tc and abs(dk) < 0.01 and abs(dtau) < 1e-3, latency
    assert len(corners) == 8
    for c in corners:
        assert c.values["sensors.yaw_latency"] == (2.0 if c.direction[2] > 0 else 1.0), c.name
