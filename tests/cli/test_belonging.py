"""Files that do not belong together are refused, exit 2 naming both files, nothing written, unless
``--allow-mismatch``, which the output then records: gains tuned for another scenario (certify,
export-c), a certificate about another scenario or other gains (check), a certificate named by the
gains that is about other gains, invalid or short of its goal (export-c).

The certificates are small and hand-made: a SISO loop M(s) = 2 (s + 0.5) / ((s^2 + 0.4 s + 4)(s + 3))
certified at 1.01x its grid peak, described as proving fixed PI gains (descriptive fields that
enter no inequality, so the proof stays valid)."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import control
import numpy as np
import pytest

from robust_pi.certificate.check.schema import certificate_from_json, certificate_to_json
from robust_pi.certificate.model import FixedGains
from robust_pi.certificate.solve.certificate import certify_all_frequencies, describe
from robust_pi.cli.main import run
from robust_pi.io.digest import sha256_file
from robust_pi.scenario import default_scenario_path, load_scenario

KP, KI, PERIOD = 15.478231898170776, 19.105354603503585, 0.005
FOREIGN = "ab" * 32
OTHER = {"scenario": "some-other-scenario", "scenario_sha256": FOREIGN}


@pytest.fixture(scope="module")
def siso_proof() -> dict:
    ss = control.ss(control.tf([1, 0.5], [1, 0.4, 4]) * control.tf([2], [1, 3]))
    A, B, C, D = (np.asarray(x, dtype=float) for x in (ss.A, ss.B, ss.C, ss.D))
    lam = 1j * np.linspace(0.0, 20.0, 20001)
    peak = max(abs((C @ np.linalg.solve(s * np.eye(A.shape[0]) - A, B) + D)[0, 0]) for s in lam)
    return certificate_to_json(certify_all_frequencies(A, B, C, D, [[1, 1]], 1.01 * peak, names=["unmodelled"]))


def _cert(proof: dict, *, kp=KP, ki=KI, goal_factor: float = 1.5, source: dict | None = None) -> dict:
    """The proof described as one of fixed gains (kp, ki); goal met for goal_factor >= 1 (goal 1/(f beta))."""
    beta = proof["claim"]["beta"]
    cert = describe(certificate_from_json(copy.deepcopy(proof)), goal_beta=goal_factor * beta,
                    controller=FixedGains(kp=kp, ki=ki, control_period=PERIOD), source=source)
    return json.loads(json.dumps(certificate_to_json(cert)))


def _write(path: Path, doc: dict) -> Path:
    path.write_text(json.dumps(doc))
    return path


def _gains(folder: Path, *, kp=KP, ki=KI, provenance: dict | None = None, certificate: str | None = None,
           name: str = "gains.json") -> Path:
    doc = {"schema": "robust-pi/gains@1", "kind": "fixed", "kp": kp, "ki": ki, "control_period": PERIOD}
    if provenance is not None:
        doc["provenance"] = provenance
    if certificate is not None:
        doc["certificate"] = certificate
    return _write(folder / name, doc)


def _own_provenance() -> dict:
    path = default_scenario_path()
    return {"scenario": load_scenario(path).name, "scenario_sha256": sha256_file(path)}


def _refused(capsys, *files: Path) -> str:
    err = capsys.readouterr().err
    assert "Traceback" not in err
    for f in files:
        assert str(f) in err, (f, err)
    return err


# ---- certify ---------------------------------------------------------------------------------

def test_certify_refuses_gains_tuned_for_another_scenario(tmp_path, capsys):
    gains = _gains(tmp_path, provenance=OTHER)
    scenario = default_scenario_path()
    out = tmp_path / "c"
    assert run(["certify", str(scenario), "--gains", str(gains), "--out", str(out), "--quiet"]) == 2
    err = _refused(capsys, gains, scenario)
    assert f"tuned for scenario some-other-scenario (sha256 {FOREIGN})" in err
    assert sha256_file(scenario) in err and "--allow-mismatch" in err
    assert not out.exists()


def test_certify_compares_the_name_when_no_sha256_is_recorded(tmp_path, capsys):
    gains = _gains(tmp_path, provenance={"scenario": "some-other-scenario"})
    out = tmp_path / "c"
    assert run(["certify", str(default_scenario_path()), "--gains", str(gains), "--out", str(out)]) == 2
    _refused(capsys, gains, default_scenario_path())
    assert not out.exists()


@pytest.mark.slow
def test_certify_override_is_recorded_in_the_certificate(tmp_path, capsys):
    """Identifies the plant on the slip plant (slow); the exit code is the verdict's (0 or 1)."""
    sc = load_scenario(default_scenario_path())
    gains = _gains(tmp_path, kp=float(sc.baseline.kp.value), ki=float(sc.baseline.ki.value), provenance=OTHER)
    out = tmp_path / "c"
    code = run(["certify", str(default_scenario_path()), "--gains", str(gains), "--out", str(out), "--quiet",
                "--allow-mismatch"])
    assert code in (0, 1)
    capsys.readouterr()
    note = json.loads((out / "certificate.json").read_text())["system"]["source"]["note"]
    assert note.startswith("--allow-mismatch: ") and FOREIGN in note and str(gains) in note


# ---- check -----------------------------------------------------------------------------------

def test_check_gains_equal_to_the_controller_pass(siso_proof, tmp_path, capsys):
    cert = _write(tmp_path / "c.json", _cert(siso_proof))
    gains = _gains(tmp_path)
    assert run(["check", str(cert), "--gains", str(gains)]) == 0
    assert f"proven: system.controller is exactly the gains of {gains}" in capsys.readouterr().out


@pytest.mark.parametrize("change", [{"kp": KP * (1 + 2 ** -52)}, {"ki": 19.0}])
def test_check_refuses_a_certificate_about_other_gains(siso_proof, tmp_path, capsys, change):
    """Exact comparison: one ulp in Kp is other gains."""
    cert = _write(tmp_path / "c.json", _cert(siso_proof))
    gains = _gains(tmp_path, **change)
    assert run(["check", str(cert), "--gains", str(gains)]) == 2
    err = _refused(capsys, cert, gains)
    assert "other gains" in err and "system.controller" in err
    assert capsys.readouterr().out == ""


def test_check_refuses_other_control_period_and_unnamed_gains(siso_proof, tmp_path, capsys):
    cert = _write(tmp_path / "c.json", _cert(siso_proof))
    gains = _write(tmp_path / "g.json", {"schema": "robust-pi/gains@1", "kind": "fixed", "kp": KP, "ki": KI,
                                         "control_period": 0.01})
    assert run(["check", str(cert), "--gains", str(gains)]) == 2
    assert "control period 0.005 vs 0.01" in _refused(capsys, cert, gains)
    anonymous = _write(tmp_path / "anon.json", siso_proof)          # no system.controller
    assert run(["check", str(anonymous), "--gains", str(_gains(tmp_path))]) == 2
    assert "names no gains" in _refused(capsys, anonymous)


def test_check_refuses_a_certificate_about_another_scenario(siso_proof, tmp_path, capsys):
    scenario = default_scenario_path()
    cert = _write(tmp_path / "c.json", _cert(siso_proof, source=OTHER))
    assert run(["check", str(cert), "--scenario", str(scenario), "--quiet"]) == 2
    err = _refused(capsys, cert, scenario)
    assert FOREIGN in err and sha256_file(scenario) in err
    same = _write(tmp_path / "same.json", _cert(siso_proof, source=_own_provenance()))
    assert run(["check", str(same), "--scenario", str(scenario), "--quiet"]) == 0


# ---- export-c --------------------------------------------------------------------------------

def test_export_refuses_gains_tuned_for_another_scenario(tmp_path, capsys):
    gains = _gains(tmp_path, provenance=OTHER)
    out = tmp_path / "fw"
    assert run(["export-c", str(gains), "--out", str(out)]) == 2
    err = _refused(capsys, gains, default_scenario_path())
    assert FOREIGN in err and not out.exists()


def test_export_override_is_recorded_in_both_files_and_json(tmp_path, capsys):
    gains = _gains(tmp_path, provenance=OTHER)
    out = tmp_path / "fw"
    assert run(["export-c", str(gains), "--out", str(out), "--json", "--allow-mismatch"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert len(result["overrides"]) == 1 and FOREIGN in result["overrides"][0]
    for name in result["files"]:
        text = (out / name).read_text()
        assert text.startswith("/* EXPORTED DESPITE A MISMATCH (robust-pi export-c --allow-mismatch):")
        assert FOREIGN in text and str(tmp_path) not in text      # file names only: bytes independent of folders


def test_export_of_hand_written_and_own_scenario_gains_records_nothing(tmp_path, capsys):
    for provenance, name in ((None, "hand.json"), (_own_provenance(), "own.json")):
        gains = _gains(tmp_path, provenance=provenance, name=name)
        assert run(["export-c", str(gains), "--out", str(tmp_path / name[:-5]), "--json"]) == 0
        assert json.loads(capsys.readouterr().out)["overrides"] == []
        assert "MISMATCH" not in (tmp_path / name[:-5] / "robust_pi_heading.h").read_text()


def test_export_with_its_own_met_certificate_passes(siso_proof, tmp_path, capsys):
    _write(tmp_path / "certificate.json", _cert(siso_proof))
    gains = _gains(tmp_path, provenance=_own_provenance(), certificate="certificate.json")
    assert run(["export-c", str(gains), "--out", str(tmp_path / "fw"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["overrides"] == []


def _tampered(doc: dict) -> dict:
    doc = copy.deepcopy(doc)
    doc["proof"]["pieces"][0]["P"]["re"][0][0] *= -1.0
    return doc


@pytest.mark.parametrize("case, words", [
    ("other-gains", "is about other gains"),
    ("invalid", "is INVALID"),
    ("goal-missed", "short of its goal"),
])
def test_export_refuses_a_named_certificate_that_does_not_back_the_gains(siso_proof, tmp_path, capsys, case, words):
    doc = {"other-gains": lambda: _cert(siso_proof, kp=KP + 1.0),
           "invalid": lambda: _tampered(_cert(siso_proof)),
           "goal-missed": lambda: _cert(siso_proof, goal_factor=0.5)}[case]()
    cert = _write(tmp_path / "certificate.json", doc)
    gains = _gains(tmp_path, certificate="certificate.json")
    out = tmp_path / "fw"
    assert run(["export-c", str(gains), "--out", str(out)]) == 2
    err = _refused(capsys, gains, cert)
    assert words in err and not out.exists()
    assert run(["export-c", str(gains), "--out", str(out), "--json", "--allow-mismatch"]) == 0
    overrides = json.loads(capsys.readouterr().out)["overrides"]
    assert len(overrides) == 1 and words in overrides[0]
    assert words in (out / "robust_pi_heading.c").read_text()


def test_export_refuses_a_malformed_named_certificate_whatever_the_override(tmp_path, capsys):
    cert = _write(tmp_path / "certificate.json", {"schema": "robust-pi/certificate@1"})
    gains = _gains(tmp_path, certificate="certificate.json")
    assert run(["export-c", str(gains), "--out", str(tmp_path / "fw"), "--allow-mismatch"]) == 2
    _refused(capsys, gains, cert)
    assert not (tmp_path / "fw").exists()


def test_export_ignores_a_named_certificate_that_does_not_exist(tmp_path, capsys):
    gains = _gains(tmp_path, certificate="missing.json")
    assert run(["export-c", str(gains), "--out", str(tmp_path / "fw"), "--quiet"]) == 0
