"""End to end: ``robust-pi tune`` on the default scenario (slow: it identifies the uncertain plant
on the nonlinear slip plant and runs D-K and the certificate search)."""

from __future__ import annotations

import json

import pytest

from robust_pi.cli.main import run


@pytest.mark.slow
def test_tune_writes_everything_is_deterministic_and_check_agrees(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    code_a = run(["tune", "--out", str(a), "--quiet", "--seed", "0"])
    code_b = run(["tune", "--out", str(b), "--quiet", "--seed", "0"])
    assert code_a == code_b and code_a in (0, 1)
    assert (a / "gains.json").read_bytes() == (b / "gains.json").read_bytes()
    for name in ("gains.csv", "report.md", "plots/mu.png", "plots/sensitivity.png", "plots/step.png", "plots/front.png"):
        assert (a / name).exists()
    gains = json.loads((a / "gains.json").read_text())
    assert gains["schema"] == "robust-pi/gains@1" and gains["kind"] == "fixed" and gains["form"] == "incremental"
    report = (a / "report.md").read_text()
    assert "## What each degree of margin costs" in report and "| **chosen (tuned)** |" in report
    if code_a == 0:
        assert run(["check", str(a / "certificate.json"), "--quiet"]) == 0
        assert gains["margin"] >= 1.0
    else:
        assert "Goal NOT met" in report
        if (a / "certificate.json").exists():   # a valid proof of a claim weaker than the goal: exit 1
            assert run(["check", str(a / "certificate.json"), "--quiet"]) == 1


@pytest.mark.slow
def test_simulate_accepts_the_tuned_gains(tmp_path):
    out = tmp_path / "t"
    run(["tune", "--out", str(out), "--quiet"])
    assert run(["simulate", "--gains", str(out / "gains.json"), "--manoeuvre", "split-friction-launch",
                "--out", str(tmp_path / "sim"), "--quiet"]) in (0, 1)
    assert (tmp_path / "sim" / "metrics.json").exists()
