"""`robust-pi check` exit codes mean what they say: 0 only when the proof is valid and the claim
meets its stated goal (claim.goal, a margin); a valid proof of a weaker claim exits 1 and its
first line says so; --quiet prints exactly that line."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from robust_pi.certificate.check import check_certificate
from robust_pi.certificate.check.certificate import claim_summary, goal_met
from robust_pi.certificate.check.schema import certificate_from_json, certificate_to_json
from robust_pi.certificate.solve.certificate import describe
from robust_pi.cli.main import run
from robust_pi.errors import BadInputError


def _with_goal(doc: dict, goal_beta: float) -> dict:
    return certificate_to_json(describe(certificate_from_json(doc), goal_beta=goal_beta))


def _write(tmp_path, doc, name="c.json"):
    path = tmp_path / name
    path.write_text(json.dumps(doc))
    return path


def test_no_goal_stated_keeps_the_old_meaning(siso_cert, tmp_path, capsys):
    """A certificate without claim.goal claims mu < beta and nothing more: valid -> exit 0."""
    assert "goal" not in siso_cert["claim"] and siso_cert["claim"]["margin"] < 1
    assert run(["check", str(_write(tmp_path, siso_cert)), "--quiet"]) == 0
    assert capsys.readouterr().out.startswith("VALID: every inequality proven")


def test_goal_met_exits_0_and_says_so(siso_cert, tmp_path, capsys):
    beta = siso_cert["claim"]["beta"]
    doc = _with_goal(siso_cert, 1.5 * beta)             # goal margin 1/(1.5 beta) < margin 1/beta
    assert doc["claim"]["goal"] * 1.5 * beta <= 1
    assert run(["check", str(_write(tmp_path, doc)), "--quiet"]) == 0
    line = capsys.readouterr().out
    assert line.startswith("VALID: every inequality proven") and "goal" in line and line.rstrip().endswith("met")
    assert "NOT" not in line


def test_valid_proof_of_a_weaker_claim_exits_1_first_line_says_so(siso_cert, tmp_path, capsys):
    """Goal 1 (robust for the whole set) with margin 1/beta ~ 0.69: proof valid, claim weaker."""
    doc = _with_goal(siso_cert, 1.0)
    assert doc["claim"]["goal"] == 1.0
    path = _write(tmp_path, doc)
    assert run(["check", str(path), "--quiet"]) == 1
    quiet = capsys.readouterr().out
    margin = doc["claim"]["margin"]
    assert quiet == f"proof valid; claim: robust for {margin:.3g}× the set, goal 1 NOT met\n"
    assert run(["check", str(path)]) == 1
    full = capsys.readouterr().out
    assert full.splitlines()[0] == quiet.rstrip("\n")
    assert "NOT PROVEN" not in full and "Goal of the claim: margin >= 1" in full
    assert run(["check", str(path), "--json"]) == 1
    result = json.loads(capsys.readouterr().out)
    assert result["valid"] is True and result["goal_met"] is False and result["verdict"] == quiet.rstrip("\n")


def test_standalone_verifier_has_the_same_exit_code(siso_cert, tmp_path, capsys):
    from robust_pi.certificate.__main__ import main

    assert main([str(_write(tmp_path, _with_goal(siso_cert, 1.0)))]) == 1
    assert capsys.readouterr().out.startswith("proof valid; claim: robust for")
    assert main([str(_write(tmp_path, _with_goal(siso_cert, 2.0 * siso_cert["claim"]["beta"]), "met.json"))]) == 0


def test_invalid_proof_is_invalid_whatever_the_goal(siso_cert, tmp_path, capsys):
    doc = _with_goal(siso_cert, 2.0 * siso_cert["claim"]["beta"])
    doc["proof"]["pieces"][0]["P"]["re"][0][0] *= -1.0
    assert run(["check", str(_write(tmp_path, doc)), "--quiet"]) == 1
    assert capsys.readouterr().out.startswith("INVALID:")


def test_interval_claim_never_meets_a_goal(interval_cert):
    """A proof on listed frequencies only is no robustness claim, whatever its margin."""
    doc = _with_goal(interval_cert, 10.0 * interval_cert["claim"]["beta"])
    report = check_certificate(doc)
    assert report.valid and not report.goal_met and not report.passed
    assert "listed frequencies only" in report.verdict()


def test_goal_is_decided_exactly_and_printed_apart_from_it():
    """margin == goal meets it; the next float below does not, and is not printed as the goal."""
    from robust_pi.certificate.model import Claim, ClaimKind

    def claim(margin, goal):
        return Claim(kind=ClaimKind.ROBUST_STABILITY, beta=1.0 / margin, margin=margin, covers="all-frequencies",
                     blocks=((1, 1),), goal=goal)

    assert goal_met(claim(1.0, 1.0))
    below = float(np.nextafter(1.0, 0.0))
    assert not goal_met(claim(below, 1.0))
    text = claim_summary(claim(below, 1.0))
    assert "robust for 1×" not in text and float(text.split()[2].rstrip("×")) < 1.0


@pytest.mark.parametrize("goal", [0.0, -1.0, "1", float("nan")])
def test_malformed_goal_names_the_key(siso_cert, goal):
    doc = copy.deepcopy(siso_cert)
    doc["claim"]["goal"] = goal
    with pytest.raises(BadInputError, match=r"claim\.goal"):
        certificate_from_json(doc, "c.json")
