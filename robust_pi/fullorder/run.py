"""One tune run of a ``controller.structure = "full-order"`` formulation, from loaded inputs to the
bytes of every output file (no I/O here; docs/cli.md §tune-full-order).

1. The uncertain plant and the generalised plant as for the PI (``pipeline.build_problem``).
2. The structured PI of the same formulation (``pipeline.design_problem``): the comparison, and
   with ``full_order.first_d = "tuned-pi"`` the loop of the first D step.
3. The full-order classical D-K (``robust_pi.fullorder.iteration.full_order_controller``), its
   continuous w-plane image (``fullorder.wplane``: the controller whose Tustin map is the discrete one);
   stored in the D-K cache (``fullorder.cache``), from which ``robust-pi compare`` reuses it.
4. μ of the three loops on the design grid, the same evaluation for each: per frequency the
   smaller of two mixed-μ upper bounds (real blocks real), the D-G LMI with 3 Dinkelbach passes of
   ``fullorder.verify`` and the batched D-G step the PI design uses (``mu.grid_dstep``); each is a
   valid upper bound, so their minimum is one. Upper bounds at the grid frequencies only.
5. The every-frequency certificate of the full-order closed loop (``certify_gains.certify_loop``,
   the PI's levels and cover); when none is found, the μ stays a grid bound and the goal is not met.
6. The nonlinear validation of the three controllers: the tune's short outcome (``validation.outcome``:
   draws and the heavy corner at two latencies) and every manoeuvre of the scenario on the draws
   (``robust_pi.validation.compare``); the same draws and gyro noise for each controller.
"""

from __future__ import annotations

from pathlib import Path

import control
import numpy as np

from robust_pi.errors import NumericalFailure
from robust_pi.io.atomic import dumps_json
from robust_pi.io.digest import sha256_bytes, sha256_file
from robust_pi.tuning.certify_gains import CertifyOutcome, certify_loop, refuse_solver_failures
from robust_pi.fullorder.outcome import FullOrderOutcome
from robust_pi.report.full_order import FULL, OUTCOME_NAMES, TRADITIONAL, TUNED  # noqa: F401 (names of the outcome)
from robust_pi.tuning.run import CERTIFICATE_NAME, VALIDATION_RUNS, TuneRun

CONTROLLER_NAME = "controller.json"
COMPARISON_NAME = "comparison.json"
#: Names a full-order tune run writes (the certificate only when one is found).
FULL_ORDER_NAMES = (CONTROLLER_NAME, COMPARISON_NAME, CERTIFICATE_NAME, "report.md", "plots/mu.png",
                    "plots/comparison.png")


def dk_options(formulation, pi: tuple[float, float], *, progress: bool):
    """DkOptions of the formulation's [solver] and [full_order] (docs/scenarios.md §formulation-full-order)."""
    from robust_pi.fullorder.iteration import DkOptions

    s, f = formulation.solver, formulation.full_order
    return DkOptions(iterations=s.dk_iterations, stall=s.tolerance, patience=f.patience, fit_order=f.fit_order,
                     reduce=f.reduce, initial_pi=pi if f.first_d == "tuned-pi" else None, progress=progress)


def continuous_image(A, B, C, D, period: float):
    """(Ac, Bc, Cc, Dc): the w-plane image, the continuous controller whose Tustin map at ``period`` is K(z)."""
    from robust_pi.fullorder.wplane import w_plane

    if np.any(np.abs(np.linalg.eigvals(A) + 1.0) < 1e-9) if np.size(A) else False:
        raise NumericalFailure("continuous image of the full-order controller", "K(z) has a pole at z = -1",
                               "set full_order.reduce = false or change the design grid")
    return w_plane(control.ss(A, B, C, D, period), period)


def grid_curves(problem, controllers: dict) -> dict[str, np.ndarray]:
    """Per-frequency mixed-μ upper bound of each named controller's loop (u = K e, K discrete) on the
    design grid: the smaller of ``fullorder.verify``'s D-G LMI bound and the batched D-G step's
    (module docstring, step 4); +inf where the loop is not stable."""
    from robust_pi.mu.grid_dstep import fast_dg_step
    from robust_pi.mu.grid_lmi import dg_step, level_lmi
    from robust_pi.tuning.genplant import lower_lft

    structure = problem.gp.blocks(performance=True)
    gp, lmi = problem.gp, level_lmi(structure)
    z = np.exp(1j * np.asarray(problem.omega) * gp.period)
    out = {}
    for name, K in controllers.items():
        cl = lower_lft(gp.system, K, n_meas=1, n_ctrl=1)
        if np.max(np.abs(np.linalg.eigvals(cl.A))) >= 1.0:
            out[name] = np.full(z.shape, np.inf)
            continue
        A, B, C, D = (np.asarray(x, dtype=float) for x in (cl.A, cl.B, cl.C, cl.D))
        Ms = np.stack([C @ np.linalg.solve(zk * np.eye(A.shape[0]) - A, B) + D for zk in z])
        out[name] = np.minimum(np.asarray(dg_step(Ms, lmi, passes=3).upper),
                               np.asarray(fast_dg_step(Ms, structure, None).upper))
    return out


def run_full_order_tune(scenario, formulation, *, scenario_path: Path, formulation_path: Path, seed: int, log=None,
                        plant=None, validation_runs: int = VALIDATION_RUNS) -> TuneRun:
    """The full-order design, its μ, its certificate when one is found, and its comparison (module docstring)."""
    from robust_pi.tuning.pipeline import build_problem

    say = log or (lambda text: None)
    say("identifying the uncertain heading plant on the slip plant ..." if plant is None else
        f"uncertain heading plant from the heading model {plant.path} (log {plant.log}) ...")
    scenario_sha256 = sha256_file(scenario_path)
    problem = build_problem(scenario, formulation, seed=seed, scenario_sha256=scenario_sha256, plant=plant)
    return run_on_problem(problem, scenario_sha256=scenario_sha256, formulation_path=formulation_path, seed=seed,
                          log=log, validation_runs=validation_runs)


def run_on_problem(problem, *, scenario_sha256: str, formulation_path: Path, seed: int, log=None,
                   validation_runs: int = VALIDATION_RUNS, certify: bool = True) -> TuneRun:
    """Steps 2-6 of the module docstring on an assembled ``pipeline.TuneProblem``. ``certify=False``
    skips step 5 (a quick design in a notebook or a test; `tune` always certifies): no certificate, the
    verdict says none was attempted, and μ is the grid bound only."""
    from robust_pi.export.controller import controller_document
    from robust_pi.fullorder.iteration import full_order_controller
    from robust_pi.report.full_order import plots, report_markdown
    from robust_pi.tuning.genplant import pi_controller
    from robust_pi.tuning.nominal import require_nominally_stable
    from robust_pi.tuning.pipeline import design_problem

    say = log or (lambda text: None)
    scenario, formulation = problem.scenario, problem.formulation
    from robust_pi.fullorder import cache

    key = cache.cache_key(problem, formulation_sha256=sha256_file(formulation_path), seed=seed)
    say("structured mu-synthesis of the PI it is compared with (D-K) ...")
    problem, d, _ = design_problem(problem, seed=seed)
    require_nominally_stable(problem, d.kp, d.ki, "the designed gains")
    say("full-order mu-synthesis (classical D-K: SB10FD K steps, fitted D scalings) ...")
    result, A, B, C, D = full_order_controller(problem, options=dk_options(formulation, (d.kp, d.ki),
                                                                             progress=log is not None))
    T = problem.gp.period
    continuous = continuous_image(A, B, C, D, T)
    say("mu of the three loops on the design grid ...")
    curves = grid_curves(problem, {FULL: control.ss(A, B, -C, -D, T), TUNED: pi_controller(d.kp, d.ki, T),
                                   TRADITIONAL: pi_controller(*problem.baseline, T)})
    source = {"scenario": scenario.name, "scenario_sha256": scenario_sha256,
              "formulation": formulation.name, "formulation_sha256": sha256_file(formulation_path),
              "performance_level": problem.level, "uncertain_plant": problem.loop.description,
              "identification_evidence": problem.loop.evidence}
    provenance = {"method": "full-order classical D-K (robust_pi.fullorder)", "scenario": scenario.name,
                  "scenario_sha256": scenario_sha256, "formulation": formulation.name,
                  "formulation_sha256": source["formulation_sha256"], "seed": int(seed), "note": result.note}
    controller = controller_document(A, B, C, D, dt=T, mu_peak=float(np.max(curves[FULL])), provenance=provenance,
                                     continuous=continuous)
    controller_bytes = dumps_json(controller).encode()
    cache.store(key, controller)       # for robust-pi compare (robust_pi.fullorder.cache)
    cert = (_certify(problem, (A, B, C, D), controller_bytes, float(np.max(curves[FULL])), source, say) if certify
            else CertifyOutcome(certificate=None, beta=None, tried=()))
    say(f"validating the three controllers on the nonlinear slip plant ({validation_runs} draws and the heavy "
        "corner; latency in its range and one sample beyond; every manoeuvre on the draws) ...")
    validation = _outcome(scenario, problem, (d.kp, d.ki), (A, B, C, D), runs=validation_runs, seed=seed)
    comparison, document = _compare(scenario, problem, (d.kp, d.ki), (A, B, C, D), runs=validation_runs, seed=seed)
    outcome = FullOrderOutcome(
        scenario=scenario.name, formulation=formulation.name, dk=result, order=int(np.shape(A)[0]), period=T,
        pi=(d.kp, d.ki), baseline=tuple(problem.baseline), mu_grid={k: float(np.max(v)) for k, v in curves.items()},
        beta=cert.beta, goal=formulation.objective.goal, tried=tuple(cert.tried), plant_cache=problem.plant_cache,
        certificate=CERTIFICATE_NAME if cert.certificate is not None else None, comparison=comparison,
        document=document, validation=validation, certification_attempted=certify)
    files = {CONTROLLER_NAME: controller_bytes, COMPARISON_NAME: dumps_json(document).encode(),
             "report.md": report_markdown(outcome).encode()}
    if cert.certificate is not None:
        from robust_pi.certificate import certificate_to_json
        from robust_pi.certificate.solve.certificate import describe

        files[CERTIFICATE_NAME] = dumps_json(certificate_to_json(describe(
            cert.certificate, goal_beta=formulation.objective.goal))).encode()
    files.update(plots(problem.omega, curves, comparison))
    return TuneRun(files=files, outcome=outcome)


def _certify(problem, K, controller_bytes: bytes, mu_grid: float, source: dict, say):
    """Step 5: the closed loop F_l(G, K) certified at the PI's levels; exit 3 when every level failed numerically."""
    from robust_pi.tuning.genplant import lower_lft

    A, B, C, D = K
    say("certifying the full-order loop for every frequency (GKYP cover, exact check) ...")
    cl = lower_lft(problem.gp.system, control.ss(A, B, -C, -D, problem.gp.period), n_meas=1, n_ctrl=1)
    note = (f"system.A..D is the closed loop F_l(G, K) with the full-order D-K controller K of {CONTROLLER_NAME} "
            f"(sha256 {sha256_bytes(controller_bytes)}), u = -value")
    cert = certify_loop(problem, *(np.asarray(x, dtype=float) for x in (cl.A, cl.B, cl.C, cl.D)),
                        mu_grid=mu_grid, source={**source, "note": note})
    if cert.certificate is None:
        refuse_solver_failures(cert.tried, "tune certification of the full-order loop")
    return cert


def _outcome(scenario, problem, pi, K, *, runs: int, seed: int):
    """The tune's short nonlinear outcome (validation.outcome) of the three controllers, tuned PI first."""
    from robust_pi.model.lti import LtiStage
    from robust_pi.validation.outcome import OutcomeOptions, run_outcome

    return run_outcome(scenario, {OUTCOME_NAMES[FULL]: LtiStage.from_matrices(*K), OUTCOME_NAMES[TUNED]: pi,
                                  OUTCOME_NAMES[TRADITIONAL]: tuple(problem.baseline)},
                       OutcomeOptions(runs=runs, seed=seed))


def _compare(scenario, problem, pi, K, *, runs: int, seed: int):
    """The three controllers on every manoeuvre (validation.compare), with their corner margins."""
    from robust_pi.validation.compare import (comparison_metrics, pi_controller_spec, run_comparison, spec_margins,
                                              state_space_spec)

    period = problem.gp.period
    specs = (pi_controller_spec(TRADITIONAL, *problem.baseline, f"the scenario's baseline ({scenario.name})"),
             pi_controller_spec(TUNED, *pi, "the structured PI of this formulation (D-K, as robust-pi tune)"),
             state_space_spec(FULL, *K, dt=period, period=period, source="the full-order D-K design of this run"))
    comparison = run_comparison(scenario, specs, {}, manoeuvres=tuple(scenario.manoeuvre_names), runs=runs, seed=seed)
    document = comparison_metrics(comparison)
    for spec in specs:
        document["controllers"][spec.name]["margins"] = spec_margins(problem.loop, spec)
    return comparison, document
