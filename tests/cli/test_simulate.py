"""`robust-pi simulate` end to end, in process (robust_pi.cli.main.run)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from robust_pi.cli.main import run
from robust_pi.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "scenarios" / "mecanum-heading-v1.toml"
FIELDS = {"peak_heading_deg", "final_heading_deg", "settling_time_s", "iae_deg_s", "lateral_drift_m",
          "saturated_steps", "runs", "unstable_runs", "oscillating_runs"}


def _metrics(out: Path) -> dict:
    return json.loads((out / "metrics.json").read_text())


def test_issue_command_writes_the_metrics(tmp_path):
    """The issue's 'done when' command: the split-friction launch on the default scenario file."""
    out = tmp_path / "out"
    assert run(["simulate", str(DEFAULT), "--manoeuvre", "split-friction-launch", "--out", str(out), "--quiet"]) == 0
    doc = _metrics(out)
    assert set(doc) == {"schema", "manoeuvres", "simulated"} and doc["schema"] == "robust-pi/metrics@1"
    scenario = load_scenario(DEFAULT)
    assert doc["simulated"] == {"scenario": scenario.name, "scenario_sha256": scenario.sha256, "heading_loop": True,
                                "kp": scenario.baseline.kp.value, "ki": scenario.baseline.ki.value, "runs": 1,
                                "seed": 0}
    assert list(doc["manoeuvres"]) == ["split-friction-launch"]
    m = doc["manoeuvres"]["split-friction-launch"]
    assert set(m) == FIELDS and m["runs"] == 1 and m["unstable_runs"] == 0
    assert 0.0 < m["peak_heading_deg"] < 5.0 and isinstance(m["saturated_steps"], int)
    assert (out / "plots" / "heading.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rows = list(csv.DictReader((out / "traces.csv").read_text().splitlines()))
    assert len(rows) == 400 and rows[-1]["t_s"] == "1.995"
    assert max(abs(float(r["heading_deg"])) for r in rows) == pytest.approx(m["peak_heading_deg"], abs=1e-8)
    assert not (out / "runs.csv").exists()


def test_readme_command_defaults(tmp_path, monkeypatch, capsys):
    """`robust-pi simulate --out DIR` with no scenario: the packaged default, all manoeuvres, baseline PI."""
    monkeypatch.chdir(tmp_path)
    assert run(["simulate", "--out", "robust-pi-out"]) == 0
    doc = _metrics(tmp_path / "robust-pi-out")
    assert set(doc["manoeuvres"]) == set(load_scenario(DEFAULT).manoeuvre_names)
    assert "mecanum-heading-v1" in capsys.readouterr().out


def test_json_prints_the_metrics_document(tmp_path, capsys):
    out = tmp_path / "out"
    assert run(["simulate", "--manoeuvre", "strafe-step", "--out", str(out), "--json"]) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out) == _metrics(out)
    assert (out / "metrics.json").read_text() == captured.out


def test_monte_carlo_worst_over_runs_and_determinism(tmp_path):
    args = ["simulate", "--manoeuvre", "wheel-unloaded", "--runs", "4", "--quiet"]
    a, b, c = tmp_path / "a", tmp_path / "b", tmp_path / "c"
    assert run([*args, "--seed", "5", "--out", str(a)]) == 0
    assert run([*args, "--seed", "5", "--out", str(b)]) == 0
    assert run([*args, "--seed", "6", "--out", str(c)]) == 0
    for name in ("metrics.json", "runs.csv", "traces.csv"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
    assert (a / "runs.csv").read_bytes() != (c / "runs.csv").read_bytes()
    m = _metrics(a)["manoeuvres"]["wheel-unloaded"]
    rows = list(csv.DictReader((a / "runs.csv").read_text().splitlines()))
    assert m["runs"] == 4 and len(rows) == 4
    assert m["peak_heading_deg"] == pytest.approx(max(float(r["peak_heading_deg"]) for r in rows), rel=1e-9)
    assert m["saturated_steps"] == max(int(r["saturated_steps"]) for r in rows)
    masses = [float(r["robot.mass [kg]"]) for r in rows]
    assert len(set(masses)) == 4 and all(3.0 <= x <= 6.0 for x in masses)
    worst = max(rows, key=lambda r: float(r["peak_heading_deg"]))["run"]
    assert {r["run"] for r in csv.DictReader((a / "traces.csv").read_text().splitlines())} == {worst}


def test_runs_must_be_positive(tmp_path):
    assert run(["simulate", "--runs", "0", "--out", str(tmp_path / "o"), "--quiet"]) == 2
    assert not (tmp_path / "o").exists()


def test_workers_give_the_serial_numbers(tmp_path):
    """Two local worker processes (one job per manoeuvre) reproduce the serial run byte for byte."""
    args = ["simulate", "--manoeuvre", "strafe-step", "--runs", "2", "--seed", "1", "--quiet"]  # one job: spawn cost only
    serial, pooled = tmp_path / "serial", tmp_path / "pooled"
    assert run([*args, "--out", str(serial)]) == 0
    assert run([*args, "--workers", "2", "--out", str(pooled)]) == 0
    for name in ("metrics.json", "runs.csv", "traces.csv"):
        assert (serial / name).read_bytes() == (pooled / name).read_bytes(), name


def test_scheduler_without_dask_is_bad_usage(tmp_path, capsys):
    try:
        import distributed  # noqa: F401
    except ImportError:
        code = run(["simulate", "--scheduler", "tcp://127.0.0.1:1", "--out", str(tmp_path / "o"), "--quiet"])
        assert code == 2 and "robust-pi[distributed]" in capsys.readouterr().err
        assert not (tmp_path / "o").exists()
    else:
        pytest.skip("Dask distributed is installed; no scheduler to test against here")


def test_no_heading_loop_yaws_more_on_split_friction(tmp_path):
    """Physics sanity through the CLI: without the heading PI the split-mu launch yaws more."""
    args = ["simulate", "--manoeuvre", "split-friction-launch", "--quiet"]
    on, off = tmp_path / "on", tmp_path / "off"
    assert run([*args, "--out", str(on)]) == 0
    assert run([*args, "--no-heading-loop", "--out", str(off)]) == 0
    peak = {d.name: _metrics(d)["manoeuvres"]["split-friction-launch"]["peak_heading_deg"] for d in (on, off)}
    assert peak["on"] < 0.5 * peak["off"]


def test_out_that_is_a_file_is_bad_usage(tmp_path, capsys):
    target = tmp_path / "taken"
    target.write_text("not a directory")
    assert run(["simulate", "--manoeuvre", "strafe-step", "--out", str(target), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and f"{target}: --out: cannot write the outputs" in err
    assert target.read_text() == "not a directory"
