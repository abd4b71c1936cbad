"""`robust-pi certify` verdicts: the SIMC baseline PI (goal not met) gives a certificate that
`check` exits 1 on; the performance level recorded with tuned gains is honoured, so tune and certify
agree; nominally unstable gains are reported as such with the closed-loop poles.

The end-to-end tests identify the uncertain plant on the slip plant (slow)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import typer

from robust_pi.cli.main import run
from robust_pi.scenario import default_scenario_path, load_scenario

ROOT = Path(__file__).resolve().parents[2]
HEAVY = ROOT / "scenarios" / "mecanum-heading-heavy-v1.toml"


def _gains(path: Path, kp: float, ki: float) -> Path:
    path.write_text(json.dumps({"schema": "robust-pi/gains@1", "kind": "fixed", "kp": kp, "ki": ki}))
    return path


@pytest.mark.slow
def test_simc_baseline_certified_below_goal_check_exits_1(tmp_path, capsys):
    scenario = default_scenario_path()
    sc = load_scenario(scenario)
    gains = _gains(tmp_path / "simc.json", float(sc.baseline.kp.value), float(sc.baseline.ki.value))
    cert = tmp_path / "c" / "certificate.json"
    assert run(["certify", str(scenario), "--gains", str(gains), "--out", str(cert.parent), "--quiet"]) == 1
    capsys.readouterr()
    doc = json.loads(cert.read_text())
    assert doc["claim"]["goal"] == 1.0 and doc["claim"]["margin"] < 1.0
    assert doc["system"]["controller"]["kp"] == float(sc.baseline.kp.value)
    assert doc["system"]["source"]["performance_level"] == 1.0
    assert run(["check", str(cert), "--quiet"]) == 1
    line = capsys.readouterr().out
    assert line.startswith("proof valid; claim: robust for 0.") and line.rstrip().endswith("goal 1 NOT met")


@pytest.mark.slow
def test_nominally_unstable_gains_are_reported_with_poles(tmp_path, capsys):
    gains = _gains(tmp_path / "hot.json", 400.0, 10.0)
    cert = tmp_path / "c" / "certificate.json"
    assert run(["certify", str(default_scenario_path()), "--gains", str(gains), "--out", str(cert.parent),
                "--quiet", "--json"]) == 1
    captured = capsys.readouterr()
    assert "nominally unstable" in captured.err and "Closed-loop poles:" in captured.err
    summary = json.loads(captured.out)
    poles = np.array(summary["closed_loop_poles"]["re"]) + 1j * np.array(summary["closed_loop_poles"]["im"])
    assert summary["nominally_stable"] is False and np.max(np.abs(poles)) > 1.0
    assert not cert.exists()


@pytest.mark.slow
def test_certify_honours_the_maximised_level_of_tune(tmp_path):
    """The heavy robot with `performance = "maximise"`: tune proves its gains at alpha* < 1; certify
    of those gains (with the certificate tune wrote beside them) agrees; without it, at alpha = 1, not."""
    text = (ROOT / "formulations" / "robust-pi-v1.toml").read_text()
    form = tmp_path / "max.toml"
    form.write_text(text.replace("goal = 1.0\n", 'goal = 1.0\nperformance = "maximise"\nlevel_range = [0.02, 8.0]\n', 1))
    tuned = tmp_path / "tuned"
    assert run(["tune", str(HEAVY), "--formulation", str(form), "--out", str(tuned), "--quiet"]) == 0
    level = json.loads((tuned / "certificate.json").read_text())["system"]["source"]["performance_level"]
    assert level < 1.0
    cert = tmp_path / "c.json"                                    # the deprecated file form of --out
    assert run(["certify", str(HEAVY), "--formulation", str(form), "--gains", str(tuned / "gains.json"),
                "--out", str(cert), "--quiet"]) == 0
    doc = json.loads(cert.read_text())
    assert doc["system"]["source"]["performance_level"] == level
    assert run(["check", str(cert), "--quiet"]) == 0
    alone = tmp_path / "alone"
    alone.mkdir()
    shutil.copy(tuned / "gains.json", alone / "gains.json")      # no certificate beside it: alpha = 1
    assert run(["certify", str(HEAVY), "--formulation", str(form), "--gains", str(alone / "gains.json"),
                "--out", str(tmp_path / "c1.json"), "--quiet"]) == 1


def test_unstable_report_lists_every_pole_and_exits_1(capsys):
    from robust_pi.cli.certify_cmd import _unstable

    poles = np.array([0.5, 1.2 + 0.1j, 1.2 - 0.1j, -0.3])
    lines = []
    with pytest.raises(typer.Exit) as exit_info:
        _unstable({}, poles, 0.005, False, lines.append)
    assert exit_info.value.exit_code == 1
    assert lines[0].startswith("nominally unstable: 2 closed-loop pole(s)")
    assert "1.2+0.1j" in lines[0] and "1.2-0.1j" in lines[0] and "0.5" in lines[0] and "-0.3" in lines[0]
    assert f"largest |z| = {abs(1.2 + 0.1j):.6g}" in lines[0]
