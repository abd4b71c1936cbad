"""gains@1: ``certificate`` is a file name, or null when tune certified nothing (robust_pi.export.gains_reader)."""

import json

import pytest

from robust_pi.errors import BadInputError
from robust_pi.export.gains_reader import read_gains


def _gains(tmp_path, certificate):
    path = tmp_path / "gains.json"
    path.write_text(json.dumps({"schema": "robust-pi/gains@1", "kind": "fixed", "kp": 5.0, "ki": 5.0,
                                "control_period": 0.005, "certificate": certificate}))
    return path


def test_null_certificate_is_accepted(tmp_path):
    assert read_gains(_gains(tmp_path, None), control_period=0.005).kp == 5.0


def test_a_certificate_that_is_not_a_name_is_refused(tmp_path):
    with pytest.raises(BadInputError, match="certificate.*file name"):
        read_gains(_gains(tmp_path, 3), control_period=0.005)
