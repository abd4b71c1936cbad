"""certificate@1 reading/writing and the `robust-pi check` verb (exit codes 0 / 1 / 2)."""

from __future__ import annotations

import copy
import json
import subprocess
import sys

import pytest

from robust_pi.certificate.files import read_certificate, write_certificate
from robust_pi.certificate.check.schema import certificate_from_json, certificate_to_json
from robust_pi.cli.main import run
from robust_pi.errors import BadInputError


def test_round_trip_is_exact(siso_cert, tmp_path):
    cert = certificate_from_json(siso_cert)
    path = write_certificate(tmp_path / "c.json", cert)
    again = certificate_to_json(read_certificate(path))
    assert again == siso_cert  # every float (dyadic rational) survives JSON exactly


@pytest.mark.parametrize("edit, key", [
    (lambda d: d.update(extra=1), "extra"),
    (lambda d: d["claim"].update(kind="robust-ness"), "claim.kind"),
    (lambda d: d["claim"]["uncertainty"].update(blocks=[[-1, 2]]), "claim.uncertainty.blocks[0]"),
    (lambda d: d["claim"]["time"].update(domain="discrete", dt=None), "claim.time.dt"),
    (lambda d: d["system"].update(B=[[1.0]]), "system.B"),
    (lambda d: d["system"]["A"][0].__setitem__(0, "x"), "system.A"),
    (lambda d: d["proof"]["pieces"][0].update(Q={"re": [[1.0]], "im": [[0.0]]}), "proof.pieces[0].Q"),
    (lambda d: d["proof"]["pieces"][0]["D"].append({"re": [[1.0]], "im": [[0.0]]}), "proof.pieces[0].D"),
    (lambda d: d["proof"].update(pieces=[]), "proof.pieces"),
    (lambda d: d.update(schema="robust-pi/certificate@2"), "schema"),
])
def test_malformed_certificates_name_the_key(siso_cert, edit, key):
    doc = copy.deepcopy(siso_cert)
    edit(doc)
    with pytest.raises(BadInputError, match=key.replace("[", r"\[").replace("]", r"\]")):
        certificate_from_json(doc, "cert.json")


def test_cli_check_exit_codes(siso_cert, tmp_path, capsys):
    good = tmp_path / "good.json"
    good.write_text(json.dumps(siso_cert))
    assert run(["check", str(good)]) == 0
    out = capsys.readouterr().out
    assert "VALID" in out and "Robust stability with margin" in out and "mu_Delta(M) < beta" in out
    bad = copy.deepcopy(siso_cert)
    bad["claim"]["margin"] *= 1.5
    tampered = tmp_path / "bad.json"
    tampered.write_text(json.dumps(bad))
    assert run(["check", str(tampered), "--json"]) == 1
    result = json.loads(capsys.readouterr().out)
    assert result["valid"] is False and "margin * beta" in result["failures"][0]
    broken = tmp_path / "broken.json"
    broken.write_text('{"schema": "robust-pi/certificate@1"}')
    assert run(["check", str(broken)]) == 2
    assert "missing required key" in capsys.readouterr().err


def test_cli_check_scenario_hash(siso_cert, tmp_path, capsys):
    scenario = tmp_path / "s.toml"
    scenario.write_text("name = 'x'\n")
    import hashlib
    doc = copy.deepcopy(siso_cert)
    doc["system"]["source"] = {"scenario": "s", "scenario_sha256": hashlib.sha256(b"name = 'x'\n").hexdigest()}
    path = tmp_path / "c.json"
    path.write_text(json.dumps(doc))
    assert run(["check", str(path), "--scenario", str(scenario), "--quiet"]) == 0
    scenario.write_text("name = 'y'\n")
    assert run(["check", str(path), "--scenario", str(scenario), "--quiet"]) == 2   # another scenario: both named
    err = capsys.readouterr().err
    assert str(path) in err and str(scenario) in err


def test_checker_imports_no_solver(siso_cert, tmp_path):
    """Run the checker in a fresh interpreter and inspect sys.modules."""
    path = tmp_path / "c.json"
    path.write_text(json.dumps(siso_cert))
    code = (
        "import sys, json\n"
        "from robust_pi.certificate.check.certificate import check_certificate\n"
        "from robust_pi.cli.check_cmd import check\n"
        f"report = check_certificate(json.load(open({str(path)!r})))\n"
        "bad = sorted(m for m in sys.modules if m.split('.')[0] in ('cvxpy', 'clarabel', 'scs', 'ecos', 'casadi', 'scipy'))\n"
        "print(json.dumps({'valid': report.valid, 'solvers': bad}))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120)
    result = json.loads(out.stdout.strip().splitlines()[-1])
    assert result == {"valid": True, "solvers": []}
