"""Bad schedule input to ``tune`` is refused before any work: exit 2, the message names the formulation file and
the key, nothing written (non-increasing breakpoints, an empty or one-point axis, a missing or NaN node gain,
--workers / --scheduler with a formulation that is not a schedule)."""

from __future__ import annotations

from pathlib import Path

import pytest

from robust_pi.cli.main import run

REPO = Path(__file__).resolve().parents[2]
SCHEDULED = REPO / "formulations" / "scheduled-pi-v1.toml"
E_LINE = "e_breakpoints = [0.0, 0.01, 0.04, 0.1, 0.375]"
DE_LINE = "de_breakpoints = [0.0, 0.0025, 0.005, 0.015]"
KI_ROW = "[1862.6451, 1862.6451, 1862.6451, 1862.6451]]"


@pytest.mark.parametrize("old, new, key", [
    (E_LINE, "e_breakpoints = [0.0, 0.04, 0.01, 0.1, 0.375]", "schedule.e_breakpoints"),
    (E_LINE, "e_breakpoints = [0.0, 0.01, 0.01, 0.1, 0.375]", "schedule.e_breakpoints"),
    (DE_LINE, "de_breakpoints = []", "schedule.de_breakpoints"),
    (DE_LINE, "de_breakpoints = [0.0]", "schedule.de_breakpoints"),
    (KI_ROW, "[1862.6451, nan, 1862.6451, 1862.6451]]", "schedule.ki[4][1]"),
    (KI_ROW, "[1862.6451, 1862.6451, 1862.6451]]", "schedule.ki[4]"),
])
def test_bad_schedule_formulation_exit_2_names_file_and_key(tmp_path, capsys, old, new, key):
    text = SCHEDULED.read_text()
    assert old in text
    path = tmp_path / "f.toml"
    path.write_text(text.replace(old, new, 1))
    out = tmp_path / "out"
    assert run(["tune", "--formulation", str(path), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert f"{path}: {key}" in err and "Traceback" not in err
    assert not out.exists()


@pytest.mark.parametrize("flags, key", [(["--workers", "2"], "--workers"), (["--scheduler", "tcp://127.0.0.1:1"], "--scheduler")])
def test_workers_need_a_schedule(tmp_path, capsys, flags, key):
    out = tmp_path / "out"
    assert run(["tune", "--out", str(out), "--quiet", *flags]) == 2
    err = capsys.readouterr().err
    assert key in err and "scheduled" in err and not out.exists()


def test_unreachable_scheduler_is_bad_usage_before_any_work(tmp_path, capsys):
    """Dask installed (the test extra), no scheduler at the address: exit 2 after the client's 10 s timeout."""
    pytest.importorskip("distributed")
    out = tmp_path / "out"
    assert run(["tune", "--formulation", str(SCHEDULED), "--scheduler", "tcp://127.0.0.1:1", "--out", str(out),
                "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "--scheduler: cannot reach the Dask scheduler at 'tcp://127.0.0.1:1'" in err and not out.exists()
