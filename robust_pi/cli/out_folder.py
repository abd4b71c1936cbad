"""What is already in an ``--out`` folder before a verb writes its own files into it.

A verb writes only its own files (atomically, io.atomic.OutputSet) and never deletes anything, so
a folder that already holds other files ends up mixing them with the new results. ``survey``
lists, before the write, the files the verb will not write ("foreign" files: left as they are),
recognises the outputs of other verbs by their file names (and, for metrics.json, its schema),
and names the files that this write replaces. Hidden entries (names starting with ".") are not
listed; the walk stops after ``LIMIT`` files so that ``--out`` on a large tree stays cheap.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

from robust_pi.cli.verb_help import DEFAULT_OUT
from robust_pi.errors import BadInputError

LIMIT = 2000
SHOWN = 8

#: Files that identify another verb's output folder (relative paths).
SIGNATURES = {
    "simulate": ("traces.csv", "runs.csv"),
    "export-c": ("robust_pi_heading.h", "robust_pi_heading.c"),
    "identify": ("plant.json",),
}
#: Further files of those verbs, whose names alone do not tell which verb wrote them.
SHARED_NAMES = {"simulate": ("plots/heading.png",),
                "compare": ("report.md", "plots/heading.png", "plots/large-disturbance-robust-vs-traditional.png",
                            "plots/large-disturbance-all.png")}   # validation.compare_figures.LARGE_PAIR, LARGE_ALL
#: The schema of metrics.json tells simulate and compare apart.
METRICS_SCHEMAS = {"robust-pi/metrics@1": "simulate", "robust-pi/comparison@1": "compare"}


@dataclass(frozen=True)
class Survey:
    """The folder before the write: foreign files, other verbs' outputs, files to be replaced."""

    folder: Path
    foreign: tuple[str, ...]
    others: dict[str, tuple[str, ...]]
    replaced_of_others: tuple[str, ...]
    truncated: bool

    def notes(self, verb: str, earlier_own: Iterable[str] = ()) -> list[str]:
        """One line per finding, in words (empty when the folder held nothing foreign)."""
        lines = []
        stale = [name for name in self.foreign if name in set(earlier_own)]
        other = [name for name in self.foreign if name not in stale]
        if other:
            more = " or more" if self.truncated else ""
            lines.append(f"{self.folder} holds {len(other)}{more} file(s) that {verb} does not write, left as they are: "
                         f"{_listing(other)}")
        if stale:
            lines.append(f"{self.folder} holds {_listing(stale)} from an earlier run, not written by this one: "
                         f"they are not about these results")
        for name, files in self.others.items():
            if name == verb:          # the verb's own earlier outputs: replaced or listed above
                continue
            lines.append(f"{self.folder} holds outputs of robust-pi {name} ({_listing(files)}); {verb}'s results are "
                         f"written beside them" + (f" and replace {_listing(self.replaced_of_others)}"
                                                   if self.replaced_of_others else "")
                         + f"; give {verb} a folder of its own (its default is ./{DEFAULT_OUT[verb]})")
        return lines


def require_folder(out: Path) -> None:
    """``--out`` must be a folder or not exist yet (checked before any long computation: exit 2)."""
    if out.exists() and not out.is_dir():
        raise BadInputError("cannot write the outputs: it exists and is not a folder (--out names a folder)",
                            source=str(out), key="--out")


def survey(out: Path, written: Iterable[str]) -> Survey:
    """What ``out`` holds besides the files about to be written (relative posix paths)."""
    written = set(written)
    present, truncated = _files(out)
    foreign = tuple(name for name in present if name not in written)
    others = _other_verbs(out, set(present))
    replaced = tuple(sorted(written & {f for files in others.values() for f in files}))
    return Survey(folder=out, foreign=foreign, others=others, replaced_of_others=replaced, truncated=truncated)


def _files(out: Path) -> tuple[list[str], bool]:
    if not out.is_dir():
        return [], False
    found: list[str] = []
    for root, dirs, files in os.walk(out):
        dirs[:] = sorted(d for d in dirs if not d.startswith("."))
        for name in sorted(files):
            if name.startswith("."):
                continue
            found.append((Path(root) / name).relative_to(out).as_posix())
            if len(found) >= LIMIT:
                return found, True
    return found, False


def _other_verbs(out: Path, present: set[str]) -> dict[str, tuple[str, ...]]:
    """Other verbs whose outputs are in the folder, with the files that show it."""
    found: dict[str, list[str]] = {}
    for verb, names in SIGNATURES.items():
        hits = [n for n in names if n in present]
        if hits:
            found.setdefault(verb, []).extend(hits)
    if "metrics.json" in present:
        verb = METRICS_SCHEMAS.get(_schema(out / "metrics.json"), "simulate or compare")
        found.setdefault(verb, []).insert(0, "metrics.json")
    for verb, names in SHARED_NAMES.items():
        if verb in found:
            found[verb] += [n for n in names if n in present and n not in found[verb]]
    return {verb: tuple(files) for verb, files in found.items()}


def _schema(path: Path) -> str | None:
    try:
        document = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return document.get("schema") if isinstance(document, dict) else None


def _listing(names) -> str:
    names = list(names)
    shown = ", ".join(names[:SHOWN])
    return shown + (f" and {len(names) - SHOWN} more" if len(names) > SHOWN else "")


def announce(out: Path, written: Iterable[str], verb: str, *, earlier_own: Iterable[str] = (), echo=None) -> list[str]:
    """Print the survey's notes on standard error ("robust-pi: note: ..."); returns them."""
    import typer

    lines = survey(out, written).notes(verb, earlier_own=earlier_own)
    for line in lines:
        (echo or (lambda text: typer.echo(text, err=True)))(f"robust-pi: note: {line}")
    return lines
