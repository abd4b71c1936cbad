"""Each scenario's nominal heading lag tau agrees with the lag of the project's own slip plant."""

from __future__ import annotations

import pytest

from robust_pi.scenario import load_scenario
from robust_pi.validation.baseline_check import identify_lag

from scenario_files import SCENARIOS

FILES = sorted(SCENARIOS.glob("*.toml"))


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_nominal_tau_matches_identified_t63(path):
    """Tolerance 1 ms: files print tau to 0.5 ms and keep the prototype's value (docs/math.md §reference-prototype) when it lies within
    0.5 ms of the identification (0.5 + 0.5); the gain k = 1 within 2 %."""
    scenario = load_scenario(path)
    estimate = identify_lag(scenario)
    assert abs(scenario.baseline.model.tau - estimate.t63) <= 1e-3, estimate
    assert estimate.gain == pytest.approx(scenario.baseline.model.k, rel=0.02)
