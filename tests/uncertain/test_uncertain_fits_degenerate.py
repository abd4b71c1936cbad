"""A step response without yaw rate (no traction, a robot that does not turn) is a stated
numerical failure of identification, not a NaN residual with a RuntimeWarning."""

import warnings

import numpy as np
import pytest

from robust_pi.errors import NumericalFailure
from robust_pi.uncertain.fits import fit_run


@pytest.mark.parametrize("y", [np.zeros(100), np.full(100, np.nan)], ids=["still", "nan"])
def test_degenerate_step_response_is_a_numerical_failure(y):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(NumericalFailure, match="did not turn"):
            fit_run(y, 0.005, 0.3)
