"""The effective-gain sector of schedule nodes (robust_pi.schedule_design.sector)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robust_pi.scenario import default_scenario_path, load_scenario
from robust_pi.schedule_design.sector import harmonic_gain, node_sectors, saturation_df


def test_saturation_describing_function():
    assert saturation_df(2.0, 3.0) == 1.0 and saturation_df(3.0, 3.0) == 1.0
    # large amplitude: the output tends to a square wave of height L, first harmonic 4L/π
    assert saturation_df(3e4, 3.0) * 3e4 == pytest.approx(4 * 3.0 / math.pi, rel=1e-6)
    values = [saturation_df(u, 3.0) for u in np.linspace(3.0, 30.0, 50)]
    assert all(b < a for a, b in zip(values, values[1:]))       # strictly decreasing beyond the limit


def test_harmonic_gain_reads_a_sine_exactly():
    t = np.arange(0, 5.0, 0.005)
    w = 15.0
    y = 0.7 * 2.0 * np.sin(w * t - 0.4) + 0.3 * np.sin(3 * w * t) + 0.1
    assert harmonic_gain(y, t, w, 2.0) == pytest.approx(0.7, rel=2e-3)


def test_node_sectors_on_the_slip_plant():
    """|e| = 0 is the small-signal point (κ = 1); beyond the 3 rad/s clamp the sector is below the
    clamp's describing function times at most the small-signal path gain (a few % above 1 measured)."""
    scenario = load_scenario(default_scenario_path())
    kp = np.array([[30.0], [30.0], [30.0]])
    s = node_sectors(scenario, [0.0, 0.02, 0.3], kp, 15.0)
    assert np.array_equal(s.amplitude[:, 0], [0.0, 0.6, 9.0])
    assert s.lo[0, 0] == s.hi[0, 0] == 1.0
    assert 0.9 < s.lo[1, 0] <= s.hi[1, 0] < 1.1                   # 0.6 rad/s: near linear
    assert s.hi[2, 0] < 1.1 * saturation_df(9.0, 3.0) and s.lo[2, 0] < s.hi[2, 0]
