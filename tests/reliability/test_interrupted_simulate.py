"""`robust-pi simulate` killed mid-run (SIGTERM, SIGKILL) on a folder holding a previous run's
outputs: every file there is afterwards the previous complete file, or (SIGTERM during the
final write, which is held until the set is in place) the new complete one from the same run;
never a partial file, and after SIGTERM no temporary file. The resume checkpoint
(DIR/.simulate-checkpoint/, robust_pi.validation.checkpoint) is not an output: it may remain after
a kill, and a rerun of the same job resumes from it and writes the bytes of an uninterrupted run."""

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
ARGS = ["simulate", "--manoeuvre", "heading-step", "--runs", "3", "--quiet"]


def _cli(*args: str) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.Popen([sys.executable, "-m", "robust_pi.cli.main", *args], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


CHECKPOINT = ".simulate-checkpoint"


def _files(folder: Path) -> dict[str, bytes]:
    """The outputs in ``folder`` (the resume checkpoint left out)."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file() and CHECKPOINT not in p.relative_to(folder).parts}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Outputs of two complete runs (seed 1: the previous one; seed 2: the one that gets killed)."""
    base = tmp_path_factory.mktemp("simulate-kill")
    outputs = {}
    for seed in (1, 2):
        folder = base / f"seed{seed}"
        done = _cli(*ARGS, "--seed", str(seed), "--out", str(folder))
        _, err = done.communicate(timeout=600)
        assert done.returncode in (0, 1), err.decode()
        outputs[seed] = _files(folder)
    assert outputs[1].keys() == outputs[2].keys() and outputs[1]["metrics.json"] != outputs[2]["metrics.json"]
    return base, outputs


def _kill_after(folder: Path, old: dict[str, bytes], delay: float, sig: int) -> int:
    folder.mkdir()
    for name, data in old.items():
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
        (folder / name).write_bytes(data)
    process = _cli(*ARGS, "--seed", "2", "--out", str(folder))
    time.sleep(delay)
    process.send_signal(sig)
    process.communicate(timeout=120)
    return process.returncode


def _check(folder: Path, old: dict, new: dict, *, temporaries_allowed: bool) -> str:
    after = _files(folder)
    temporaries = [name for name in after if Path(name).name.endswith(".tmp")]
    assert temporaries_allowed or not temporaries, temporaries
    states = set()
    for name, data in after.items():
        if name in temporaries:
            continue
        assert name in old, f"unexpected file {name}"
        assert data in (old[name], new[name]), f"{name} is neither the old nor the new complete file"
        states.add("old" if data == old[name] else "new")
    assert after.keys() - set(temporaries) == old.keys(), "a previous output was removed"
    return "/".join(sorted(states))


@pytest.mark.parametrize("delay", [1.0, 3.0])
def test_sigterm_leaves_previous_outputs_whole_and_no_temporary(runs, tmp_path, delay):
    _, outputs = runs
    code = _kill_after(tmp_path / "out", outputs[1], delay, signal.SIGTERM)
    assert code in (-signal.SIGTERM, 0, 1)  # killed, or already finished
    states = _check(tmp_path / "out", outputs[1], outputs[2], temporaries_allowed=False)
    assert states in ("old", "new")  # never a mixture: the write of the set is not interrupted


@pytest.mark.parametrize("delay", [1.0, 3.0])
def test_sigkill_leaves_every_file_whole(runs, tmp_path, delay):
    _, outputs = runs
    code = _kill_after(tmp_path / "out", outputs[1], delay, signal.SIGKILL)
    assert code in (-signal.SIGKILL, 0, 1)
    _check(tmp_path / "out", outputs[1], outputs[2], temporaries_allowed=True)


@pytest.mark.slow
@pytest.mark.parametrize("delay", [0.2 * k for k in range(1, 40)])
def test_sigterm_sweep_over_the_whole_run(runs, tmp_path, delay):
    _, outputs = runs
    _kill_after(tmp_path / "out", outputs[1], delay, signal.SIGTERM)
    assert _check(tmp_path / "out", outputs[1], outputs[2], temporaries_allowed=False) in ("old", "new")


RESUME_ARGS = ["simulate", "--manoeuvre", "heading-step", "--runs", "200", "--chunk-runs", "10", "--seed", "4",
               "--quiet"]


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    folder = tmp_path_factory.mktemp("simulate-resume") / "reference"
    done = _cli(*RESUME_ARGS, "--out", str(folder))
    _, err = done.communicate(timeout=600)
    assert done.returncode in (0, 1), err.decode()
    assert not (folder / CHECKPOINT).exists()   # removed once the outputs are written
    return done.returncode, _files(folder)


def _kill_when_chunks_are_saved(folder: Path, sig: int, chunks: int) -> None:
    """Start the job and kill it once ``chunks`` chunk files are in its checkpoint."""
    process = _cli(*RESUME_ARGS, "--out", str(folder))
    deadline = time.monotonic() + 600
    while process.poll() is None and time.monotonic() < deadline:
        if len(list((folder / CHECKPOINT).glob("m0-r*.npz"))) >= chunks:
            break
        time.sleep(0.02)
    assert process.poll() is None, "the job ended before it could be interrupted"
    process.send_signal(sig)
    process.communicate(timeout=120)
    assert process.returncode == -sig


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL], ids=["SIGTERM", "SIGKILL"])
def test_interrupted_job_resumes_to_the_uninterrupted_result(uninterrupted, tmp_path, sig):
    code, reference = uninterrupted
    out = tmp_path / "out"
    out.mkdir()
    previous = {"metrics.json": b"previous metrics\n", "runs.csv": b"previous runs\n"}
    for name, data in previous.items():
        (out / name).write_bytes(data)
    _kill_when_chunks_are_saved(out, sig, chunks=3)
    assert _files(out) == previous          # killed while computing: the previous files, whole
    saved = sorted(p.name for p in (out / CHECKPOINT).glob("*.npz"))
    assert len(saved) >= 3

    rerun = _cli(*RESUME_ARGS, "--out", str(out))
    _, err = rerun.communicate(timeout=600)
    assert rerun.returncode == code, err.decode()
    resumed = re.search(r"resumed from \S+: (\d+) of 20 chunks", err.decode())
    assert resumed and int(resumed[1]) >= len(saved), err.decode()
    assert _files(out) == reference         # byte for byte the uninterrupted run's outputs
    assert not (out / CHECKPOINT).exists()
    assert not [p for p in out.rglob("*.tmp")]
