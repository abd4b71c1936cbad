"""Output files are created with the user's umask (mode 0666 & ~umask, as open() creates files),
not mkstemp's 0600; a failed write leaves no temporary file; an existing file is replaced whole."""

from __future__ import annotations

import os
import stat

import pytest

from robust_pi.io.atomic import OutputSet, atomic_write_bytes, atomic_write_json


@pytest.fixture
def umask():
    """Set the process umask for one test and restore it afterwards."""
    previous = os.umask(0o022)
    os.umask(previous)
    yield lambda mask: os.umask(mask)
    os.umask(previous)


def _mode(path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


@pytest.mark.parametrize("mask", [0o022, 0o002, 0o077, 0o027], ids=oct)
def test_files_follow_the_umask(tmp_path, umask, mask):
    umask(mask)
    single = atomic_write_json(tmp_path / "a.json", {"a": 1})
    staged = OutputSet(tmp_path / "set")
    staged.add_text("b.txt", "text")
    staged.add_bytes("plots/c.png", b"\x89PNG")
    written = [single, *staged.commit()]
    assert [_mode(p) for p in written] == [0o666 & ~mask] * 3
    reference = tmp_path / "open.txt"
    reference.write_text("x")                      # what the user's own tools would create
    assert _mode(reference) == 0o666 & ~mask


def test_replacing_a_file_is_whole_and_leaves_no_temporaries(tmp_path, umask):
    umask(0o022)
    path = tmp_path / "x.json"
    atomic_write_bytes(path, b"old")
    atomic_write_bytes(path, b"new")
    assert path.read_bytes() == b"new" and sorted(p.name for p in tmp_path.iterdir()) == ["x.json"]


def test_failed_write_removes_its_temporary(tmp_path, monkeypatch):
    def broken(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", broken)
    with pytest.raises(OSError, match="disk full"):
        atomic_write_bytes(tmp_path / "y.json", b"data")
    assert list(tmp_path.iterdir()) == []
