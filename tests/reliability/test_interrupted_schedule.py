"""A schedule tune killed (SIGTERM, SIGKILL) while its node pairs are certified keeps every finished pair in
its checkpoint, each record whole; a rerun loads them without computing them again and computes the rest.

The fast tests run the node jobs (robust_pi.schedule_design.jobs.run_cells) on the development loop in a
subprocess, killed while the one certifiable pair is being certified (its two other pairs are decided
without a solve, so they are finished by then). The slow test kills ``robust-pi tune`` of the shipped
schedule on a folder of previous outputs: those stay whole, and the resumed run writes the bytes of an
uninterrupted one."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from robust_pi.formulation.loader import load_formulation
from robust_pi.schedule_design.jobs import FOLDER, distinct_pairs, run_cells, verdict_record
from robust_pi.certificate.check import check_certificate

ROOT = Path(__file__).resolve().parents[2]
TESTS = ROOT / "tests"
SCRIPT = """
import sys
from pathlib import Path
sys.path[:0] = [{tests!r}, {here!r}]
from test_jobs import FORMULATION, KP, KI, SOURCE, _checkpoint
from dev_heading import dev_problem
from robust_pi.schedule_design.jobs import run_cells
run_cells(dev_problem(FORMULATION), KP, KI, source=SOURCE, checkpoint=_checkpoint(Path({out!r})), log=print)
"""
FAST_RECORDS = ("pair-0-0.json", "pair-0-1.json")


def _start(out: Path) -> subprocess.Popen:
    code = SCRIPT.format(tests=str(TESTS), here=str(TESTS / "schedule_design"), out=str(out))
    env = dict(os.environ, PYTHONPATH=str(ROOT), OPENBLAS_NUM_THREADS="1")
    return subprocess.Popen([sys.executable, "-c", code], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


def _wait_for(path: Path, process: subprocess.Popen, timeout: float = 300.0) -> None:
    end = time.monotonic() + timeout
    while not path.exists():
        assert process.poll() is None, process.communicate()
        assert time.monotonic() < end, f"{path} did not appear"
        time.sleep(0.05)


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL])
def test_killed_node_jobs_keep_the_finished_pairs_and_resume(tmp_path, sig):
    sys.path[:0] = [str(TESTS), str(TESTS / "schedule_design")]
    from test_jobs import FORMULATION, KP, KI, SOURCE, _checkpoint
    from dev_heading import dev_problem

    folder = tmp_path / FOLDER
    killed = _start(tmp_path)
    _wait_for(folder / FAST_RECORDS[1], killed)     # both fast pairs are in; the certifiable one runs
    killed.send_signal(sig)
    killed.communicate(timeout=60)
    assert killed.returncode == -sig
    names = sorted(p.name for p in folder.iterdir())
    assert names == ["job.json", *FAST_RECORDS], names           # finished pairs whole, nothing torn
    problem = dev_problem(FORMULATION)
    fast = run_cells(problem, KP[:1], KI[:1], source=SOURCE)
    for name, verdict in zip(FAST_RECORDS, fast):
        record = json.loads((folder / name).read_text())
        assert record == verdict_record(verdict) | {"nodes": record["nodes"]}
    if sig == signal.SIGTERM:
        return                                     # the resume itself is tested once, after SIGKILL
    before = {name: (folder / name).stat().st_mtime_ns for name in FAST_RECORDS}
    lines = []
    resumed = run_cells(problem, KP, KI, source=SOURCE, checkpoint=_checkpoint(tmp_path), log=lines.append)
    assert any("2 of 3 gain pairs already certified" in line for line in lines)
    assert {name: (folder / name).stat().st_mtime_ns for name in FAST_RECORDS} == before   # not written again
    assert [v.proven for v in resumed] == [False, False, True]
    assert check_certificate(verdict_record(resumed[2])["certificate"]).valid
    assert sorted(p.name for p in folder.iterdir()) == ["job.json", *FAST_RECORDS, "pair-1-0.json"]


def _tune(out: Path, cache: Path, *extra: str) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(ROOT), ROBUST_PI_CACHE=str(cache))
    return subprocess.Popen([sys.executable, "-m", "robust_pi.cli.main", "tune", "--formulation",
                             str(ROOT / "formulations" / "scheduled-pi-v1.toml"), "--out", str(out), *extra],
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL])
def test_killed_schedule_tune_resumes_to_the_uninterrupted_bytes(tmp_path, sig):
    reference = tmp_path / "reference"
    first = _tune(reference, tmp_path / "cache")
    first.communicate(timeout=1800)
    assert first.returncode in (0, 1)
    written = sorted(str(p.relative_to(reference)) for p in reference.rglob("*") if p.is_file())

    out = tmp_path / "out"
    out.mkdir()
    previous = {name: f"previous {name}\n".encode() for name in ("gains.json", "report.md")}
    for name, data in previous.items():
        (out / name).write_bytes(data)
    killed = _tune(out, tmp_path / "cache", "--workers", "2")
    end = time.monotonic() + 600
    while not list((out / FOLDER).glob("pair-*.json")):
        assert killed.poll() is None and time.monotonic() < end
        time.sleep(0.05)
    killed.send_signal(sig)
    killed.communicate(timeout=120)
    assert killed.returncode == -sig
    for name, data in previous.items():
        assert (out / name).read_bytes() == data, name           # the previous outputs, whole
    assert not (out / "schedule-certificate.json").exists()
    kept = len(list((out / FOLDER).glob("pair-*.json")))

    rerun = _tune(out, tmp_path / "cache")
    _, err = rerun.communicate(timeout=1800)
    assert rerun.returncode == first.returncode
    schedule = load_formulation(ROOT / "formulations" / "scheduled-pi-v1.toml").schedule
    assert f"resumed from {out / FOLDER}: {kept} of {len(distinct_pairs(np.array(schedule.kp), np.array(schedule.ki)))} gain pairs" in err
    for name in written:
        assert (out / name).read_bytes() == (reference / name).read_bytes(), name
    assert not (out / FOLDER).exists() and not list(out.rglob("*.tmp"))
