"""``robust-pi certify SCENARIO --gains G [--out CERT]``: certify given gains (CONTRACT.md).

Builds the same uncertain discrete loop as ``tune`` (identified plant, formulation weights) for
the fixed Kp, Ki of a robust-pi/gains@1 file (e.g. hand-tuned ones), bounds μ on the design grid
and certifies the robust-performance level for every frequency. The certificate is written
whatever the verdict (it states the level β it proves; margin 1/β < 1 is "not robust"); exit 1
when the formulation's goal is not proven. If no level at all can be certified, nothing is
written and the exit code is 1 with the reason, or 3 when every level failed numerically (a
solver status other than optimal: that is no verdict on the gains).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from robust_pi.cli.options import FormulationOpt, QuietProgress
from robust_pi.errors import NumericalFailure
from robust_pi.io.atomic import OutputSet, dumps_json
from robust_pi.tuning.threads import single_threaded_blas


def register(app: typer.Typer) -> None:
    app.command("certify")(certify)


def certify(
    scenario: Annotated[Path, typer.Argument(help="Scenario TOML.")],
    gains: Annotated[Path, typer.Option(help="robust-pi/gains@1 JSON with fixed kp, ki.")],
    formulation: FormulationOpt = None,
    out: Annotated[Path, typer.Option(help="Certificate file to write.")] = Path("certificate.json"),
    seed: Annotated[Optional[int], typer.Option(help="Seed of the identification runs (default: the formulation's).")] = None,
    quiet: QuietProgress = False,
    json_out: Annotated[bool, typer.Option("--json", help="Machine-readable result on standard output.")] = False,
) -> None:
    """Certify robust performance of given heading-PI gains on the scenario."""
    single_threaded_blas()
    from robust_pi.certificate import certificate_to_json
    from robust_pi.export.gains import sha256_file
    from robust_pi.scenario import load_scenario
    from robust_pi.tuning.certify_gains import certify_gains
    from robust_pi.tuning.formulation import default_formulation_path, load_formulation
    from robust_pi.tuning.pipeline import build_problem, grid_mu
    from robust_pi.tuning.run import CACHE_WORDS
    from robust_pi.validation.gains_reader import read_gains

    sc = load_scenario(scenario)
    formulation_path = formulation or default_formulation_path()
    form = load_formulation(formulation_path)
    fixed = read_gains(gains, control_period=float(sc.firmware.control_period.value))
    say = (lambda text: None) if quiet else (lambda text: typer.echo(text, err=True))
    say("identifying the uncertain heading plant on the slip plant ...")
    problem = build_problem(sc, form, seed=form.solver.seed if seed is None else seed,
                            scenario_sha256=sha256_file(scenario))   # validated disk cache, as in tune
    say(f"identified plant: {CACHE_WORDS[problem.plant_cache]}")
    mu = float(grid_mu(problem, fixed.kp, fixed.ki).max()) if problem.stable(fixed.kp, fixed.ki) else float("inf")
    source = {"scenario": sc.name, "scenario_sha256": sha256_file(scenario), "gains": str(gains.name),
              "gains_sha256": sha256_file(gains), "formulation": form.name,
              "formulation_sha256": sha256_file(formulation_path)}
    outcome = certify_gains(problem, fixed.kp, fixed.ki, mu_grid=mu, source=source) if mu < float("inf") else None
    if outcome is not None and outcome.certificate is None:
        _refuse_solver_failures(outcome.tried)
    beta = None if outcome is None else outcome.beta
    summary = {"kp": fixed.kp, "ki": fixed.ki, "mu_grid": mu if mu < float("inf") else None, "mu_certified": beta,
               "goal": form.objective.goal, "goal_met": beta is not None and beta <= form.objective.goal,
               "nominally_stable": mu < float("inf")}
    if outcome is not None and outcome.certificate is not None:
        files = OutputSet(out.parent)
        files.add_json(out.name, certificate_to_json(outcome.certificate))
        files.commit()
    if json_out:
        typer.echo(dumps_json(summary), nl=False)
    say(f"grid mu upper bound {summary['mu_grid']}; certified level {beta}; goal {form.objective.goal}: "
        f"{'met' if summary['goal_met'] else 'NOT met'}")
    if not summary["goal_met"]:
        raise typer.Exit(1)


def _refuse_solver_failures(tried: tuple[tuple[float, str], ...]) -> None:
    """Exit 3 (nothing written) when every level tried ended in a numerical failure."""
    prefix = "numerical failure in "
    if tried and all(text.startswith(prefix) for _, text in tried):
        beta, text = tried[-1]
        raise NumericalFailure("certify (every level tried)",
                               f"{len(tried)} levels, the last ({beta:.6g}): {text[len(prefix):]}",
                               "check the solver installation or loosen solver.certificate_eps")
