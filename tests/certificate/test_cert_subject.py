"""Certificates name what they prove: the gains (system.controller), the scenario and formulation
(name and sha256) and the performance level (system.source); `check` prints them; the strict
reader refuses malformed ones naming the key."""

from __future__ import annotations

import copy
import hashlib
import json

import pytest

from robust_pi.certificate.check import check_certificate
from robust_pi.certificate.check.schema import certificate_from_json, certificate_to_json
from robust_pi.certificate.model import FixedGains
from robust_pi.certificate.solve.certificate import describe
from robust_pi.cli.main import run
from robust_pi.errors import BadInputError

SOURCE = {"scenario": "mecanum-heading-v1", "scenario_sha256": hashlib.sha256(b"scenario").hexdigest(),
          "formulation": "robust-pi-v1", "formulation_sha256": hashlib.sha256(b"formulation").hexdigest(),
          "performance_level": 0.33}
GAINS = FixedGains(kp=15.478231898170776, ki=19.105354603503585, control_period=0.005)


@pytest.fixture(scope="module")
def named(siso_cert):
    return certificate_to_json(describe(certificate_from_json(siso_cert), controller=GAINS, source=SOURCE,
                                        goal_beta=1.0))


def test_round_trip_keeps_the_subject_exactly(named):
    again = certificate_from_json(json.loads(json.dumps(named)))
    assert again.system.controller == GAINS and again.system.source == SOURCE
    assert certificate_to_json(again) == named
    assert named["system"]["controller"] == {"kind": "fixed", "kp": GAINS.kp, "ki": GAINS.ki, "control_period": 0.005,
                                             "form": "incremental", "units": {"kp": "1/s", "ki": "1/s^2"}}


def test_check_prints_gains_scenario_formulation_and_level(named, tmp_path, capsys):
    path = tmp_path / "c.json"
    path.write_text(json.dumps(named))
    run(["check", str(path)])
    out = capsys.readouterr().out
    assert f"Kp = {GAINS.kp!r} 1/s, Ki = {GAINS.ki!r} 1/s^2, control period 0.005 s" in out
    assert f"Scenario: mecanum-heading-v1 (sha256 {SOURCE['scenario_sha256']})" in out
    assert f"Formulation: robust-pi-v1 (sha256 {SOURCE['formulation_sha256']})" in out
    assert "Performance level: alpha = 0.33" in out
    assert check_certificate(named).valid          # descriptive fields do not touch the proof


@pytest.mark.parametrize("edit, key", [
    (lambda d: d["system"]["controller"].update(kind="scheduled"), "system.controller.kind"),
    (lambda d: d["system"]["controller"].update(kp="15"), "system.controller.kp"),
    (lambda d: d["system"]["controller"].update(control_period=0.0), "system.controller.control_period"),
    (lambda d: d["system"]["controller"].update(form="positional"), "system.controller.form"),
    (lambda d: d["system"]["controller"].update(table=[]), "system.controller.table"),
    (lambda d: d["system"]["controller"].pop("ki"), "system.controller.ki"),
    (lambda d: d["system"]["source"].update(scenario_sha256="abc"), "system.source.scenario_sha256"),
    (lambda d: d["system"]["source"].update(performance_level=-1), "system.source.performance_level"),
    (lambda d: d["system"]["source"].update(scenario=3), "system.source.scenario"),
    (lambda d: d["system"]["source"].update(extra=1), "system.source.extra"),
])
def test_malformed_subject_names_the_key(named, edit, key):
    doc = copy.deepcopy(named)
    edit(doc)
    with pytest.raises(BadInputError, match=key.replace(".", r"\.")):
        certificate_from_json(doc, "c.json")


def test_stored_certificates_without_a_subject_still_read(siso_cert):
    """Keys added within certificate@1: an older file (no controller, no goal) reads as before."""
    cert = certificate_from_json(siso_cert)
    assert cert.system.controller is None and cert.claim.goal is None


def test_recorded_level_applies_only_to_the_same_loop(siso_cert, tmp_path):
    """The level comes from the certificate the gains file names, if it is about the same scenario,
    formulation and gains; otherwise the formulation's weight is used and the words say why."""
    import hashlib

    from robust_pi.certificate.check.schema import certificate_from_json, certificate_to_json
    from robust_pi.certificate.model import FixedGains
    from robust_pi.certificate.solve.certificate import describe
    from robust_pi.cli.certify_level import recorded_level

    sha = {"scenario_sha256": hashlib.sha256(b"s").hexdigest(), "formulation_sha256": hashlib.sha256(b"f").hexdigest()}
    source = {"scenario": "s", "formulation": "f", "performance_level": 0.33, **sha}
    cert = describe(certificate_from_json(siso_cert), source=source,
                    controller=FixedGains(kp=2.0, ki=3.0, control_period=0.005))
    (tmp_path / "certificate.json").write_text(json.dumps(certificate_to_json(cert)))
    gains = tmp_path / "gains.json"
    gains.write_text(json.dumps({"schema": "robust-pi/gains@1", "kind": "fixed", "kp": 2.0, "ki": 3.0,
                                 "certificate": "certificate.json"}))
    assert recorded_level(gains, 2.0, 3.0, **sha).value == 0.33
    other = recorded_level(gains, 2.0, 3.5, **sha)
    assert other.value is None and "another gains" in other.words
    moved = recorded_level(gains, 2.0, 3.0, **(sha | {"scenario_sha256": hashlib.sha256(b"t").hexdigest()}))
    assert moved.value is None and "another scenario" in moved.words
    (tmp_path / "certificate.json").unlink()
    assert recorded_level(gains, 2.0, 3.0, **sha).value is None
