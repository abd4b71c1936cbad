"""A resume checkpoint folder keyed by its job's identity (docs/formats.md §simulate-checkpoint,
§schedule-checkpoint).

The folder holds ``job.json`` — the JSON identity (key) of the job whose finished parts it keeps —
and one file per finished part, each written atomically (robust_pi.io.atomic), the key first. A
later run of the same job opens the folder and reads the parts back; a folder of another job (a
different or unreadable ``job.json``) is removed, with a note saying which keys differ; temporary
files left by a killed writer are removed. What a part is, and how it reads back, is the caller's.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Iterable

from robust_pi.errors import BadInputError
from robust_pi.io.atomic import atomic_write_bytes, dumps_json, remove_stale_temporaries

JOB_FILE = "job.json"


class KeyedFolder:
    """The checkpoint folder ``folder`` of the job identified by ``key``; ``notes`` says what was found."""

    def __init__(self, folder: Path, key: dict):
        self.folder = Path(folder)
        self.key = key
        self.notes: list[str] = []
        self._started = False

    def open(self, names: Iterable[str]) -> bool:
        """True when the folder holds this job's checkpoint (its parts may then be read); stale
        temporaries of ``names`` are removed first, and another job's folder is discarded."""
        if not self.folder.is_dir():
            return False
        remove_stale_temporaries(self.folder, [JOB_FILE, *names])
        try:
            key = json.loads((self.folder / JOB_FILE).read_text())
        except (OSError, ValueError):
            key = None
        if key != self.key:
            self.discard()
            self.notes.append(f"discarded the checkpoint in {self.folder}: {_differences(key, self.key)}")
            return False
        self._started = True
        return True

    def write(self, name: str, data: bytes) -> None:
        """Write one finished part (and, first, the job's identity); a write error is bad ``--out``."""
        try:
            if not self._started:
                atomic_write_bytes(self.folder / JOB_FILE, dumps_json(self.key).encode())
                self._started = True
            atomic_write_bytes(self.folder / name, data)
        except OSError as exc:
            raise BadInputError(f"cannot write the checkpoint ({exc.strerror}: {exc.filename})",
                                source=str(self.folder), key="--out") from None

    def discard(self) -> None:
        """Remove the folder (after the outputs are written, or when it belongs to another job)."""
        shutil.rmtree(self.folder, ignore_errors=True)
        self._started = False


def _differences(old, new: dict) -> str:
    """Why a checkpoint's job.json is not this job's, in words."""
    if not isinstance(old, dict):
        return f"its {JOB_FILE} is missing or unreadable"
    keys = ", ".join(k for k in new if old.get(k) != new[k]) or "its keys"
    return f"it is of an interrupted run of another job (different {keys})"
