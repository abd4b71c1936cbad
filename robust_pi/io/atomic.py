"""Atomic output: no verb leaves a half-written file (docs/formats.md §conventions).

Files are written to a temporary name in the destination directory and renamed into place
(``os.replace`` is atomic on POSIX). The temporary file is created with mode 0666 filtered by the
user's umask, as ``open()`` would create the file itself (``tempfile.mkstemp`` would make it 0600,
unreadable to the user's group whatever the umask says). ``OutputSet`` stages several files and commits them only
when the whole computation succeeded, so a failure leaves no output at all.

Termination: a SIGTERM (or SIGINT) that arrives while files are being written is held until the
write (a whole ``OutputSet``) is finished, then delivered with the disposition the process had
before (``_held_signals``): a killed run leaves each output either the previous complete file or
the new complete one, the set from one run, and no temporary file. A SIGTERM during the
computation, before any write, kills the process with the outputs untouched. SIGKILL cannot be
caught: it may leave a ``.NAME.<pid>-<random>.tmp`` temporary, never a partial file under NAME;
the next ``OutputSet`` that writes NAME there removes such a stale temporary (one whose writing
process no longer runs, ``remove_stale_temporaries``) and lists it in ``OutputSet.removed``.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import secrets
import signal
import threading
from pathlib import Path
from typing import Any


#: Signals held back while outputs are written.
_HELD = (signal.SIGTERM, signal.SIGINT)


@contextlib.contextmanager
def _held_signals():
    """Hold SIGTERM/SIGINT for the duration of the block, then deliver them.

    A Python-level handler records the signal (CPython runs it in the main thread between bytecodes,
    whichever thread the kernel picked). On exit the previous handlers are restored and a recorded
    signal is re-raised with ``signal.raise_signal``, so the process ends as it would have (exit
    status 128 + 15 = 143 for SIGTERM under the default disposition). Only in the main thread
    (signal handlers cannot be installed elsewhere); nested blocks defer to the outermost.
    """
    if threading.current_thread() is not threading.main_thread() or getattr(_held_signals, "active", False):
        yield
        return
    received: list[int] = []
    previous = {sig: signal.signal(sig, lambda signum, frame: received.append(signum)) for sig in _HELD}
    _held_signals.active = True
    try:
        yield
    finally:
        _held_signals.active = False
        for sig, handler in previous.items():
            signal.signal(sig, signal.SIG_DFL if handler is None else handler)
        for sig in dict.fromkeys(received):
            signal.raise_signal(sig)


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> Path:
    """Write ``data`` to ``path`` through a temporary file and an atomic rename."""
    with _held_signals():
        return _write_through_temporary(Path(path), data)


def _write_through_temporary(target: Path, data: bytes) -> Path:
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = _create_temporary(target)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return target


#: ``.NAME.<pid>-<12 hex>.tmp`` (and ``.NAME.<12 hex>.tmp``, the name without the writer's pid).
_TEMPORARY = re.compile(r"^\.(?P<name>.+)\.(?:(?P<pid>[0-9]+)-)?[0-9a-f]{12}\.tmp$")


def _create_temporary(target: Path, attempts: int = 100) -> tuple[int, Path]:
    """A new file ``.NAME.<pid>-<random>.tmp`` beside ``target``, opened exclusively (O_EXCL: never
    an existing file) with mode 0666 & ~umask."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0)
    for _ in range(attempts):
        tmp = target.parent / f".{target.name}.{os.getpid()}-{secrets.token_hex(6)}.tmp"
        try:
            return os.open(tmp, flags, 0o666), tmp
        except FileExistsError:
            continue
    raise FileExistsError(f"no free temporary name beside {target} after {attempts} attempts")


def _running(pid: int) -> bool:
    """Whether a process ``pid`` exists (``kill(pid, 0)`` succeeds, or is refused: another user's)."""
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except PermissionError:
        return True
    except (ProcessLookupError, OverflowError):
        return False
    return True


def remove_stale_temporaries(directory: str | os.PathLike, names) -> list[Path]:
    """Remove the temporaries of ``names`` (file names) in ``directory`` that a killed writer left:
    those whose writer's pid no longer runs, and those without a pid. Returns the removed paths."""
    directory, wanted, removed = Path(directory), set(names), []
    try:
        entries = list(directory.iterdir())
    except OSError:
        return removed
    for entry in entries:
        match = _TEMPORARY.match(entry.name)
        if match is None or match["name"] not in wanted:
            continue
        if match["pid"] is not None and _running(int(match["pid"])):
            continue
        try:
            entry.unlink()
        except OSError:
            continue
        removed.append(entry)
    return removed


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    """Write UTF-8 text atomically."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def dumps_json(document: Any) -> str:
    """Deterministic JSON text: sorted keys, two-space indent, trailing newline."""
    return json.dumps(document, indent=2, sort_keys=True, allow_nan=False) + "\n"


def atomic_write_json(path: str | os.PathLike, document: Any) -> Path:
    """Write a JSON document atomically (NaN/Inf are refused: they are not JSON)."""
    return atomic_write_text(path, dumps_json(document))


class OutputSet:
    """Stage files in memory and write them all at the end, or none of them.

    >>> out = OutputSet("/tmp/robust-pi-doctest")
    >>> out.add_text("a.txt", "hello")
    >>> sorted(out.names())
    ['a.txt']
    """

    def __init__(self, directory: str | os.PathLike):
        self.directory = Path(directory)
        self._files: dict[str, bytes] = {}
        self.removed: list[Path] = []   #: stale temporaries of these files removed by ``commit``

    def add_bytes(self, name: str, data: bytes) -> None:
        self._files[name] = data

    def add_text(self, name: str, text: str) -> None:
        self.add_bytes(name, text.encode("utf-8"))

    def add_json(self, name: str, document: Any) -> None:
        self.add_text(name, dumps_json(document))

    def names(self) -> list[str]:
        return list(self._files)

    def commit(self) -> list[Path]:
        """Write every staged file atomically (SIGTERM held until all are in place); returns their
        paths. Stale temporaries of the same names (a killed earlier write) are removed first."""
        for name in self._files:
            target = self.directory / name
            self.removed += remove_stale_temporaries(target.parent, [target.name])
        with _held_signals():
            return [atomic_write_bytes(self.directory / name, data) for name, data in self._files.items()]
