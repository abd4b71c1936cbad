"""Shared fixtures for the uncertain-plant tests: a plant with the ranges of docs/math.md §reference-prototype."""

import pytest

from robust_pi.uncertain.plant.heading import UncertainHeadingPlant
from robust_pi.uncertain.plant.parameters import UncertainParameter
from robust_pi.uncertain.weighting.weights import ContinuousWeight


@pytest.fixture
def plant() -> UncertainHeadingPlant:
    """k in [0.7, 1.06] (slip x gyro scale), tau in [10, 50] ms, T in [5, 15] ms (docs/math.md §reference-prototype)."""
    return UncertainHeadingPlant(
        k=UncertainParameter(name="k", nominal=0.95, lo=0.70, hi=1.06, unit="1"),
        tau=UncertainParameter(name="tau", nominal=0.02, lo=0.01, hi=0.05, unit="s"),
        delay_lo=0.005, delay_hi=0.015, neglected_lag=0.008,
        weight=ContinuousWeight(b1=0.03, b0=0.01, a1=0.012),
    )
