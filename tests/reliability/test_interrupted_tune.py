"""`robust-pi tune` killed with SIGTERM mid-run on a folder of previous outputs leaves them whole
and no temporary; a re-run then writes the same gains and certificate (bytes) as an
uninterrupted run. Slow: three tune runs. The identification cache (robust_pi.uncertain.cache)
is written atomically when identification ends, so a re-run after a kill past that point skips
identification; a kill before it repeats it. The D-K synthesis itself is not checkpointed."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
COMPARED = ("gains.json", "gains.csv", "certificate.json")


def _tune(out: Path, cache: Path) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(ROOT), ROBUST_PI_CACHE=str(cache))
    return subprocess.Popen([sys.executable, "-m", "robust_pi.cli.main", "tune", "--out", str(out), "--quiet",
                             "--seed", "0"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


@pytest.mark.slow
@pytest.mark.parametrize("delay", [15.0])
def test_killed_tune_then_rerun_gives_the_same_outputs(tmp_path, delay):
    reference = tmp_path / "reference"
    first = _tune(reference, tmp_path / "cache-a")
    first.communicate(timeout=3600)
    assert first.returncode in (0, 1)

    out = tmp_path / "out"
    out.mkdir()
    previous = {name: f"previous {name}\n".encode() for name in ("gains.json", "report.md")}
    for name, data in previous.items():
        (out / name).write_bytes(data)
    killed = _tune(out, tmp_path / "cache-b")
    time.sleep(delay)
    killed.send_signal(signal.SIGTERM)
    killed.communicate(timeout=120)
    assert killed.returncode == -signal.SIGTERM
    after = {str(p.relative_to(out)): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert after == previous  # killed before the final write: the previous files, whole, nothing else

    rerun = _tune(out, tmp_path / "cache-b")
    rerun.communicate(timeout=3600)
    assert rerun.returncode == first.returncode
    for name in COMPARED:
        if (reference / name).exists():
            assert (out / name).read_bytes() == (reference / name).read_bytes(), name
    assert not [p for p in out.rglob("*.tmp")]
