"""`robust-pi tune --formulation formulations/scheduled-pi-v1.toml`: the schedule's files, its frozen-point
certificate summary, and the written gains.json running in `simulate` and `export-c` (slow: one tune)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from robust_pi.cli.main import run
from robust_pi.export.schedule import read_schedule
from robust_pi.formulation.loader import load_formulation

REPO = Path(__file__).resolve().parents[2]
FORMULATION = REPO / "formulations" / "scheduled-pi-v1.toml"


@pytest.mark.slow
def test_tune_writes_the_schedule_and_says_what_is_proven(tmp_path):
    out = tmp_path / "t"
    code = run(["tune", "--formulation", str(FORMULATION), "--out", str(out), "--quiet"])
    summary = json.loads((out / "schedule-certificate.json").read_text())
    proven = [n for n in summary["nodes"] if n["proven"]]
    assert code == (0 if len(proven) == len(summary["nodes"]) and "robust on" in (out / "report.md").read_text() else 1)
    table = read_schedule(out / "gains.json", control_period=0.005)
    s = load_formulation(FORMULATION).schedule
    assert np.array_equal(table.kp, np.array(s.kp)) and np.array_equal(table.ki, np.array(s.ki))
    assert "frozen-point guarantees only" in summary["scope"]
    for node in proven:                       # each proof is a checkable certificate file
        assert run(["check", str(out / node["certificate"]), "--quiet"]) == 0
    for node in summary["nodes"]:
        assert node["proven"] == (node["certificate"] is not None) and node["reason"]
    report = (out / "report.md").read_text()
    nodes = len(s.e_breakpoints) * len(s.de_breakpoints)
    assert f"{len(proven) and sum(len(n['nodes']) for n in proven)} of {nodes} nodes are proven" in report
    sim = tmp_path / "s"
    assert run(["simulate", "--gains", str(out / "gains.json"), "--manoeuvre", "heading-step", "--out", str(sim),
                "--quiet"]) == 0
    assert run(["export-c", str(out / "gains.json"), "--out", str(tmp_path / "c"), "--quiet"]) == 0
