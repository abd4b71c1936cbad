"""`tune` of the shipped schedule formulation writes the hull entry over the identified real-parameter box
(slow: one tune). Whatever the table, the entry is honest: a proven attempt re-checks exactly from its own data,
an unproven one says why, and the report and verdict carry the same sentence."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from robust_pi.cli.main import run
from robust_pi.schedule_design.hull import BOX, NOMINAL, hull_words, recheck

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_tune_writes_the_set_wide_hull_attempt(tmp_path):
    out = tmp_path / "t"
    run(["tune", "--formulation", str(REPO / "formulations" / "scheduled-pi-v1.toml"), "--out", str(out), "--quiet"])
    hull = json.loads((out / "schedule-certificate.json").read_text())["hull"]
    assert [a["plants"] for a in hull["attempts"]] == [NOMINAL, BOX]
    box = hull["attempts"][1]
    assert box["cover"]["plant_vertices"] >= 2 ** len(box["cover"]["parameters"])
    for attempt in hull["attempts"]:
        assert attempt["proven"] == recheck(attempt)
        assert attempt["proven"] or (attempt["reason"] and attempt["lyapunov_matrix"] is None)
    if not box["proven"]:
        assert "diagnosis" in box
    assert hull_words(hull)[1:] in (out / "report.md").read_text()      # the report's sentence starts capitalised
