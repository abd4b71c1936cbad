"""A step response without yaw rate (no traction, a robot that does not turn) or with a non-finite
one is a stated failure of the fit, not a NaN residual with a RuntimeWarning. The still response
raises fits.NoYawResponse, which identification turns into bad input naming the run
(traction.py, tests/hostile/test_unidentifiable.py); a diverged one stays a numerical failure."""

import warnings

import numpy as np
import pytest

from robust_pi.errors import NumericalFailure
from robust_pi.uncertain.identification.fits import NoYawResponse, fit_run


@pytest.mark.parametrize("y, error, match", [(np.zeros(100), NoYawResponse, "did not turn"),
                                             (np.full(100, np.nan), NumericalFailure, "not finite")],
                         ids=["still", "nan"])
def test_degenerate_step_response_is_a_stated_failure(y, error, match):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(error, match=match) as caught:
            fit_run(y, 0.005, 0.3)
    assert isinstance(caught.value, NumericalFailure)
    assert isinstance(caught.value, NoYawResponse) == (error is NoYawResponse)
