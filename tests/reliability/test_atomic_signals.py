"""A SIGTERM during an OutputSet commit is held until every file is in place, then delivered:
the folder holds the whole new set, no temporary, and the process ends as SIGTERM ends it."""

import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

SCRIPT = textwrap.dedent("""
    import os, signal, sys
    from robust_pi.io import atomic
    real = atomic._write_through_temporary
    count = []
    def writing(target, data):
        count.append(target)
        if len(count) == 2:  # the signal arrives between the first and the second file
            os.kill(os.getpid(), getattr(signal, sys.argv[2]))
        return real(target, data)
    atomic._write_through_temporary = writing
    out = atomic.OutputSet(sys.argv[1])
    for name in ("a.json", "b.csv", "plots/c.png"):
        out.add_text(name, "new " + name)
    out.commit()
    print("after commit", flush=True)  # never reached: the held signal is delivered on leaving commit
""")


@pytest.mark.parametrize("name, code", [("SIGTERM", -signal.SIGTERM), ("SIGINT", -signal.SIGINT)])
def test_signal_during_commit_is_held_until_the_set_is_written(tmp_path, name, code):
    (tmp_path / "a.json").write_text("old a")
    (tmp_path / "b.csv").write_text("old b")
    done = subprocess.run([sys.executable, "-c", SCRIPT, str(tmp_path), name], capture_output=True, text=True,
                          cwd=tmp_path, env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"}, timeout=60)
    assert done.returncode == code, done.stderr  # SIGINT: an uncaught KeyboardInterrupt
    assert "after commit" not in done.stdout
    assert (tmp_path / "a.json").read_text() == "new a.json"
    assert (tmp_path / "b.csv").read_text() == "new b.csv"
    assert (tmp_path / "plots" / "c.png").read_text() == "new plots/c.png"
    assert not [p for p in tmp_path.rglob("*") if p.name.endswith(".tmp")]


def test_handlers_are_restored_after_commit(tmp_path):
    from robust_pi.io.atomic import OutputSet, atomic_write_text

    before = signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGINT)
    out = OutputSet(tmp_path)
    out.add_text("x.txt", "x")
    out.commit()
    atomic_write_text(tmp_path / "y.txt", "y")
    assert (signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGINT)) == before
