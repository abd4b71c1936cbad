"""``robust-pi compare``: heading controllers side by side on the nonlinear slip plant (docs/cli.md §compare).

A thin adapter over robust_pi.validation.compare. Controllers: ``traditional`` = the scenario's
baseline PI; ``robust`` = the PI of ``--gains`` (robust-pi/gains@1) or, without it, of the D-K
design ``robust-pi tune`` runs with its defaults (shipped formulation, its solver seed, the
identified plant from the disk cache; robust_pi.tuning.pipeline) — not certified here, ``robust-pi
tune`` writes the certificate; ``scheduled`` = the gain schedule of ``--schedule`` (robust-pi/gains@1 of
kind "scheduled") or, without it, the node table of the shipped formulation scheduled-pi-v1 (its
nodes are certified at their frozen points only where ``robust-pi tune`` proves them); ``full-order-dk``
= the robust-pi/controller@1 file of ``--controller`` or, without it, the full-order D-K design of
``robust-pi tune --formulation full-order-dk-v1.toml`` (discrete at the control period; from the D-K
disk cache when a tune or compare already designed it: robust_pi.fullorder.design) — not
certified here either. Writes DIR/metrics.json (robust-pi/comparison@1), DIR/report.md,
DIR/plots/heading.png and the large-disturbance figures (compare_figures.LARGE_PAIR, LARGE_ALL) all
at the end (OutputSet). Exit 1 (after writing) when a run of a compared controller was flagged unstable or in
sustained oscillation (robust_pi.model.metrics).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from robust_pi.cli.out_folder import announce, require_folder
from robust_pi.cli.options import (DrawSeed, ManoeuvreOpt, OutDir, QuietProgress, ScenarioArg, Scheduler, Workers,
                                chosen_manoeuvres, default_out)
from robust_pi.errors import BadInputError
from robust_pi.io.atomic import OutputSet, dumps_json

SCHEDULED_FORMULATION = "scheduled-pi-v1.toml"


def register(app: typer.Typer) -> None:
    app.command("compare")(compare)


def compare(
    scenario: ScenarioArg = None,
    gains: Annotated[Optional[Path], typer.Option(help="robust-pi/gains@1 of the robust PI (default: a D-K design run now).")] = None,
    controller: Annotated[Optional[Path], typer.Option(help="robust-pi/controller@1 state-space controller (full-order-dk; default: the full-order D-K design of full-order-dk-v1, designed now or from the cache).")] = None,
    schedule: Annotated[Optional[Path], typer.Option(help="robust-pi/gains@1 gain schedule (kind 'scheduled'; default: the node table of the shipped formulation scheduled-pi-v1).")] = None,
    manoeuvre: ManoeuvreOpt = None,
    runs: Annotated[int, typer.Option(min=1, help="Runs; > 1 samples the scenario's ranges and reports the worst.")] = 1,
    seed: DrawSeed = 0,
    workers: Workers = 1,
    scheduler: Scheduler = None,
    out: OutDir = default_out("compare"),
    quiet: QuietProgress = False,
    json_output: Annotated[bool, typer.Option("--json", help="Print the comparison document on standard output.")] = False,
) -> None:
    """Compare the traditional, robust, scheduled and full-order D-K heading controllers on the scenario's manoeuvres."""
    from robust_pi.scenario import default_scenario_path, load_scenario
    from robust_pi.validation.compare import comparison_metrics, run_comparison, spec_margins
    from robust_pi.validation.executors import job_executor

    say = (lambda text: None) if quiet else (lambda text: typer.echo(text, err=True))
    require_folder(out)
    scenario_path = scenario if scenario is not None else default_scenario_path()
    loaded = load_scenario(scenario_path)
    names = chosen_manoeuvres(loaded, manoeuvre, scenario_path)
    _refuse_bad_files(loaded, gains, controller, schedule)
    problem = _problem(loaded, scenario_path, say)
    specs, unavailable = _controllers(loaded, scenario_path, gains, controller, say, problem, schedule)
    with job_executor(workers=workers, scheduler=scheduler) as executor:
        result = run_comparison(loaded, specs, unavailable, manoeuvres=names, runs=runs, seed=seed,
                                executor=executor, progress=lambda text: say(f"simulated {text}"))
    document = comparison_metrics(result)
    for spec in specs:
        document["controllers"][spec.name]["margins"] = spec_margins(problem.loop, spec)
    _write(out, result, document)
    if json_output:
        typer.echo(dumps_json(document), nl=False)
    else:
        say(f"wrote {out}/metrics.json, report.md, plots/ (heading.png and the large-disturbance figures)")
    if result.any_unstable() or result.any_oscillating():
        raise typer.Exit(1)


def _refuse_bad_files(loaded, gains, controller, schedule=None) -> None:
    """Read the --gains, --controller and --schedule files first: a bad file exits 2 before any plant is identified."""
    from robust_pi.export.controller import read_controller
    from robust_pi.export.gains_reader import read_gains
    from robust_pi.export.schedule import read_schedule

    if controller is not None:
        read_controller(controller)
    if schedule is not None:
        read_schedule(schedule, control_period=float(loaded.firmware.control_period.value))
    if gains is not None:
        read_gains(gains, control_period=float(loaded.firmware.control_period.value))


def _problem(loaded, scenario_path: Path, say):
    """The tuning problem of ``robust-pi tune``'s defaults (identified plant from the disk cache when valid)."""
    from robust_pi.io.digest import sha256_file
    from robust_pi.formulation.loader import default_formulation_path, load_formulation
    from robust_pi.tuning.pipeline import build_problem

    say("identified uncertain plant (for the margins; disk cache when valid) ...")
    form = load_formulation(default_formulation_path())
    return build_problem(loaded, form, seed=form.solver.seed, scenario_sha256=sha256_file(scenario_path))


def _schedule_spec(loaded, schedule, period: float):
    from robust_pi.export.schedule import read_schedule
    from robust_pi.formulation.loader import default_formulation_path, load_formulation
    from robust_pi.schedule_design.run import formulation_table
    from robust_pi.validation.compare import schedule_spec

    if schedule is not None:
        return schedule_spec("scheduled", read_schedule(schedule, control_period=period), f"schedule file {schedule}")
    path = default_formulation_path().parent / SCHEDULED_FORMULATION
    form = load_formulation(path)
    return schedule_spec("scheduled", formulation_table(form, period),
                         f"node table of the shipped formulation {form.name} (frozen-point certificates: robust-pi tune)")


def _controllers(loaded, scenario_path: Path, gains, controller, say, problem, schedule=None):
    from robust_pi.validation.compare import pi_controller_spec, state_space_spec
    from robust_pi.export.gains_reader import read_gains

    period = float(loaded.firmware.control_period.value)
    specs = [pi_controller_spec("traditional", loaded.baseline.kp.value, loaded.baseline.ki.value,
                                f"the scenario's baseline ({loaded.name})")]
    unavailable = {}
    if controller is None:
        dk, reason = _designed_dk(loaded, scenario_path, period, say)
        if dk is None:
            unavailable["full-order-dk"] = reason
    else:
        from robust_pi.export.controller import read_controller

        A, B, C, D, dt = read_controller(controller)
        dk = state_space_spec("full-order-dk", A, B, C, D, dt=dt, period=period, source=f"controller file {controller}")
    if gains is not None:
        fixed = read_gains(gains, control_period=period)
        specs.append(pi_controller_spec("robust", fixed.kp, fixed.ki, f"gains file {gains}"))
    else:
        specs.append(_designed(problem, say))
    specs.append(_schedule_spec(loaded, schedule, period))
    return tuple(specs) + ((dk,) if dk is not None else ()), unavailable


def _designed_dk(loaded, scenario_path: Path, period: float, say):
    """(spec, None): the full-order D-K controller of ``robust-pi tune --formulation full-order-dk-v1.toml``
    (no certificate); (None, reason) when the design fails numerically (the comparison runs without it)."""
    from robust_pi.errors import NumericalFailure
    from robust_pi.fullorder.design import designed_controller
    from robust_pi.validation.compare import state_space_spec

    say("no --controller: the full-order D-K controller as robust-pi tune designs it ...")
    try:
        k = designed_controller(loaded, scenario_path, log=say)
    except NumericalFailure as exc:
        say(f"full-order D-K design failed: {exc}")
        return None, f"the full-order D-K design failed ({exc}); give one with --controller"
    # the source words do not say whether the cache was used: the files depend only on the design
    return state_space_spec("full-order-dk", k.A, k.B, k.C, k.D, dt=k.period, period=period,
                            source=f"full-order D-K design as robust-pi tune ({k.formulation}, seed {k.seed}, order "
                                   f"{k.order}, discrete at T = {k.period:g} s), not certified here"), None


def _designed(problem, say):
    """The robust PI of ``robust-pi tune``'s default design (no certificate)."""
    from robust_pi.tuning.pipeline import design_problem
    from robust_pi.validation.compare import pi_controller_spec

    say("no --gains: designing the robust PI as robust-pi tune does (identified plant + structured mu-synthesis) ...")
    form = problem.formulation
    _, d, _ = design_problem(problem, seed=form.solver.seed)
    return pi_controller_spec("robust", d.kp, d.ki,
                              f"D-K design as robust-pi tune ({form.name}, seed {form.solver.seed}), not certified here")


def _write(out: Path, result, document: dict) -> None:
    from robust_pi.validation.compare_figures import large_disturbance_figures
    from robust_pi.validation.compare_report import heading_png, report_markdown

    figures, words = large_disturbance_figures(result)
    files = OutputSet(out)
    files.add_json("metrics.json", document)
    files.add_text("report.md", report_markdown(result, document, words))
    files.add_bytes("plots/heading.png", heading_png(result))
    for name, data in figures.items():
        files.add_bytes(name, data)
    announce(out, files.names(), "compare")
    try:
        files.commit()
    except OSError as exc:
        raise BadInputError(f"cannot write the outputs ({exc.strerror}: {exc.filename})", source=str(out),
                            key="--out") from None
