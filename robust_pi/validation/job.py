"""Run a chunked ``simulate`` job (robust_pi.validation.chunks), resuming from its checkpoint.

The chunks a checkpoint already holds are taken from it; the others are computed serially or on
an executor (``concurrent.futures``: a chunk is a pure function of picklable values) and each is
saved to the checkpoint as soon as it is finished, so an interruption loses at most the chunks
that were being computed. Chunks are merged as they come (``chunks.Merger``): the memory holds
every run's metrics but only one trajectory per manoeuvre. The merged result does not depend on which chunks came from where.
"""

from __future__ import annotations

from concurrent.futures import Executor, as_completed
from typing import Callable

from robust_pi.validation.checkpoint import Checkpoint
from robust_pi.validation.chunks import ChunkResult, Job, Merger, job_result, run_chunk
from robust_pi.validation.runner import ValidationRun


def run_job(job: Job, *, checkpoint: Checkpoint | None = None, executor: Executor | None = None,
            progress: Callable[[str], None] | None = None, note: Callable[[str], None] | None = None) -> ValidationRun:
    """Every chunk of ``job`` (loaded or computed), merged; ``progress(name)`` after each chunk,
    ``note(line)`` for what the checkpoint held."""
    report = progress or (lambda name: None)
    mergers = {name: Merger(name) for name in job.manoeuvres}
    done: set[tuple[str, int]] = set()

    def keep(chunk: ChunkResult, *, save: bool) -> None:
        mergers[chunk.name].add(chunk)
        done.add((chunk.name, chunk.start))
        if save and checkpoint is not None:
            checkpoint.save(chunk)
        report(chunk.name)

    for chunk in [] if checkpoint is None else checkpoint.load():
        keep(chunk, save=False)
    for line in [] if checkpoint is None else checkpoint.notes:
        (note or (lambda text: None))(line)
    todo = [(name, start, stop) for name, start, stop in job.chunks() if (name, start) not in done]
    common = dict(kp=job.kp, ki=job.ki, runs=job.runs, seed=job.seed, heading_enabled=job.heading_enabled,
                  schedule=job.schedule)
    if executor is None:
        for name, start, stop in todo:
            keep(run_chunk(job.scenario, name, start=start, stop=stop, **common), save=True)
    else:
        futures = [executor.submit(run_chunk, job.scenario, name, start=start, stop=stop, **common)
                   for name, start, stop in todo]
        for future in as_completed(futures):
            keep(future.result(), save=True)
    return job_result(job, mergers)
