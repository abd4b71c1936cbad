"""The certificate of the default loop, re-checked exactly with the gains the firmware runs
(float32 and Q16.16): valid; a loop far from the certified one is not; a certificate about another
loop is refused."""

from __future__ import annotations

import json

import numpy as np
import pytest

from robust_pi.certificate import certificate_to_json
from robust_pi.certificate.check.certificate import check_certificate_on
from robust_pi.errors import BadInputError
from robust_pi.formulation.loader import default_formulation_path, load_formulation
from robust_pi.io.digest import sha256_file
from robust_pi.scenario import load_scenario
from robust_pi.scenario.registry import default_scenario_path
from robust_pi.tuning.certify_gains import certify_gains
from robust_pi.tuning.pipeline import build_problem, closed_loop_matrices, grid_mu
from robust_pi.tuning.quantised import Q16, firmware_gains, recheck_quantised

KP, KI = 15.474972151601857, 19.104889311923635   # the default tune's gains (gains.json)


@pytest.fixture(scope="module")
def certified():
    path = default_scenario_path()
    problem = build_problem(load_scenario(path), load_formulation(default_formulation_path()), seed=0,
                            scenario_sha256=sha256_file(path))
    mu = float(np.max(grid_mu(problem, KP, KI)))
    outcome = certify_gains(problem, KP, KI, mu_grid=mu, source={})
    assert outcome.certificate is not None
    doc = json.loads(json.dumps(certificate_to_json(outcome.certificate)))
    doc["system"]["controller"] = {"kind": "fixed", "form": "incremental", "kp": KP, "ki": KI,
                                   "control_period": problem.gp.period, "units": {"kp": "1/s", "ki": "1/s^2"}}
    return problem, doc


def test_firmware_gains_are_the_firmware_representations():
    kp, ki = firmware_gains(KP, KI, 0.005, "q16.16")
    assert kp * Q16 == round(KP * Q16) and abs(kp - KP) <= 0.5 / Q16
    assert abs(ki * 0.005 - KI * 0.005) <= 0.5 / Q16
    assert firmware_gains(KP, KI, 0.005, "float32") == (float(np.float32(KP)), float(np.float32(KI)))


@pytest.mark.parametrize("representation", ["float32", "q16.16"])
def test_quantised_gains_keep_the_proof(certified, representation):
    problem, doc = certified
    result = recheck_quantised(problem, doc, representation)
    assert (result.kp, result.ki) != (KP, KI)
    assert result.report.valid, result.report.failures[:3]


def test_a_loop_far_from_the_certified_one_is_not_proven(certified):
    problem, doc = certified
    report = check_certificate_on(doc, closed_loop_matrices(problem, 3.0 * KP, KI))
    assert not report.valid


def test_certificate_of_another_loop_is_refused(certified):
    problem, doc = certified
    other = json.loads(json.dumps(doc))
    other["system"]["A"][0][0] += 1e-9
    with pytest.raises(BadInputError, match="not the one this scenario"):
        recheck_quantised(problem, other, "q16.16")
