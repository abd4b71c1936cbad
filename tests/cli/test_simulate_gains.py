"""`robust-pi simulate --gains G`: the robust-pi/gains@1 reader (fixed gains) and its errors."""

from __future__ import annotations

import csv
import json

import pytest

from robust_pi.cli.main import run
from robust_pi.errors import BadInputError
from robust_pi.export.gains_reader import read_gains

FULL = {"schema": "robust-pi/gains@1", "kind": "fixed", "kp": 6.0, "ki": 4.0, "control_period": 0.005,
        "form": "incremental", "units": {"kp": "1/s", "ki": "1/s^2"}, "mu_peak": 0.9, "margin": 1.1,
        "certificate": "certificate.json",
        "provenance": {"scenario": "mecanum-heading-v1", "scenario_sha256": "ab" * 32, "formulation": "robust-pi-v1",
                       "formulation_sha256": "cd" * 32, "tool_version": "0.1.0", "seed": 0}}


def _write(tmp_path, document, name="gains.json"):
    path = tmp_path / name
    path.write_text(json.dumps(document))
    return path


def test_full_document_is_accepted(tmp_path):
    gains = read_gains(_write(tmp_path, FULL), control_period=0.005)
    assert (gains.kp, gains.ki, gains.control_period) == (6.0, 4.0, 0.005)


def test_minimal_document_is_accepted(tmp_path):
    doc = {"schema": "robust-pi/gains@1", "kind": "fixed", "kp": 6, "ki": 0}
    assert read_gains(_write(tmp_path, doc), control_period=0.005).ki == 0.0


BAD = [
    ({"colour": "red"}, "colour", "unknown key"),
    ({"provenance": {**FULL["provenance"], "author": "x"}}, "provenance.author", "unknown key"),
    ({"kp": "6"}, "kp", "expected a number, got a string"),
    ({"kp": 0.0}, "kp", "must be > 0"),
    ({"ki": -1.0}, "ki", "must be >= 0"),
    ({"kind": "scheduled"}, "kind", "fixed gains"),
    ({"control_period": 0.01}, "control_period", "scenario's control period is 0.005"),
    ({"form": "positional"}, "form", "incremental"),
    ({"schema": "robust-pi/gains@2"}, "schema", "unknown schema version"),
]


@pytest.mark.parametrize("change, key, message", BAD, ids=[b[1] + "-" + b[2][:12] for b in BAD])
def test_bad_gains_name_file_and_key(tmp_path, change, key, message):
    path = _write(tmp_path, {**FULL, **change})
    with pytest.raises(BadInputError, match=f"{path}: {key}: .*{message}"):
        read_gains(path, control_period=0.005)


def test_cli_uses_the_given_gains(tmp_path):
    """Weaker gains than the baseline hold the split-mu launch less tightly (larger peak)."""
    base, weak = tmp_path / "base", tmp_path / "weak"
    args = ["simulate", "--manoeuvre", "split-friction-launch", "--quiet"]
    assert run([*args, "--out", str(base)]) == 0
    assert run([*args, "--gains", str(_write(tmp_path, FULL)), "--out", str(weak)]) == 0
    peak = {d.name: json.loads((d / "metrics.json").read_text())["manoeuvres"]["split-friction-launch"]
            ["peak_heading_deg"] for d in (base, weak)}
    assert peak["weak"] > peak["base"]


def test_cli_bad_gains_exit_2_without_output(tmp_path, capsys):
    path = _write(tmp_path, {**FULL, "colour": "red"})
    out = tmp_path / "out"
    assert run(["simulate", "--gains", str(path), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and f"{path}: colour: unknown key" in err
    assert not out.exists()


def test_run_that_does_not_recover_exits_1_after_writing(tmp_path):
    """Proportional-only incremental PI: after the clamp the stored value forgets Kp*e (study eq. 8
    form), so a 90 deg step stays ~89 deg off; the run is flagged, outputs are still written."""
    path = _write(tmp_path, {"schema": "robust-pi/gains@1", "kind": "fixed", "kp": 150.0, "ki": 0.0})
    out = tmp_path / "out"
    assert run(["simulate", "--gains", str(path), "--manoeuvre", "heading-step", "--out", str(out), "--quiet"]) == 1
    m = json.loads((out / "metrics.json").read_text())["manoeuvres"]["heading-step"]
    assert m["unstable_runs"] == 1 and abs(m["final_heading_deg"]) > 45.0
    assert (out / "traces.csv").exists() and (out / "plots" / "heading.png").exists()


def test_a_limit_cycle_exits_1_and_is_counted_as_oscillating(tmp_path):
    """Kp 200, Ki 3000: a sub-degree limit cycle on the launch. The divergence rule does not see it;
    the oscillation rule does (oscillating_runs), the verb exits 1, and the runs.csv verdict says so."""
    path = _write(tmp_path, {"schema": "robust-pi/gains@1", "kind": "fixed", "kp": 200.0, "ki": 3000.0})
    out = tmp_path / "out"
    code = run(["simulate", "--gains", str(path), "--manoeuvre", "split-friction-launch", "--runs", "4", "--seed", "2",
                "--out", str(out), "--quiet"])
    m = json.loads((out / "metrics.json").read_text())["manoeuvres"]["split-friction-launch"]
    assert code == 1 and m["unstable_runs"] == 0 and m["oscillating_runs"] >= 3
    rows = list(csv.DictReader((out / "runs.csv").read_text().splitlines()))
    assert sum(r["oscillating"] == "1" for r in rows) == m["oscillating_runs"]
    assert all(r["unstable"] == "0" for r in rows)


def test_cli_runs_a_gain_schedule(tmp_path):
    """A schedule whose nodes all hold FULL's gains gives FULL's metrics exactly; a real table differs."""
    from robust_pi.export.gains import schedule_document

    def schedule(kp, ki):
        doc = schedule_document(e_breakpoints=[0.0, 0.05, 0.5], de_breakpoints=[0.0, 0.01], kp=kp, ki=ki, period=0.005)
        return _write(tmp_path, doc, f"schedule-{kp[0][0]}-{kp[2][0]}.json")

    args = ["simulate", "--manoeuvre", "heading-step", "--quiet"]
    flat, real, fixed = tmp_path / "flat", tmp_path / "real", tmp_path / "fixed"
    assert run([*args, "--gains", str(_write(tmp_path, FULL)), "--out", str(fixed)]) == 0
    assert run([*args, "--gains", str(schedule([[6.0, 6.0]] * 3, [[4.0, 4.0]] * 3)), "--out", str(flat)]) == 0
    assert run([*args, "--gains", str(schedule([[6.0, 6.0], [6.0, 6.0], [4.0, 4.0]],
                                               [[4.0, 4.0], [4.0, 4.0], [60.0, 60.0]])), "--out", str(real)]) == 0
    metrics = {d.name: json.loads((d / "metrics.json").read_text())["manoeuvres"]["heading-step"]
               for d in (flat, real, fixed)}
    assert metrics["flat"] == metrics["fixed"]
    assert metrics["real"]["iae_deg_s"] < 0.8 * metrics["fixed"]["iae_deg_s"]   # more integral action far out


def test_cli_bad_schedule_exit_2_names_file_and_key(tmp_path, capsys):
    from robust_pi.export.gains import schedule_document

    doc = schedule_document(e_breakpoints=[0.0, 0.5, 0.5], de_breakpoints=[0.0], kp=[[1.0]] * 3, ki=[[1.0]] * 3,
                            period=0.005)
    path = _write(tmp_path, doc)
    assert run(["simulate", "--gains", str(path), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    assert f"{path}: axes.e_y[2]: breakpoints must be strictly increasing" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
