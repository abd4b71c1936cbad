"""Weights: properness and stability checks, and the Tustin map keeps the peak magnitude."""

from __future__ import annotations

import numpy as np
import pytest

from robust_pi.errors import BadInputError
from robust_pi.tuning.weights import parse_weight


def test_tustin_weight_matches_the_continuous_one_at_warped_frequencies():
    w = parse_weight({"num": [1.0, 4.0], "den": [1.0, 0.004]}, source="x", key="w")
    T = 0.005
    wd = w.discrete(T)
    theta = np.linspace(0.01, 3.1, 50)
    warped = 2.0 / T * np.tan(theta / 2.0)        # jω ↦ e^{jθ}, ω = (2/T) tan(θ/2) (exact for Tustin)
    got = np.abs(np.array([wd(np.exp(1j * t))[0, 0] if np.ndim(wd(np.exp(1j * t))) else wd(np.exp(1j * t)) for t in theta]))
    assert np.allclose(got, w.magnitude(warped), rtol=1e-9)


@pytest.mark.parametrize("value,match", [
    ({"num": [1.0, 0.0], "den": [1.0]}, "non-proper"),
    ({"num": [1.0], "den": [1.0, 0.0]}, "unstable"),
    ({"num": [1.0], "den": [0.0, 0.0]}, "all coefficients are zero"),
    ({"num": ["a"], "den": [1.0]}, r"weights\.performance\.num\[0\]: expected a number, got a string"),
    ({"num": [float("nan")], "den": [1.0]}, r"weights\.performance\.num\[0\]: expected a finite number"),
    ({"num": [1.0], "den": [1.0], "gain": 2.0}, r"weights\.performance\.gain: unknown key"),
    ({"num": [1.0]}, "missing required key"),
])
def test_bad_weights(value, match):
    with pytest.raises(BadInputError, match=match):
        parse_weight(value, source="f.toml", key="weights.performance")
