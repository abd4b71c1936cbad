"""``robust-pi simulate``: nonlinear slip-plant validation of a heading-PI gain set (docs/cli.md §simulate).

A thin adapter: load the scenario (default: the packaged one), take the scenario's baseline PI
or a ``robust-pi/gains@1`` file (fixed gains or a gain schedule, robust_pi.export.schedule), run the manoeuvres (``robust_pi.validation.runner``), and write
DIR/metrics.json, DIR/traces.csv, DIR/plots/heading.png (and DIR/runs.csv with ``--runs`` > 1)
all at the end. With ``--runs`` > 1 the runs go in chunks (robust_pi.validation.chunks) whose
results are kept in a checkpoint until the outputs are written, so a rerun of an interrupted job
resumes (robust_pi.validation.checkpoint). A job over ``--max-runs`` or too large for the memory available is refused before it starts
(exit 2, with the estimate of robust_pi.validation.cost). Exit 1 (after writing) when a run was flagged unstable or in sustained oscillation
(robust_pi.model.metrics): both are "not robust".
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn
from rich.table import Table

from robust_pi.cli.out_folder import announce, require_folder
from robust_pi.cli.options import (DrawSeed, ManoeuvreOpt, OutDir, ScenarioArg, Scheduler,
                                chosen_manoeuvres, default_out)
from robust_pi.errors import BadInputError
from robust_pi.io.atomic import OutputSet, dumps_json
from robust_pi.io.limits import refuse_beyond
from robust_pi.validation.cost import simulate_estimate
from robust_pi.scenario import default_scenario_path, load_scenario
from robust_pi.validation.executors import job_executor
from robust_pi.export.schedule import ScheduleTable, read_controller_gains
from robust_pi.validation.metrics_doc import FIELDS, cell_text, metrics_document
from robust_pi.validation.plots import heading_png
from robust_pi.validation.checkpoint import Checkpoint
from robust_pi.validation.chunks import Job
from robust_pi.validation.job import run_job
from robust_pi.validation.tables import runs_csv, traces_csv


#: Runs accepted without ``--max-runs``: about 10 min of kernel time and 6 GB with every manoeuvre
#: (robust_pi.validation.cost).
DEFAULT_MAX_RUNS = 10000
#: Runs per chunk (one engine batch of one manoeuvre; about 150 MB at 3000 steps per run).
DEFAULT_CHUNK_RUNS = 250


def register(app: typer.Typer) -> None:
    """Add the ``simulate`` verb to the application."""
    app.command("simulate")(simulate)


def simulate(
    scenario: ScenarioArg = None,
    gains: Annotated[Optional[Path], typer.Option(help="robust-pi/gains@1 JSON: fixed kp, ki or a gain schedule (default: the scenario's baseline PI).")] = None,
    manoeuvre: ManoeuvreOpt = None,
    heading_loop: Annotated[bool, typer.Option("--heading-loop/--no-heading-loop", help="Run with the heading PI (default) or without it (the open-loop comparison).")] = True,
    runs: Annotated[int, typer.Option(min=1, help="Runs; > 1 samples the scenario's ranges (Monte Carlo) and reports the worst.")] = 1,
    seed: DrawSeed = 0,
    chunk_runs: Annotated[int, typer.Option("--chunk-runs", min=1, help="Runs per chunk: with --runs > 1 each finished chunk is kept in DIR/.simulate-checkpoint/ and a rerun of the same job resumes from it (the results do not depend on the chunking).")] = DEFAULT_CHUNK_RUNS,
    max_runs: Annotated[int, typer.Option("--max-runs", min=1, help="Refuse more --runs than this (exit 2, with the estimated time and memory); raise it to run a larger job. A job that would not fit in memory is refused whatever this says.")] = DEFAULT_MAX_RUNS,
    workers: Annotated[int, typer.Option(min=1, help="Local worker processes (one job per chunk of runs of one manoeuvre).")] = 1,
    scheduler: Scheduler = None,
    out: OutDir = default_out("simulate"),
    quiet: Annotated[bool, typer.Option("--quiet", help="No progress bar or summary.")] = False,
    json_output: Annotated[bool, typer.Option("--json", help="Print the metrics document on standard output.")] = False,
) -> None:
    """Validate heading-PI gains on the nonlinear wheel-slip plant.

    A run is flagged unstable when it diverged or its heading deviation did not decay, and
    oscillating when its loop error is in a sustained oscillation above the sensor floor (a limit
    cycle). A settling time that was not reached is "not settled" (null in metrics.json).
    """
    require_folder(out)
    scenario_path = scenario if scenario is not None else default_scenario_path()
    loaded = load_scenario(scenario_path)
    period = loaded.firmware.control_period.value
    schedule = None
    if gains is None:
        kp, ki = loaded.baseline.kp.value, loaded.baseline.ki.value
    else:
        read = read_controller_gains(gains, control_period=period)
        if isinstance(read, ScheduleTable):
            schedule, kp, ki = read, float(read.kp[0, 0]), float(read.ki[0, 0])
        else:
            kp, ki = read.kp, read.ki
    names = chosen_manoeuvres(loaded, manoeuvre, scenario_path)
    refuse_beyond(simulate_estimate(loaded, names, runs, chunk_runs=chunk_runs, workers=workers),
                  within_budget=runs <= max_runs, override=f"--max-runs (now {max_runs})", source="simulate",
                  key="--runs")
    job = Job(scenario=loaded, kp=kp, ki=ki, manoeuvres=names, runs=runs, seed=seed, heading_enabled=heading_loop,
              chunk_runs=chunk_runs, schedule=schedule)
    checkpoint = Checkpoint(out, job, loaded.sha256) if runs > 1 else None
    with job_executor(workers=workers, scheduler=scheduler) as executor, \
            _progress(quiet, len(job.chunks())) as advance:
        result = run_job(job, checkpoint=checkpoint, executor=executor, progress=advance, note=_note)
    document = metrics_document(result)
    _write(out, document, result)
    if checkpoint is not None:
        checkpoint.discard()
    if json_output:
        typer.echo(dumps_json(document), nl=False)
    elif not quiet:
        _summary(document, loaded.name, _gains_text(kp, ki, schedule), out)
    if any(m["unstable_runs"] or m["oscillating_runs"] for m in document["manoeuvres"].values()):
        raise typer.Exit(1)


def _write(out: Path, document: dict, result) -> None:
    files = OutputSet(out)
    files.add_json("metrics.json", document)
    files.add_text("traces.csv", traces_csv(result))
    if result.runs > 1:
        files.add_text("runs.csv", runs_csv(result))
    files.add_bytes("plots/heading.png", heading_png(result))
    announce(out, files.names(), "simulate")
    try:
        files.commit()
    except OSError as exc:
        raise BadInputError(f"cannot write the outputs ({exc.strerror}: {exc.filename})", source=str(out),
                            key="--out") from None
    if files.removed:
        _note(f"removed {len(files.removed)} temporary file(s) an interrupted earlier write left: "
              f"{', '.join(str(p) for p in files.removed)}")


def _note(line: str) -> None:
    typer.echo(f"robust-pi: note: {line}", err=True)


class _progress:
    """Context manager yielding ``advance(name)``; a rich bar on standard error unless quiet."""

    def __init__(self, quiet: bool, total: int):
        self.bar = None if quiet else Progress(TextColumn("simulate {task.description}"), BarColumn(),
                                               MofNCompleteColumn(), console=Console(stderr=True), transient=True)
        self.total = total

    def __enter__(self):
        if self.bar is None:
            return lambda name: None
        self.bar.start()
        task = self.bar.add_task("manoeuvres", total=self.total)
        return lambda name: self.bar.update(task, advance=1, description=name)

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.stop()
        return False


_HEADERS = {"peak_heading_deg": "peak deg", "final_heading_deg": "final deg", "settling_time_s": "settle s",
            "iae_deg_s": "IAE deg*s", "lateral_drift_m": "drift m", "saturated_steps": "sat steps",
            "unstable_runs": "unstable", "oscillating_runs": "oscillating"}


def _gains_text(kp: float, ki: float, schedule: ScheduleTable | None) -> str:
    if schedule is None:
        return f"Kp = {kp:.4g} 1/s, Ki = {ki:.4g} 1/s^2"
    m, n = schedule.shape
    return (f"gain schedule {m} x {n} over (|e_y|, |Δe_y|), Kp {schedule.kp.min():.4g}..{schedule.kp.max():.4g} 1/s, "
            f"Ki {schedule.ki.min():.4g}..{schedule.ki.max():.4g} 1/s^2")


def _summary(document: dict, scenario: str, gains: str, out: Path) -> None:
    console = Console()
    console.width = max(console.width, 130)
    console.print(f"{scenario}: {gains} (worst over runs)", soft_wrap=True)
    table = Table()
    table.add_column("manoeuvre", no_wrap=True)
    columns = (*FIELDS, "unstable_runs", "oscillating_runs")
    for column in columns:
        table.add_column(_HEADERS[column], justify="right", no_wrap=True)
    for name, m in document["manoeuvres"].items():
        table.add_row(name, *(cell_text(k, m[k]) for k in columns))
    console.print(table)
    console.print(f"wrote {out}/metrics.json, traces.csv, plots/heading.png", soft_wrap=True)
