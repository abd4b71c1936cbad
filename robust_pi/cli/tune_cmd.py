"""``robust-pi tune``: robust tuning of the heading PI, certificate, report (docs/cli.md §tune).

A thin adapter over robust_pi.tuning: scenario + formulation → identified uncertain plant →
structured μ-synthesis (D-K) → every-frequency certificate → gains.json, gains.csv,
certificate.json, report.md, plots/*.png, all written at the end (OutputSet). Exit 1 (after
writing everything) if the robust-performance goal is not certified.

Before writing, tune looks at the ``--out`` folder (cli.out_folder): files it does not write are
left as they are and listed on standard error (also with ``--quiet``), as are outputs of another
verb and the files of theirs this run replaces. An ``--out`` that is an existing file is bad
input, refused before the (long) computation.

A formulation with ``controller.structure = "full-order"`` (formulations/full-order-dk-v1.toml)
runs the study's full-order D-K design instead (robust_pi.fullorder.run): controller.json,
comparison.json, certificate.json (when the loop is certified), report.md, plots/*.png; the exit
code is the same rule (1: the full-order loop's goal is not certified).

A formulation of kind ``"scheduled"`` certifies its distinct node gain pairs as independent jobs
(robust_pi.schedule_design.jobs): in this process, on ``--workers N`` local processes or on the Dask
scheduler at ``--scheduler ADDRESS`` (the executors of ``simulate``), beside two more jobs on the same
executor (the nodes' sectors with the nonlinear validation, the hull LMI: schedule_design.side_jobs),
each finished pair kept in DIR/.tune-checkpoint/ until the outputs are written, so a rerun of an
interrupted schedule tune resumes without redoing finished pairs. ``--workers`` and ``--scheduler`` apply to schedules only.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from robust_pi.cli.out_folder import announce, require_folder
from robust_pi.cli.options import FormulationOpt, OutDir, QuietProgress, ScenarioArg, Scheduler, default_out
from robust_pi.errors import BadInputError
from robust_pi.io.atomic import OutputSet, dumps_json
from robust_pi.io.threads import single_threaded_blas


#: Names a tune run writes (some only when certified): in the folder but not written now = stale.
TUNE_NAMES = ("gains.json", "gains.csv", "certificate.json", "report.md", "controller.json", "comparison.json")


def register(app: typer.Typer) -> None:
    app.command("tune")(tune)


def tune(
    scenario: ScenarioArg = None,
    formulation: FormulationOpt = None,
    seed: Annotated[Optional[int], typer.Option(help="Seed (identification runs and restarts; default: the formulation's).")] = None,
    out: OutDir = default_out("tune"),
    quiet: QuietProgress = False,
    json_out: Annotated[bool, typer.Option("--json", help="Machine-readable result on standard output.")] = False,
    plant: Annotated[Optional[Path], typer.Option("--plant", help="robust-pi/heading-model@1 from `robust-pi identify`: design and certify on it instead of identifying on the simulated plant.")] = None,
    workers: Annotated[int, typer.Option(min=1, help="Local worker processes for a schedule's node certificates (one job per distinct gain pair).")] = 1,
    scheduler: Scheduler = None,
) -> None:
    """Tune fixed Kp, Ki of the incremental heading PI and certify robust performance (or, for a
    formulation of kind "scheduled", certify a gain schedule's nodes at their frozen points; with a
    full-order formulation such as formulations/full-order-dk-v1.toml, the study's full-order D-K controller)."""
    single_threaded_blas()
    require_folder(out)
    from robust_pi.scenario import default_scenario_path, load_scenario
    from robust_pi.formulation.loader import default_formulation_path, load_formulation
    from robust_pi.tuning.pipeline import check_grid_below_nyquist
    from robust_pi.tuning.run import run_tune
    from robust_pi.fullorder.run import run_full_order_tune

    scenario_path = scenario or default_scenario_path()
    formulation_path = formulation or default_formulation_path()
    form = load_formulation(formulation_path)
    if form.kind == "scheduled" and plant is not None:
        raise BadInputError("a scheduled formulation is tuned on the simulated plant only", source="--plant",
                            key="--plant")
    if form.kind != "scheduled" and (workers > 1 or scheduler):
        raise BadInputError("--workers and --scheduler run a schedule's node certificates; this formulation "
                            f"is not of kind \"scheduled\"", source=str(formulation_path),
                            key="--scheduler" if scheduler else "--workers")
    model = None
    if plant is not None:
        from robust_pi.uncertain.identification.heading_model import load_heading_model

        model = load_heading_model(plant)
    sc = load_scenario(scenario_path)
    check_grid_below_nyquist(form, float(sc.firmware.control_period.value))   # before any work
    say = None if quiet else (lambda text: typer.echo(text, err=True))
    chosen_seed = form.solver.seed if seed is None else seed
    checkpoint = None
    if form.kind == "scheduled":
        result, checkpoint = _schedule(sc, form, scenario_path, formulation_path, chosen_seed, say, out,
                                       workers=workers, scheduler=scheduler)
    else:
        runner = run_full_order_tune if form.is_full_order else run_tune
        result = runner(sc, form, scenario_path=scenario_path, plant=model,
                        formulation_path=formulation_path, seed=chosen_seed, log=say)
    announce(out, result.files, "tune", earlier_own=TUNE_NAMES)
    files = OutputSet(out)
    for name, data in result.files.items():
        files.add_bytes(name, data)
    try:
        files.commit()
    except OSError as exc:
        raise BadInputError(f"cannot write the outputs ({exc.strerror}: {exc.filename})", source=str(out),
                            key="--out") from None
    if checkpoint is not None:
        checkpoint.discard()
    if json_out:
        typer.echo(dumps_json(result.summary), nl=False)
    elif not quiet:
        typer.echo(result.summary["verdict"], err=True)
    if not result.goal_met:
        raise typer.Exit(1)


def _schedule(sc, form, scenario_path, formulation_path, seed, say, out, *, workers, scheduler):
    """The schedule tune (robust_pi.schedule_design.run) with its node jobs on the chosen executor and
    their checkpoint in ``out``; returns (result, checkpoint)."""
    from robust_pi.io.digest import sha256_file
    from robust_pi.schedule_design.jobs import CellCheckpoint
    from robust_pi.schedule_design.run import run_schedule_tune
    from robust_pi.validation.executors import job_executor

    checkpoint = CellCheckpoint(out, scenario_sha256=sha256_file(scenario_path),
                                formulation_sha256=sha256_file(formulation_path), seed=seed)
    with job_executor(workers=workers, scheduler=scheduler) as executor:
        result = run_schedule_tune(sc, form, scenario_path=scenario_path, formulation_path=formulation_path,
                                   seed=seed, log=say, executor=executor, checkpoint=checkpoint)
    return result, checkpoint
