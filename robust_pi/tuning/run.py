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
from robust_pi.model.engine.warmup import compile_engine
from robust_pi.io.fork_worker import ForkWorker
from robust_pi.tuning.certify_gains import refuse_solver_failures
from robust_pi.tuning.front import front_pool, margin_front
from robust_pi.report.front import front_plot
from robust_pi.validation.outcome import OutcomeOptions, named_outcome, outcome_of
from robust_pi.tuning.margins import corner_margins
from robust_pi.tuning.nominal import require_nominally_stable
from robust_pi.tuning.outcome import TuneOutcome
from robust_pi.tuning.pipeline import build_problem, design_problem, grid_mu
from robust_pi.report.tune import CACHE_WORDS, report_markdown
from robust_pi.report.tune_plots import PLOTS, plots
from robust_pi.tuning.run_jobs import certificate_file, warm_certificate

CERTIFICATE_NAME = "certificate.json"
#: Parameter draws of the short nonlinear validation in every tune run (about 1.5 s per gain set on
#: the default scenario; benchmarks/README.md "outcome" measures with 16 and 100).
VALIDATION_RUNS = 16
#: the validated gain sets' names in the report, in its order
TUNED, TRADITIONAL = "robust (tuned)", "traditional (scenario baseline)"
#: the tune plots the helper process draws after the certificate (the others are drawn here, after the
#: front: the split that evens out the two processes' work after the design on the default problem)
HELPER_PLOTS = ("plots/step.png", "plots/heading_step.png")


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
             plant=None, concurrent: bool = True) -> TuneRun:
    """The tune run: design, certificate, plots, validation and front, and every output file's bytes.

    ``concurrent``: the steps that do not depend on each other run on two processes
    (robust_pi.io.fork_worker, forked once the plant is built): the helper makes one of the D-K runs
    (tuning.musyn), validates the traditional PI and takes its corner margins while this process makes
    the other runs, then certifies the design and draws two of the tune plots (``HELPER_PLOTS``) while
    this process computes the front's μ_RS, validates the design, simulates the front and draws the
    other plots. Every step is the same function on the same inputs either way, so the files are the same
    bytes as with ``concurrent=False`` (every step here, in order)."""
    say = log or (lambda text: None)
    note = first_run_note()
    if note:
        say(note)
    compiling = precompile.start(say)
    if compiling:   # first run: the engine compiles beside the design (it is first needed by the validation)
        say("compiling the simulation kernels (numba, once) in a background process while the design runs ...")
    say("identifying the uncertain heading plant on the slip plant ..." if plant is None else
        f"uncertain heading plant from the heading model {plant.path} (log {plant.log}) ...")
    scenario_sha256 = sha256_file(scenario_path)
    problem = build_problem(scenario, formulation, seed=seed, scenario_sha256=scenario_sha256, plant=plant)
    say(f"identified plant: {CACHE_WORDS[problem.plant_cache]}")
    options = OutcomeOptions(runs=VALIDATION_RUNS, seed=seed)
    if concurrent and not compiling and precompile.engine_cached():
        compile_engine()   # the simulation kernel loaded once, here, for both processes (numba's cache)
    shared = {"problem": problem, "scenario": scenario, "loop": problem.loop, "options": options}   # options: not picklable
    with ForkWorker(shared, enabled=concurrent) as helper:
        helper.submit(warm_certificate)
        # a forked helper must not simulate while a first run's background compile fills numba's cache (its
        # precompile.wait cannot wait for a process it did not start, so it would compile the engine
        # itself): then the traditional PI is validated here, after the design
        beside = helper if not compiling else None
        baseline_outcome = beside and beside.submit(named_outcome, scenario, TRADITIONAL, tuple(problem.baseline),
                                                    options)
        baseline_margins = helper.submit(corner_margins, problem.loop, *problem.baseline)
        say("structured mu-synthesis (D-K) ...")
        problem, d, level = design_problem(problem, seed=seed, log=say, beside=helper)
        require_nominally_stable(problem, d.kp, d.ki, "the designed gains")   # exit 1 with the poles, nothing written
        mu_tuned = grid_mu(problem, d.kp, d.ki) if d.musyn is None else d.musyn.upper
        mu_grid = float(np.max(mu_tuned))
        source = {"scenario": scenario.name, "scenario_sha256": scenario_sha256,
                  "formulation": formulation.name, "formulation_sha256": sha256_file(formulation_path),
                  "performance_level": problem.level, "uncertain_plant": problem.loop.description,
                  "identification_evidence": problem.loop.evidence}
        say("certifying every frequency (GKYP cover, exact check) ...")
        certified = helper.submit(certificate_file, problem, d.kp, d.ki, mu_grid=mu_grid, source=source)
        reuse = d.musyn is not None and d.musyn.starts[0] == problem.baseline   # first D step was at the baseline
        mu_base = grid_mu(problem, *problem.baseline, after=d.musyn.first if reuse else None)
        plot_args = (problem, d.kp, d.ki, problem.omega, mu_tuned, mu_base)
        helper_plots = helper.submit(plots, *plot_args, only=HELPER_PLOTS)
        # the steps without the slip plant come before its validation, so a first run's background compile of
        # the engine (robust_pi.model.engine.precompile) has them to overlap
        say("grid μ_RS of the launch-vs-margin front's max-Kp family; plots ...")
        pool = front_pool(problem, (d.kp, d.ki), design_pool=d.rs_pool)
        say(f"validating on the nonlinear slip plant ({VALIDATION_RUNS} draws and the heavy corner; latency in its range and one sample beyond) ...")
        tuned_outcome = named_outcome(scenario, TUNED, (d.kp, d.ki), options)
        validation = outcome_of(scenario, (tuned_outcome, baseline_outcome.result() if baseline_outcome else
                                           named_outcome(scenario, TRADITIONAL, tuple(problem.baseline), options)),
                                options)
        say(f"launch-vs-margin front on the slip plant (max-Kp family; {VALIDATION_RUNS} draws and the heavy corner) ...")
        front = margin_front(problem, (d.kp, d.ki), options=options, pool=pool, validation=validation)
        margins = ((TUNED, corner_margins(problem.loop, d.kp, d.ki)), (TRADITIONAL, baseline_margins.result()))
        front_files = front_plot(front)
        own_plots = plots(*plot_args, only=tuple(path for _, path in PLOTS if path not in HELPER_PLOTS))
        certified, helper_plots = certified.result(), helper_plots.result()
    plot_files = {path: {**own_plots, **helper_plots}[path] for _, path in PLOTS}
    if certified.document is None:
        refuse_solver_failures(certified.tried, "tune certification")
    gains = gains_document(kp=d.kp, ki=d.ki, period=problem.loop.period, mu_peak=mu_grid, certified_beta=certified.beta,
                           scenario_name=scenario.name, scenario_path=str(scenario_path),
                           formulation_name=formulation.name, formulation_path=str(formulation_path), seed=seed,
                           certificate=CERTIFICATE_NAME if certified.document is not None else None)
    result = TuneOutcome(
        scenario=scenario.name, formulation=formulation.name, kp=d.kp, ki=d.ki, baseline=problem.baseline,
        performance_level=problem.level, mu_grid=mu_grid, mu_baseline=float(np.max(mu_base)), beta=certified.beta,
        goal=formulation.objective.goal, tried=certified.tried,
        history=tuple(d.musyn.history if d.musyn else (d.value,)), plant_cache=problem.plant_cache, level=level,
        margins=margins, k_steps=tuple(d.musyn.k_steps) if d.musyn is not None else None,
        dk_runs=tuple(d.musyn.runs) if d.musyn is not None else None, cover=problem.loop.cover,
        certificate=CERTIFICATE_NAME if certified.document is not None else None, validation=validation,
        front=front, cover_form=((problem.loop.description or {}).get("relative") or {}).get("form", "rate-additive"))
    files = {"gains.json": dumps_json(gains).encode(), "gains.csv": gains_csv(gains).encode(),
             "report.md": report_markdown(result).encode()}
    if certified.document is not None:
        files[CERTIFICATE_NAME] = certified.document
    files.update(plot_files)
    files.update(front_files)
    return TuneRun(files=files, outcome=result)
