"""``robust-pi certify SCENARIO --gains G [--out DIR]``: certify given gains (docs/cli.md §certify).

Builds the same uncertain discrete loop as ``tune`` (identified plant, formulation weights) for
the fixed Kp, Ki of a robust-pi/gains@1 file (e.g. hand-tuned ones), bounds μ on the design grid
and certifies the robust-performance level for every frequency. The performance level α (the loop's
weight is α·W_p) is the one recorded with the gains: ``tune`` writes it into the certificate that
gains.json names (system.source.performance_level); it is used when that certificate is about the
same gains, scenario and formulation, so that tune and certify judge the same loop. Otherwise the
formulation's own weight (α = 1) is used, and the output says which.

The certificate names what it proves (the gains, scenario, formulation, α, and the goal 1/goal as
claim.goal) and is written whatever the verdict (it states the level β it proves; margin 1/β < 1
is "not robust"); exit 1 when the formulation's goal is not proven.

Gains whose provenance names another scenario (``provenance.scenario_sha256``, or the name when
no sha256 is recorded, differs from the scenario file's) are refused with exit 2 naming both
files before any work (``robust_pi.io.belonging``), unless ``--allow-mismatch``: the certificate
then records the mismatch in ``system.source.note``. Gains without provenance are accepted.

If no level at all can be
certified, or the gains do not stabilise the nominal loop (reported as "nominally unstable" with
the closed-loop poles), nothing is written and the exit code is 1 with the reason, or 3 when every
level failed numerically (a solver status other than optimal: that is no verdict on the gains).

``--out`` names a folder, as on every verb (default ``robust-pi-certify``): the certificate is
``DIR/certificate.json``. Earlier versions took ``--out`` as the certificate file itself; a path
ending in ``.json`` that is not an existing folder is still taken that way, with a deprecation
note on standard error (not with ``--quiet``), so existing scripts keep working.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from robust_pi.cli.out_folder import announce, require_folder
from robust_pi.cli.options import FormulationOpt, QuietProgress, default_out
from robust_pi.io.atomic import OutputSet, dumps_json
from robust_pi.io.threads import single_threaded_blas


CERTIFICATE_NAME = "certificate.json"


def register(app: typer.Typer) -> None:
    app.command("certify")(certify)


def certify(
    scenario: Annotated[Path, typer.Argument(help="Scenario TOML.")],
    gains: Annotated[Path, typer.Option(help="robust-pi/gains@1 JSON with fixed kp, ki.")],
    formulation: FormulationOpt = None,
    out: Annotated[Path, typer.Option(
        metavar="DIR", help="Output folder: writes DIR/certificate.json. (Deprecated: a path ending in .json is "
                            "taken as the certificate file itself.)")] = default_out("certify"),
    seed: Annotated[Optional[int], typer.Option(help="Seed of the identification runs (default: the formulation's).")] = None,
    quiet: QuietProgress = False,
    json_out: Annotated[bool, typer.Option("--json", help="Machine-readable result on standard output.")] = False,
    allow_mismatch: Annotated[bool, typer.Option(
        "--allow-mismatch", help="Certify gains whose provenance names another scenario (recorded in "
                                 "the certificate's system.source.note).")] = False,
) -> None:
    """Certify robust performance of given heading-PI gains on the scenario."""
    single_threaded_blas()
    from robust_pi.certificate import certificate_to_json
    from robust_pi.certificate.model import FixedGains
    from robust_pi.certificate.solve.certificate import describe
    from robust_pi.cli.certify_level import recorded_level
    from robust_pi.io.digest import sha256_file
    from robust_pi.scenario import load_scenario
    from robust_pi.tuning.certify_gains import certify_gains, refuse_solver_failures
    from robust_pi.formulation import default_formulation_path, load_formulation
    from robust_pi.tuning.pipeline import build_problem, grid_mu, with_performance_level
    from robust_pi.tuning.nominal import nominal_poles
    from robust_pi.tuning.run import CACHE_WORDS
    from robust_pi.export.gains_reader import read_gains
    from robust_pi.io.belonging import ScenarioFile, refuse_unless, scenario_mismatch

    sc = load_scenario(scenario)
    mismatch = refuse_unless(scenario_mismatch(gains, ScenarioFile(path=scenario, name=sc.name, sha256=sc.sha256)),
                             allow_mismatch, source=gains, key="provenance")
    formulation_path = formulation or default_formulation_path()
    form = load_formulation(formulation_path)
    period = float(sc.firmware.control_period.value)
    fixed = read_gains(gains, control_period=period)
    say = (lambda text: None) if quiet else (lambda text: typer.echo(text, err=True))
    target, note = certificate_target(out)
    if note:
        say(note)
    else:
        require_folder(out)

    def tell(text: str) -> None:     # the verdict: printed even with --quiet
        typer.echo(text, err=True)

    hashes = {"scenario_sha256": sha256_file(scenario), "formulation_sha256": sha256_file(formulation_path)}
    level = recorded_level(gains, fixed.kp, fixed.ki, **hashes)
    say(level.words)
    say("identifying the uncertain heading plant on the slip plant ...")
    problem = build_problem(sc, form, seed=form.solver.seed if seed is None else seed,
                            scenario_sha256=hashes["scenario_sha256"])   # validated disk cache, as in tune
    say(f"identified plant: {CACHE_WORDS[problem.plant_cache]}")
    if level.value is not None and level.value != problem.level:
        problem = with_performance_level(problem, level.value)
    goal = form.objective.goal
    summary = {"kp": fixed.kp, "ki": fixed.ki, "performance_level": problem.level, "goal": goal}
    poles = nominal_poles(problem, fixed.kp, fixed.ki)
    if max(abs(poles)) >= 1.0:
        _unstable(summary, poles, period, json_out, tell)
    mu = float(grid_mu(problem, fixed.kp, fixed.ki).max()) if problem.stable(fixed.kp, fixed.ki) else float("inf")
    source = {"scenario": sc.name, "scenario_sha256": hashes["scenario_sha256"], "gains": str(gains.name),
              "gains_sha256": sha256_file(gains), "formulation": form.name,
              "formulation_sha256": hashes["formulation_sha256"], "performance_level": problem.level}
    if mismatch is not None:
        source["note"] = mismatch
        say(f"note: {mismatch}")
    outcome = certify_gains(problem, fixed.kp, fixed.ki, mu_grid=mu, source=source) if mu < float("inf") else None
    if outcome is not None and outcome.certificate is None:
        refuse_solver_failures(outcome.tried, "certify")
    beta = None if outcome is None else outcome.beta
    summary |= {"mu_grid": mu if mu < float("inf") else None, "mu_certified": beta,
                "goal_met": beta is not None and beta <= goal, "nominally_stable": True}
    if outcome is not None and outcome.certificate is not None:
        cert = describe(outcome.certificate, goal_beta=goal,
                        controller=FixedGains(kp=fixed.kp, ki=fixed.ki, control_period=period))
        files = OutputSet(target.parent)
        files.add_json(target.name, certificate_to_json(cert))
        if note is None:
            announce(out, files.names(), "certify")
        files.commit()
        say(f"wrote {target}")
    if json_out:
        typer.echo(dumps_json(summary), nl=False)
    if mu == float("inf"):
        tell(f"the gains are nominally stable but destabilise a corner of the identified uncertainty box "
             f"(largest closed-loop spectral radius {problem.stable.spectral_radius(fixed.kp, fixed.ki):.6g} >= 1): "
             f"not robustly stable, nothing certified; goal {goal}: NOT met")
    else:
        tell(f"grid mu upper bound {mu:.6g}; certified level {'none' if beta is None else f'{beta:.6g}'} "
             f"(performance level α = {problem.level:g}); goal {goal}: {'met' if summary['goal_met'] else 'NOT met'}")
    if not summary["goal_met"]:
        raise typer.Exit(1)


def certificate_target(out: Path) -> tuple[Path, str | None]:
    """Where ``--out`` puts the certificate, and a deprecation note when it is the old file form.

    ``--out DIR`` writes ``DIR/certificate.json``. A path ending in ``.json`` (any case) that is not
    an existing folder is the deprecated form: the certificate file itself."""
    if out.suffix.lower() == ".json" and not out.is_dir():
        return out, (f"note: --out {out} names the certificate file itself; this form is deprecated: --out names "
                     f"a folder on every verb (--out DIR writes DIR/{CERTIFICATE_NAME}). Writing {out}.")
    return out / CERTIFICATE_NAME, None


def _unstable(summary: dict, poles, period: float, json_out: bool, say) -> None:
    """Report nominally unstable gains (closed-loop poles outside the unit circle) and exit 1."""
    from robust_pi.tuning.nominal import sorted_poles, unstable_words

    ordered = sorted_poles(poles)
    summary |= {"nominally_stable": False, "mu_grid": None, "mu_certified": None, "goal_met": False,
                "closed_loop_poles": {"re": [float(p.real) for p in ordered],
                                      "im": [float(p.imag) for p in ordered]}}
    if json_out:
        typer.echo(dumps_json(summary), nl=False)
    say(unstable_words(poles, period))
    raise typer.Exit(1)
