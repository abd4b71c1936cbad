"""One tune run from loaded inputs to its typed outcome and the bytes of every output file (no I/O here).

``CACHE_WORDS`` (robust_pi.report.tune) is re-exported for the verbs that name the plant cache status."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from robust_pi.export.gains import gains_csv, gains_document
from robust_pi.io.digest import sha256_file
from robust_pi.io.atomic import dumps_json
from robust_pi.io.kernel_cache import first_run_note
from robust_pi.model.engine import precompile
from robust_pi.tuning.certify_gains import certify_gains, refuse_solver_failures
from robust_pi.tuning.front import front_pool, margin_front
from robust_pi.report.front import front_plot
from robust_pi.validation.outcome import OutcomeOptions, run_outcome
from robust_pi.tuning.margins import corner_margins
from robust_pi.tuning.nominal import require_nominally_stable
from robust_pi.tuning.outcome import TuneOutcome
from robust_pi.tuning.pipeline import build_problem, design_problem, grid_mu
from robust_pi.report.tune import CACHE_WORDS, report_markdown
from robust_pi.report.tune_plots import plots

CERTIFICATE_NAME = "certificate.json"
#: Parameter draws of the short nonlinear validation in every tune run (about 1.5 s per gain set on
#: the default scenario; benchmarks/README.md "outcome" measures with 16 and 100).
VALIDATION_RUNS = 16


@dataclass(frozen=True, kw_only=True)
class TuneRun:
    files: dict[str, bytes]
    outcome: TuneOutcome

    @property
    def summary(self) -> dict:
        return self.outcome.summary()

    @property
    def goal_met(self) -> bool:
        return self.outcome.goal_met


def run_tune(scenario, formulation, *, scenario_path: Path, formulation_path: Path, seed: int, log=None,
             plant=None) -> TuneRun:
    from robust_pi.certificate import certificate_to_json
    from robust_pi.certificate.model import FixedGains
    from robust_pi.certificate.solve.certificate import describe

    say = log or (lambda text: None)
    note = first_run_note()
    if note:
        say(note)
    if precompile.start(say):   # first run: the engine compiles beside the design (it is first needed by the validation)
        say("compiling the simulation kernels (numba, once) in a background process while the design runs ...")
    say("identifying the uncertain heading plant on the slip plant ..." if plant is None else
        f"uncertain heading plant from the heading model {plant.path} (log {plant.log}) ...")
    scenario_sha256 = sha256_file(scenario_path)
    problem = build_problem(scenario, formulation, seed=seed, scenario_sha256=scenario_sha256, plant=plant)
    say(f"identified plant: {CACHE_WORDS[problem.plant_cache]}")
    say("structured mu-synthesis (D-K) ...")
    problem, d, level = design_problem(problem, seed=seed, log=say)
    require_nominally_stable(problem, d.kp, d.ki, "the designed gains")   # exit 1 with the poles, nothing written
    mu_tuned = grid_mu(problem, d.kp, d.ki) if d.musyn is None else d.musyn.upper
    mu_grid = float(np.max(mu_tuned))
    reuse = d.musyn is not None and d.musyn.starts[0] == problem.baseline   # first D step was at the baseline
    mu_base = grid_mu(problem, *problem.baseline, after=d.musyn.first if reuse else None)
    source = {"scenario": scenario.name, "scenario_sha256": scenario_sha256,
              "formulation": formulation.name, "formulation_sha256": sha256_file(formulation_path),
              "performance_level": problem.level, "uncertain_plant": problem.loop.description,
              "identification_evidence": problem.loop.evidence}
    say("certifying every frequency (GKYP cover, exact check) ...")
    outcome = certify_gains(problem, d.kp, d.ki, mu_grid=mu_grid, source=source)
    if outcome.certificate is None:
        refuse_solver_failures(outcome.tried, "tune certification")
    # the steps without the slip plant come before its validation, so a first run's background compile of
    # the engine (robust_pi.model.engine.precompile) has them to overlap
    say("grid μ_RS of the launch-vs-margin front's max-Kp family; plots ...")
    pool = front_pool(problem, (d.kp, d.ki), design_pool=d.rs_pool)
    plot_files = plots(problem, d.kp, d.ki, problem.omega, mu_tuned, mu_base)
    say(f"validating on the nonlinear slip plant ({VALIDATION_RUNS} draws and the heavy corner; latency in its range and one sample beyond) ...")
    validation = run_outcome(scenario, {"robust (tuned)": (d.kp, d.ki), "traditional (scenario baseline)":
                                        tuple(problem.baseline)}, OutcomeOptions(runs=VALIDATION_RUNS, seed=seed))
    say(f"launch-vs-margin front on the slip plant (max-Kp family; {VALIDATION_RUNS} draws and the heavy corner) ...")
    front = margin_front(problem, (d.kp, d.ki), options=OutcomeOptions(runs=VALIDATION_RUNS, seed=seed), pool=pool,
                         validation=validation)
    gains = gains_document(kp=d.kp, ki=d.ki, period=problem.loop.period, mu_peak=mu_grid, certified_beta=outcome.beta,
                           scenario_name=scenario.name, scenario_path=str(scenario_path),
                           formulation_name=formulation.name, formulation_path=str(formulation_path), seed=seed,
                           certificate=CERTIFICATE_NAME if outcome.certificate is not None else None)
    result = TuneOutcome(
        scenario=scenario.name, formulation=formulation.name, kp=d.kp, ki=d.ki, baseline=problem.baseline,
        performance_level=problem.level, mu_grid=mu_grid, mu_baseline=float(np.max(mu_base)), beta=outcome.beta,
        goal=formulation.objective.goal, tried=tuple(outcome.tried),
        history=tuple(d.musyn.history if d.musyn else (d.value,)), plant_cache=problem.plant_cache, level=level,
        margins=tuple((name, corner_margins(problem.loop, *gains_)) for name, gains_ in
                      (("robust (tuned)", (d.kp, d.ki)), ("traditional (scenario baseline)", problem.baseline))),
        k_steps=tuple(d.musyn.k_steps) if d.musyn is not None else None,
        dk_runs=tuple(d.musyn.runs) if d.musyn is not None else None, cover=problem.loop.cover,
        certificate=CERTIFICATE_NAME if outcome.certificate is not None else None, validation=validation,
        front=front)
    files = {"gains.json": dumps_json(gains).encode(), "gains.csv": gains_csv(gains).encode(),
             "report.md": report_markdown(result).encode()}
    if outcome.certificate is not None:
        named = describe(outcome.certificate, goal_beta=formulation.objective.goal,
                         controller=FixedGains(kp=d.kp, ki=d.ki, control_period=problem.loop.period))
        files[CERTIFICATE_NAME] = dumps_json(certificate_to_json(named)).encode()
    files.update(plot_files)
    files.update(front_plot(front))
    return TuneRun(files=files, outcome=result)
