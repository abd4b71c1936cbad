"""The resume checkpoint of a chunked ``simulate`` job (docs/formats.md §simulate-checkpoint).

While ``simulate --runs N`` (N > 1) runs, every finished chunk (robust_pi.validation.chunks) is
written atomically to ``OUT/.simulate-checkpoint/m<i>-r<start>.npz`` (manoeuvre i of the job, its
first run), next to ``job.json``: the job's identity (``job_key``). A later run of the same job
in the same folder loads the chunks it finds there and computes only the others; its results are
those of an uninterrupted run (a run's result depends on its index only). A checkpoint of another
job, or of another version of the code, is discarded; a chunk file that does not read back as a
complete chunk of this job is recomputed. The folder is removed once the outputs are written.
"""

from __future__ import annotations

import io
import zipfile
from dataclasses import fields
from functools import lru_cache
from pathlib import Path
from typing import Iterator

import numpy as np

import robust_pi
from robust_pi.io.checkpoint_folder import KeyedFolder
from robust_pi.io.digest import sha256_bytes, sources_sha256
from robust_pi.model.experiments import Trajectory
from robust_pi.validation.chunks import METRIC_TYPES, SHARED_FIELDS, ChunkResult, Job
from robust_pi.validation.metrics_doc import worst_run

FOLDER = ".simulate-checkpoint"
SCHEMA = "robust-pi/simulate-checkpoint@1"
#: Packages whose code determines a chunk's numbers (the engine, the scenario mapping, the metrics).
_SOURCES = ("model", "scenario", "validation")
_READ_ERRORS = (OSError, ValueError, KeyError, TypeError, EOFError, zipfile.BadZipFile)


@lru_cache(maxsize=1)
def code_digest() -> str:
    """SHA-256 over the package version and the sources of ``_SOURCES`` (``io.digest.sources_sha256``)."""
    return sha256_bytes(robust_pi.__version__.encode() + b"\0" + sources_sha256(_SOURCES).encode())


def job_key(job: Job, scenario_sha256: str) -> dict:
    """What identifies a job's results: inputs, chunking and code."""
    return {"schema": SCHEMA, "scenario_sha256": scenario_sha256, "kp": float(job.kp), "ki": float(job.ki),
            "manoeuvres": list(job.manoeuvres), "runs": job.runs, "seed": job.seed,
            "heading_loop": bool(job.heading_enabled), "chunk_runs": job.chunk_runs, "code_sha256": code_digest(),
            "schedule": None if job.schedule is None else _schedule_digest(job.schedule)}


def _schedule_digest(table) -> str:
    """sha256 of the table's breakpoints and node gains (float64 bytes) and its control period."""
    parts = [np.asarray(getattr(table, f), dtype=np.float64).tobytes()
             for f in ("e_breakpoints", "de_breakpoints", "kp", "ki", "control_period")]
    return sha256_bytes(b"\0".join(parts))


def chunk_name(job: Job, name: str, start: int) -> str:
    return f"m{job.manoeuvres.index(name)}-r{start}.npz"


class Checkpoint(KeyedFolder):
    """The checkpoint folder of one job in ``out`` (robust_pi.io.checkpoint_folder); ``notes`` says what ``load`` found."""

    def __init__(self, out: Path, job: Job, scenario_sha256: str):
        super().__init__(Path(out) / FOLDER, job_key(job, scenario_sha256))
        self.job = job

    def load(self) -> Iterator[ChunkResult]:
        """The finished chunks of this job found in the folder, one by one (a checkpoint of another
        job is removed); ``notes`` is complete once the iteration ends."""
        if not self.open([chunk_name(self.job, n, s) for n, s, _ in self.job.chunks()]):
            return
        found = 0
        for name, start, stop in self.job.chunks():
            path = self.folder / chunk_name(self.job, name, start)
            if path.exists():
                chunk = _read_chunk(path, name, start, stop)
                if chunk is None:
                    self.notes.append(f"{path}: not a complete chunk of this job, computed again")
                    continue
                found += 1
                yield chunk
        if found:
            self.notes.append(f"resumed from {self.folder}: {found} of {len(self.job.chunks())} chunks "
                              f"already computed by an interrupted run")

    def save(self, chunk: ChunkResult) -> None:
        """Write one finished chunk (and, first, the job's identity)."""
        self.write(chunk_name(self.job, chunk.name, chunk.start), _chunk_bytes(chunk))


def _chunk_bytes(chunk: ChunkResult) -> bytes:
    arrays = {f"metric_{key}": np.array([r[key] for r in chunk.per_run]) for key in METRIC_TYPES}
    arrays |= {f"worst_{f.name}": getattr(chunk.worst, f.name) for f in fields(Trajectory)}
    buffer = io.BytesIO()
    np.savez(buffer, band=chunk.band, worst_index=np.array(chunk.worst_index), **arrays)
    return buffer.getvalue()


def _read_chunk(path: Path, name: str, start: int, stop: int) -> ChunkResult | None:
    """The chunk stored at ``path``, or None when it is not a consistent chunk of runs start .. stop - 1."""
    try:
        with np.load(io.BytesIO(path.read_bytes()), allow_pickle=False) as data:
            columns = {key: data[f"metric_{key}"] for key in METRIC_TYPES}
            worst = Trajectory(**{f.name: data[f"worst_{f.name}"] for f in fields(Trajectory)})
            band, worst_index = data["band"], int(data["worst_index"])
    except _READ_ERRORS:
        return None
    count, steps = stop - start, worst.t.size
    if any(c.shape != (count,) for c in columns.values()) or band.shape != (2, steps):
        return None
    if any(getattr(worst, f.name).shape[:2] != ((1, steps) if f.name != "status" else (1,))
           for f in fields(Trajectory) if f.name not in SHARED_FIELDS):
        return None
    per_run = tuple({key: kind(columns[key][i]) for key, kind in METRIC_TYPES.items()} for i in range(count))
    if worst_index != start + worst_run(per_run):
        return None
    return ChunkResult(name=name, start=start, per_run=per_run, band=band, worst_index=worst_index, worst=worst)
