"""`export-c` of a schedule re-checks each certified node's frozen-point certificate with the node gains the
generated table stores (float32 / Q16.16): valid nodes are listed in --json ``quantised_check``, nodes
without a certificate are listed with the summary's reason, a failing certified node is exit 2, a summary
about another table is exit 2 naming it."""

from __future__ import annotations

import json

import numpy as np
import pytest

from robust_pi.certificate import certificate_to_json
from robust_pi.certificate.model import FixedGains
from robust_pi.certificate.solve.certificate import describe
from robust_pi.cli.main import run
from robust_pi.errors import BadInputError
from robust_pi.export.gains import schedule_document
from robust_pi.formulation.loader import default_formulation_path, load_formulation
from robust_pi.io.digest import sha256_file
from robust_pi.scenario import load_scenario
from robust_pi.scenario.registry import default_scenario_path
from robust_pi.schedule_design.cells import certify_nodes
from robust_pi.schedule_design.certificate_doc import SCHEMA, certificate_name
from robust_pi.tuning.pipeline import build_problem
from robust_pi.tuning.quantised import recheck_schedule_quantised

T = 0.005
# the shipped schedule's small-error node (certified at its frozen point) and its split-launch node (not provable)
KP = np.array([[22.64, 22.64], [60.0, 60.0]])
KI = np.array([[10.0, 10.0], [10.0, 10.0]])


@pytest.fixture(scope="module")
def tuned(tmp_path_factory):
    """A 2 x 2 schedule written as `tune` writes one: gains.json, schedule-certificate.json, certificates/."""
    folder = tmp_path_factory.mktemp("schedule")
    scenario_path = default_scenario_path()
    form_path = default_formulation_path().parent / "scheduled-pi-v1.toml"
    form = load_formulation(form_path)
    problem = build_problem(load_scenario(scenario_path), form, seed=0, scenario_sha256=sha256_file(scenario_path))
    verdicts = certify_nodes(problem, KP, KI, source={})
    assert [v.proven for v in verdicts] == [True, False]
    provenance = {"scenario": "mecanum-heading-v1", "scenario_sha256": sha256_file(scenario_path),
                  "formulation": form.name, "formulation_sha256": sha256_file(form_path), "seed": 0}
    gains = schedule_document(e_breakpoints=[0.0, 0.04], de_breakpoints=[0.0, 0.015], kp=KP, ki=KI, period=T,
                              provenance=provenance, certificate="schedule-certificate.json")
    (folder / "gains.json").write_text(json.dumps(gains))
    summary = {"schema": SCHEMA, "nodes": [
        {"kp": v.kp, "ki": v.ki, "nodes": [list(n) for n in v.nodes], "proven": v.proven, "reason": v.reason,
         "certificate": certificate_name(v) if v.proven else None} for v in verdicts]}
    (folder / "schedule-certificate.json").write_text(json.dumps(summary))
    (folder / "certificates").mkdir()
    v = verdicts[0]
    named = describe(v.certificate, goal_beta=1.0, controller=FixedGains(kp=v.kp, ki=v.ki, control_period=T))
    (folder / certificate_name(v)).write_text(json.dumps(certificate_to_json(named)))
    return folder, problem


@pytest.mark.parametrize("flag, representation", [([], "float32"), (["--fixed-point"], "q16.16")])
def test_every_certified_node_is_rechecked_with_its_exported_gains(tuned, tmp_path, capsys, flag, representation):
    folder, _ = tuned
    out = tmp_path / "c"
    assert run(["export-c", str(folder / "gains.json"), "--out", str(out), "--json", *flag]) == 0
    check = json.loads(capsys.readouterr().out)["quantised_check"]
    assert check["rechecked"] and check["kind"] == "scheduled" and check["representation"] == representation
    assert check["valid"]
    proven, unproven = check["nodes"]
    assert proven["nodes"] == [[0, 0], [0, 1]] and proven["rechecked"] and proven["valid"] and proven["checks"] > 0
    assert (proven["table_kp"], proven["table_ki"]) == (22.64, 10.0)
    assert (proven["kp"], proven["ki"]) != (22.64, 10.0)           # the exported gains, not the table's
    assert abs(proven["kp"] - 22.64) <= 2.0 ** -16 and abs(proven["ki"] - 10.0) * T <= 2.0 ** -16
    assert unproven["nodes"] == [[1, 0], [1, 1]] and not unproven["rechecked"] and "mu" in unproven["reason"]
    header = (out / "robust_pi_heading.h").read_text()
    assert f"re-checked in exact arithmetic for the {representation} node gains" in header


def test_a_certified_node_that_fails_with_its_exported_gains_is_exit_2(tuned, tmp_path, capsys, monkeypatch):
    """The exported node gains replaced by a loop far from the certified one (3 Kp): not proven, refused."""
    import robust_pi.cli.export_quantised as eq

    real = eq._exported_nodes
    monkeypatch.setattr(eq, "_exported_nodes", lambda spec, rep: (lambda i, j: (3.0 * real(spec, rep)(i, j)[0],
                                                                                 real(spec, rep)(i, j)[1])))
    folder, _ = tuned
    out = tmp_path / "c"
    assert run(["export-c", str(folder / "gains.json"), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "does not prove the loop" in err and "node-0-0.json" in err and not out.exists()


def test_a_summary_about_another_table_is_exit_2_naming_it(tuned, tmp_path, capsys):
    folder, _ = tuned
    other = tmp_path / "other"
    other.mkdir()
    for name in ("gains.json", "schedule-certificate.json"):
        (other / name).write_text((folder / name).read_text())
    (other / "certificates").mkdir()
    (other / "certificates" / "node-0-0.json").write_text((folder / "certificates" / "node-0-0.json").read_text())
    gains = json.loads((other / "gains.json").read_text())
    gains["kp"][0][1] = 22.5
    (other / "gains.json").write_text(json.dumps(gains))
    assert run(["export-c", str(other / "gains.json"), "--out", str(tmp_path / "c"), "--quiet"]) == 2
    err = capsys.readouterr().err
    # the gatekeeper of export-c's inputs (robust_pi.export.schedule_ties) refuses it before any re-check
    assert "schedule-certificate.json" in err and "Kp 22.5" in err and "refused" in err
    assert not (tmp_path / "c").exists()
    # overridden: exported, nothing re-checked, and the result says why
    assert run(["export-c", str(other / "gains.json"), "--out", str(tmp_path / "c"), "--json",
                "--allow-mismatch"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert not result["quantised_check"]["rechecked"] and "[0, 1]" in result["quantised_check"]["reason"]
    assert any("cannot be re-checked" in words for words in result["overrides"])


def test_a_node_certificate_about_other_gains_is_refused(tuned):
    folder, problem = tuned
    document = json.loads((folder / "certificates" / "node-0-0.json").read_text())
    pairs = [([(0, 0)], (22.5, 10.0), document, "node.json", None)]
    with pytest.raises(BadInputError, match="not the node table's"):
        recheck_schedule_quantised(problem, pairs, lambda i, j: (22.5, 10.0), "float32")
