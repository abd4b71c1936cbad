"""Tuning end to end: scenario + formulation → uncertain plant → synthesis → certificate.

Each step is a plain function of frozen values (docs/architecture.md §tune): ``build_problem`` identifies the
uncertain heading plant on the scenario's nonlinear slip plant (robust_pi.uncertain), discretises
it at the control period (exact ZOH, integer-sample delay, W_m proven to cover the rest) and
assembles the generalised plant with the formulation's weights; ``design`` runs the objective;
``certify`` proves the robust-performance bound of the discrete closed loop as the MCU runs it
for every frequency (robust_pi.certificate, KYP / GKYP cover, exact rational re-check).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from robust_pi.errors import BadInputError
from robust_pi.formulation.loader import Formulation
from robust_pi.tuning.freqdata import closed_loop_response, design_grid, frequency_data
from robust_pi.scenario.wheel_loops import require_stable_wheel_loops
from robust_pi.tuning.genplant import GeneralisedPlant, build_generalised_plant, closed_loop
from robust_pi.tuning.level import LEVEL_HEADROOM, LevelResult, maximise_level, scaled_weight
from robust_pi.tuning.loop import UncertainLoop, uncertain_loop
from robust_pi.tuning.multimodel import multimodel_hinf
from robust_pi.tuning.musyn import MusynOptions, MusynResult, structured_musyn
from robust_pi.tuning.stability import StabilityTest


@dataclass(frozen=True, kw_only=True)
class TuneProblem:
    scenario: object
    formulation: Formulation
    loop: UncertainLoop
    gp: GeneralisedPlant
    stable: StabilityTest
    omega: np.ndarray
    baseline: tuple[float, float]
    plant_cache: str | None = None   # robust_pi.uncertain.cache.CacheUse value, None = disk cache not used
    level: float = 1.0               # the performance weight in ``gp`` is level x the formulation's W_p


@dataclass(frozen=True, kw_only=True)
class Design:
    kp: float
    ki: float
    objective: str
    value: float                  # peak μ upper bound on the grid, or the verified multi-model H∞ norm
    musyn: MusynResult | None
    rs_pool: tuple = ()           # ((kp, ki), grid μ_RS) the design computed (robust-stability-max-kp), for the front


def check_grid_below_nyquist(formulation: Formulation, period: float) -> None:
    """The design grid of the discrete loop ends at or below the Nyquist frequency pi/T_c: above it
    the sampled loop's response repeats, so such a grid point is a typing error, not a design."""
    nyquist = np.pi / period
    if formulation.frequency.hi > nyquist * (1 + 1e-9):
        raise BadInputError(f"frequency.max = {formulation.frequency.hi:g} rad/s exceeds the Nyquist frequency pi/T = "
                            f"{nyquist:.6g} rad/s of the scenario's control period {period:g} s",
                            source=formulation.source, key="frequency.max")


def build_problem(scenario, formulation: Formulation, *, seed: int,
                  scenario_sha256: str | None = None, plant=None) -> TuneProblem:
    """Identify and assemble everything the design needs (see the module docstring).

    With ``scenario_sha256`` the identified plant comes from / goes to the persistent disk cache
    (robust_pi.uncertain.cache: validated on load, recomputed when anything mismatches). With
    ``plant`` (a robust_pi.uncertain.identification.heading_model.HeadingModel, identified from a robot's log)
    its ranges replace the identification on the slip plant (``plant_cache`` = "log").
    """
    check_grid_below_nyquist(formulation, float(scenario.firmware.control_period.value))
    require_stable_wheel_loops(scenario)
    runs, corners = formulation.identification.runs, formulation.identification.corners
    use = None
    if plant is not None:
        from robust_pi.uncertain.identification.heading_model import discrete_with_evidence

        disc, evidence = discrete_with_evidence(plant, scenario)
        use = "log"
    elif scenario_sha256 is None:
        from robust_pi.uncertain.identification.identify import identified_discrete

        disc, evidence = identified_discrete(scenario, runs=runs, seed=seed, corners=corners)
    else:
        from robust_pi.uncertain.cache import identified_discrete_plant

        disc, cache_use, evidence = identified_discrete_plant(scenario, scenario_sha256=scenario_sha256, runs=runs,
                                                              seed=seed, corners=corners)
        use = cache_use.value
    if formulation.identification.misfit != "rate-additive":
        from robust_pi.tuning.split_misfit import SplitMisfitPlant

        measured = None
        if plant is None:           # the class misfit calibrated so that the set holds every identified run
            measured = identified_responses(scenario, runs=runs, seed=seed, corners=corners)
        disc = SplitMisfitPlant.of(disc, rational=formulation.identification.pole_map == "rational",
                                   form=formulation.identification.misfit, measured=measured)
    elif formulation.identification.pole_map == "rational":
        from robust_pi.uncertain.plant.pole_map import FloorFreeHeadingPlant

        disc = FloorFreeHeadingPlant.of(disc)
    loop = uncertain_loop(disc, evidence=evidence)
    period = loop.period
    w = formulation.weights
    gp = build_generalised_plant(loop, w.performance, w.effort, w.uncertainty_scale)
    f = formulation.frequency
    return TuneProblem(scenario=scenario, formulation=formulation, loop=loop, gp=gp,
                       stable=StabilityTest.of(loop.corners + (loop.nominal,), period),
                       omega=design_grid(f.lo, f.hi, f.points, period),
                       baseline=(float(scenario.baseline.kp.value), float(scenario.baseline.ki.value)),
                       plant_cache=use)


def identified_responses(scenario, *, runs: int, seed: int, corners: bool):
    """(omega, G rows) of the identification's runs, outliers left out (the measured frequency responses the
    plant cache does not store; robust_pi.uncertain.identification.identify)."""
    from robust_pi.uncertain.identification.identify import identify_heading_ranges, inlier_rows

    ranges = identify_heading_ranges(scenario, runs=runs, seed=seed, corners=corners)
    return ranges.frequency.omega, ranges.frequency.G[inlier_rows(ranges)]


def design(problem: TuneProblem, *, seed: int, starts: list[tuple[float, float]] | None = None,
           beside=None) -> Design:
    """Run the formulation's objective from the baseline PI (or ``starts``) and seeded restarts (``beside``:
    a helper process for one of the D-K runs, tuning.musyn.musyn_on_grid; the same design either way)."""
    c, s = problem.formulation.controller, problem.formulation.solver
    if problem.formulation.objective.kind == "multi-model-hinf":
        mm = multimodel_hinf(problem, seed=seed)
        return Design(kp=mm.kp, ki=mm.ki, objective="multi-model-hinf", value=mm.gamma, musyn=None)
    options = MusynOptions(restarts=s.restarts, seed=seed, tolerance=s.tolerance, dk_iterations=s.dk_iterations)
    r = structured_musyn(problem.gp, problem.omega, c.kp_range, c.ki_range, starts=starts or [problem.baseline],
                         stable=problem.stable, options=options, beside=beside)
    return Design(kp=r.kp, ki=r.ki, objective="robust-performance-mu", value=r.mu_grid, musyn=r)


def with_performance_level(problem: TuneProblem, level: float) -> TuneProblem:
    """The same problem with level x W_p in the generalised plant (robust_pi.tuning.level)."""
    w = problem.formulation.weights
    gp = build_generalised_plant(problem.loop, scaled_weight(w.performance, level), w.effort, w.uncertainty_scale)
    return replace(problem, gp=gp, level=float(level))


def design_problem(problem: TuneProblem, *, seed: int, log=None,
                   beside=None) -> tuple[TuneProblem, Design, LevelResult | None]:
    """``design``, or for ``objective.performance = "maximise"`` the level search of level.py (``beside``:
    passed to ``design``).

    Returns the problem the design is about (with the chosen level's W_p), the design, and the
    level search (None for fixed weights).
    """
    o = problem.formulation.objective
    if o.kind == "robust-stability-max-kp":
        return _max_gain_problem(problem, log=log)
    if o.performance != "maximise":
        return problem, design(problem, seed=seed, beside=beside), None
    baseline = [problem.baseline]

    def design_at(level, starts):
        return design(with_performance_level(problem, level), seed=seed, starts=list(starts) + baseline,
                      beside=beside)

    result, d = maximise_level(design_at, lo=o.level_range[0], hi=o.level_range[1], steps=o.level_steps,
                               target=o.goal / LEVEL_HEADROOM, log=log)
    return with_performance_level(problem, result.level), d, result


def _max_gain_problem(problem: TuneProblem, *, log=None) -> tuple[TuneProblem, Design, LevelResult | None]:
    """``robust-stability-max-kp`` (robust_pi.tuning.migo): the gains, then W_p's level at those gains.

    With ``performance = "maximise"`` the level of W_p is the largest in ``level_range`` (bisection, the
    gains fixed) with a robust-performance grid peak <= goal / LEVEL_HEADROOM, so that the certificate
    (robust performance at that level, hence robust stability) is about these gains; with "fixed" the
    formulation's W_p is kept as written. The robust-performance μ also carries the effort channel
    W_u T, so at the lowest level it can exceed μ_RS by a few per cent (measured: 0.966 against 0.942
    at (22.6, 16.2)); if even the lowest level misses the target, that level is kept and the
    certificate is tried at it (certify_gains: the first certified level is reported as it is).
    """
    from robust_pi.tuning.migo import RS_HEADROOM, max_gain_design

    say = log or (lambda text: None)
    o = problem.formulation.objective
    m = max_gain_design(problem, bound=o.goal / RS_HEADROOM, kp_slack=o.kp_slack, points=o.search_points)
    say(f"  largest Kp with robust stability: Kp {m.kp:.4g}, Ki {m.ki:.4g}, grid mu {m.mu_rs:.4f} "
        f"(bound {m.bound:.4f}, {m.evaluated} pairs{'' if m.feasible else ', none met the bound'})")

    def design_at(level, starts=()):
        mu = float(np.max(grid_mu(with_performance_level(problem, level), m.kp, m.ki)))
        return Design(kp=m.kp, ki=m.ki, objective=o.kind, value=mu, musyn=None, rs_pool=m.pool)

    if o.performance != "maximise":
        return problem, design_at(problem.level), None
    result, d = maximise_level(design_at, lo=o.level_range[0], hi=o.level_range[1], steps=o.level_steps,
                               target=o.goal / LEVEL_HEADROOM, log=log)
    return with_performance_level(problem, result.level), d, result


def grid_mu(problem: TuneProblem, kp: float, ki: float, *, performance: bool = True,
            after=None, method: str = "fast") -> np.ndarray:
    """Upper bounds of μ on the design grid for given gains (a fresh D/G step).

    ``method="fast"`` (default): ``mu.grid_dstep.fast_dg_step`` (batched BFGS, no conic solver) from
    Osborne scalings, or from ``after`` (the scalings of an earlier D step on nearby matrices, e.g.
    ``MusynResult.first``), whichever proves the lower bound per frequency. ``method="lmi"``: the
    cvxpy/Clarabel LMI of ``mu.grid_lmi.dg_step`` with 3 Dinkelbach passes (``after``: the scalings of an earlier
    2-pass ``dg_step`` on the same matrices; then only the third pass is run, same numbers).
    Either way each bound is the generalised-eigenvalue check of the returned scalings.
    """
    from robust_pi.mu.grid_lmi import dg_step, level_lmi
    from robust_pi.mu.grid_dstep import fast_dg_step

    fd = frequency_data(problem.gp.system, problem.omega, problem.gp.period)
    Ms = closed_loop_response(fd, kp, ki)
    Ms = Ms if performance else problem.gp.uncertainty_part(Ms)
    structure = problem.gp.blocks(performance)
    if method == "fast":
        return fast_dg_step(Ms, structure, after if performance else None).upper
    lmi = level_lmi(structure)
    return dg_step(Ms, lmi, passes=3).upper if after is None else dg_step(Ms, lmi, after, passes=1).upper


def closed_loop_matrices(problem: TuneProblem, kp: float, ki: float, *, performance: bool = True):
    """(A, B, C, D) of the discrete closed loop M (inputs [w_Δ; d], outputs [z_Δ; z_p; z_u])."""
    M = closed_loop(problem.gp, kp, ki)
    A, B, C, D = (np.asarray(x, dtype=float) for x in (M.A, M.B, M.C, M.D))
    if not performance:
        rows, cols = problem.gp.delta_outputs, problem.gp.delta_inputs
        B, C, D = B[:, cols], C[rows, :], D[np.ix_(rows, cols)]
    return A, B, C, D
