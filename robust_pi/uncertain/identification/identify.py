"""Identification of the heading plant k e^{-sT}/(s (tau s + 1)) on the nonlinear slip plant.

The runs (experiments.experiment_set): the nominal set, with ``corners`` the box's extreme plants
(corners.py: one-at-a-time screening on the nonlinear plant, then the 8 sign-pattern corners in
(k, tau, T)), the formulation's number of random draws, and all of them again with the front-left
wheel on the low-mu patch. Every fit is kept and reported (summary.identification_evidence).

Per run (experiments.py gives the sampled unit-step response y_j of measured yaw), the exact
sampled response of the model to a held unit step applied at t = 0 is

    y(t) = k f(t - T),   f(s) = s - tau (1 - e^{-s/tau}) for s > 0, 0 otherwise,

and (k, tau, T) minimise sum_j (r_j - r_j^model)^2 over the first ``window`` seconds, r the
first difference / Tc (the yaw-rate response, more sensitive to tau and T than the yaw itself).
k enters linearly and is eliminated (variable projection: k = <g, r>/<g, g>); (tau, T) by
scipy's bounded least squares from a few starts. ``residual`` = RMS(fit error)/RMS(r): the part
of the response the class leaves unexplained (encoder quantisation and the wheel-speed PI's slow
creep); it is reported. Runs with residual above ``RESIDUAL_LIMIT`` are *outliers*: the class does
not describe them (seen: a heavy robot with its front-left wheel on the low-mu patch, where the
wheel saturates at its mu N traction limit and the yaw-rate response depends on amplitude). They
are listed (``outliers``), as are runs whose frequency fit (below) misses by more than
``FREQUENCY_RESIDUAL_LIMIT``; they are excluded from the ranges and the calibration, and ``class_fits`` is
False; per docs/math.md §heading-plant the mu N limit is a validation item for the nonlinear simulation,
not linear uncertainty.

The ranges are the envelope (min, max) of the other runs' *frequency-domain* fits (``fit_frequency``):
starting from the step fit, (k, tau, T) minimise the relative complex error
sum_f |k G_model(w_f) - G_f|^2/|G_f|^2 over the run's measured response (the step's two low
frequencies and the sinusoidal experiments, 1.5 to 201 rad/s), G_model the exact sampled response
(sampled.py). Why: on slow wheel loops the 0.3 s step window is dominated by the speed PI's creep,
and the step fit puts tau at 66-86 ms while the same runs' sinusoidal responses from 6 to 201 rad/s
are 1.3-2.3x larger than that model (measured on mecanum-heading-v1, 2026-12-15): the step fit
overstated the lag where the heading loop crosses over. Whatever the fit, the calibration below
checks every inlier run's measured response against the final uncertain plant.

The weight's content (neglected lag tau_x and class misfit c, cover.py) is *calibrated* on the
same runs' frequency responses (sinusoidal experiments from 6.3 to 201 rad/s plus the step's
response at low frequency): among candidate (c, tau_x), ordered by the frequency where |W_m|
reaches 0.5 (highest first, i.e. least conservative; design.crossover), the first whose discrete
plant contains every run with headroom (membership.py: rho <= 1/headroom) is taken. Each candidate's W_m is
proven to cover its envelope (cover.py); that the envelope holds the nonlinear plant is the
calibration on these runs, re-checked on fresh runs in the tests -- evidence, not proof.
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass

import numpy as np

from robust_pi.errors import BadInputError, NumericalFailure
from robust_pi.io.fork_map import ordered_map
from robust_pi.uncertain.weighting.cover import CoverStatus, Envelope
from robust_pi.uncertain.weighting.design import best_continuous_fit, crossover, design_continuous_weight
from robust_pi.uncertain.identification.corners import Corner, Sensitivity, directional_corners, screening_draw, sensitivities
from robust_pi.uncertain.identification.experiments import (ExperimentSet, FrequencyData, SineOptions, StepData, StepOptions,
                                             experiment_set, plain_set, run_sine_experiments, run_step_experiments,
                                             step_frequency_response)
from robust_pi.uncertain.identification.fits import (FREQUENCY_RESIDUAL_LIMIT, RESIDUAL_LIMIT, RunFit, fit_frequency,  # noqa: F401
                                      NoYawResponse, fit_run, step_shape)  # (RunFit, limits re-exported)
from robust_pi.uncertain.plant.heading import UncertainHeadingPlant
from robust_pi.uncertain.identification.membership import membership_ratios
from robust_pi.uncertain.plant.parameters import UncertainParameter
from robust_pi.uncertain.plant.discrete import discretise
from robust_pi.uncertain.proofs.sampled_claim import with_sampled_claim
from robust_pi.uncertain.identification.traction import require_turned

#: rad/s, taken from the step responses (experiments.step_frequency_response): below the sine
#: experiments' lowest harmonic (2 pi / 1 s = 6.3 rad/s), where the step has its energy
LOW_FREQUENCIES = (1.5, 3.0)
#: candidate class misfits c of the weight (cover.py), relative: from none to half the response
#: (the largest frequency-fit residual of a kept run is FREQUENCY_RESIDUAL_LIMIT = 0.25)
CREEPS = (0.0, 0.05, 0.1, 0.15, 0.2, 0.3, 0.5)
#: candidate neglected lags tau_x of the weight, s: none to 30 ms, bracketing the contact-slip
#: pole the class neglects (up to about 8 ms at low mu) and the motor's electrical pole
LAGS = (0.0, 0.004, 0.008, 0.015, 0.03)


@dataclass(frozen=True, kw_only=True)
class IdentifiedRanges:
    """Envelope of the per-run fits; ``nominal`` is the fit of the nominal parameter set (run 0).

    Run i is ``data.labels[i]``: the nominal set, the box's corners (``corners``, from the
    one-at-a-time screening ``screening``: corners.py), the random draws, and their low-mu copies.
    """

    k: tuple[float, float]
    tau: tuple[float, float]
    delay: tuple[float, float]
    nominal: RunFit
    fits: tuple[RunFit, ...]          # frequency-domain fits (the ranges are their envelope)
    step_fits: tuple[RunFit, ...]     # step fits (their residual decides the outliers)
    residual_max: float               # of the step fits
    class_fits: bool
    outliers: tuple[int, ...]
    window: float
    data: StepData
    frequency: FrequencyData
    runs: int = 0                     # random draws (each also on the low-mu patch)
    seed: int = 0
    corners: tuple[Corner, ...] = ()
    screening: tuple[Sensitivity, ...] = ()
    residual_limit: float = 0.1


#: step-fit window, s: 7x the slowest t63 of fits.STARTS' prototype range (43 ms), so the fit sees the
#: whole rise, and short enough that the speed PI's slow creep does not dominate (identify.py)
WINDOW = 0.3


def measure_frequency_response(scenario, data: StepData, experiments: ExperimentSet, *, seed: int,
                               options: SineOptions = SineOptions()) -> FrequencyData:
    """Sinusoidal-experiment responses, with the step's low-frequency points prepended."""
    sine = run_sine_experiments(scenario, experiments, seed=seed, options=options)
    low = np.asarray(LOW_FREQUENCIES)
    G = np.concatenate([step_frequency_response(data, low), sine.G], axis=1)
    return FrequencyData(Tc=sine.Tc, omega=np.concatenate([low, sine.omega]), G=G, conditions=sine.conditions)


def identify_heading_ranges(scenario, *, runs: int, seed: int, corners: bool,
                            options: StepOptions = StepOptions()) -> IdentifiedRanges:
    """Fit nominal (+ the box's corners if ``corners``) + ``runs`` draws (+ low-mu copies): the envelope of k, tau, T.

    Deterministic in its arguments, so results are cached (the scenario is a frozen value).
    """
    return _identify(scenario, runs, seed, corners, options)


def step_fits(scenario, data: StepData) -> tuple[RunFit, ...]:
    """fit_run of every run of ``data``; a run in which the robot did not turn is bad input (traction.py).

    Checked before any further experiment, so such a scenario is refused without the sine runs.
    The runs' fits are independent, so they are made on the machine's cores (robust_pi.io.fork_map).
    """
    fits = list(ordered_map(_step_fit, [(y, data.Tc) for y in data.y]))
    require_turned(scenario, data.labels, data.conditions, fits)
    return tuple(fits)


def _step_fit(job) -> RunFit | None:
    """fit_run of one (response, Tc) over WINDOW; None when the robot did not turn."""
    y, Tc = job
    try:
        return fit_run(y, Tc, WINDOW)
    except NoYawResponse:
        return None


def _frequency_fit(job) -> RunFit:
    """fit_frequency of one (response, omega, Tc, step fit)."""
    return fit_frequency(*job)


def screen_corners(scenario, *, seed: int, options: StepOptions = StepOptions()):
    """(sensitivities, corners) of corners.py: one step experiment over the one-at-a-time screening set."""
    draw, labels, paths = screening_draw(scenario)
    if not paths:
        return (), ()
    data = run_step_experiments(scenario, plain_set(draw, labels), seed=seed, options=options)
    table = sensitivities(scenario, paths, step_fits(scenario, data))
    return table, directional_corners(table)


@dataclass(frozen=True, kw_only=True)
class PlantFits:
    """Step and frequency fits of every run of an ExperimentSet, and which the class does not describe."""

    data: StepData
    frequency: FrequencyData
    step_fits: tuple[RunFit, ...]
    fits: tuple[RunFit, ...]
    outliers: tuple[int, ...]


def fit_plants(scenario, experiments: ExperimentSet, *, seed: int, options: StepOptions = StepOptions()) -> PlantFits:
    """Step + sine experiments over ``experiments``, both fits per run, outliers by the two residual limits."""
    data = run_step_experiments(scenario, experiments, seed=seed, options=options)
    for array in (data.y, data.low_mu):
        array.setflags(write=False)
    steps = step_fits(scenario, data)
    frequency = measure_frequency_response(scenario, data, experiments, seed=seed)
    jobs = [(frequency.G[i], frequency.omega, data.Tc, f) for i, f in enumerate(steps)]
    fits = tuple(ordered_map(_frequency_fit, jobs))
    outliers = tuple(i for i, (f, st) in enumerate(zip(fits, steps))
                     if st.residual > RESIDUAL_LIMIT or f.residual > FREQUENCY_RESIDUAL_LIMIT)
    return PlantFits(data=data, frequency=frequency, step_fits=steps, fits=fits, outliers=outliers)


@functools.lru_cache(maxsize=8)
def _identify(scenario, runs: int, seed: int, with_corners: bool, options: StepOptions) -> IdentifiedRanges:
    table, corners = screen_corners(scenario, seed=seed, options=options) if with_corners else ((), ())
    measured = fit_plants(scenario, experiment_set(scenario, runs=runs, seed=seed, corners=corners), seed=seed,
                          options=options)
    steps, fits, outliers = measured.step_fits, measured.fits, measured.outliers
    if 0 in outliers:
        raise NumericalFailure("heading identification", f"the nominal run's residuals (step {steps[0].residual:.3f}, "
                               f"frequency {fits[0].residual:.3f}) exceed {RESIDUAL_LIMIT} / {FREQUENCY_RESIDUAL_LIMIT}",
                               "the first-order class does not fit this scenario")
    inliers = [f for i, f in enumerate(fits) if i not in outliers]

    def span(name):
        values = [getattr(f, name) for f in inliers]
        return float(min(values)), float(max(values))

    return IdentifiedRanges(k=span("k"), tau=span("tau"), delay=span("delay"), nominal=fits[0], fits=fits,
                            step_fits=steps, residual_max=max(f.residual for f in steps), class_fits=not outliers,
                            outliers=outliers, window=WINDOW, data=measured.data, frequency=measured.frequency,
                            runs=runs, seed=seed, corners=corners, screening=table, residual_limit=RESIDUAL_LIMIT)


def inlier_rows(ranges: IdentifiedRanges) -> np.ndarray:
    """Indices of the runs the class describes (all but the outliers)."""
    return np.array([i for i in range(len(ranges.fits)) if i not in ranges.outliers], dtype=int)


@dataclass(frozen=True, kw_only=True)
class Calibration:
    """The chosen plant, its discrete version at Tc and each inlier run's membership ratio rho."""

    plant: UncertainHeadingPlant
    discrete: object
    ratios: np.ndarray
    tried: int


def plant_with(ranges: IdentifiedRanges, creep: float, lag: float) -> UncertainHeadingPlant:
    """The uncertain plant of the identified ranges with a proven W_m for (c, tau_x)."""
    k = UncertainParameter(name="k", nominal=ranges.nominal.k, lo=ranges.k[0], hi=ranges.k[1], unit="1")
    tau = UncertainParameter(name="tau", nominal=ranges.nominal.tau, lo=ranges.tau[0], hi=ranges.tau[1], unit="s")
    envelope = Envelope(delay_deviation=ranges.delay[1], neglected_lag=lag, creep=creep)
    weight, proof = design_continuous_weight(envelope)
    return UncertainHeadingPlant(k=k, tau=tau, delay_lo=ranges.delay[0], delay_hi=ranges.delay[1],
                                 neglected_lag=lag, creep=creep, weight=weight, cover=proof)


def calibrate(ranges: IdentifiedRanges, *, headroom: float = 1.1) -> Calibration:
    """The least conservative (c, tau_x) whose discrete plant holds every run (module docstring)."""
    def score(candidate):
        envelope = Envelope(delay_deviation=ranges.delay[1], neglected_lag=candidate[1], creep=candidate[0])
        return crossover(best_continuous_fit(envelope).response, envelope.grid())

    candidates = sorted(((c, lag) for c in CREEPS for lag in LAGS), key=lambda cand: -score(cand))
    freq = ranges.frequency
    rows = inlier_rows(ranges)
    for tried, (creep, lag) in enumerate(candidates, start=1):
        plant = plant_with(ranges, creep, lag)
        discrete = discretise(plant, freq.Tc, prove_sampled=False)  # screening: the grid design only
        ratios = membership_ratios(discrete, freq.omega, freq.G[rows])
        if np.all(ratios <= 1.0 / headroom):
            discrete = with_sampled_proof(plant, discrete)  # the chosen one: sampled-data cover proven
            ratios = membership_ratios(discrete, freq.omega, freq.G[rows])
            return Calibration(plant=plant, discrete=discrete, ratios=ratios, tried=tried)
    raise NumericalFailure("uncertain plant calibration", "no candidate weight holds every identified run",
                           "the first-order class does not fit this scenario; a richer class is needed")


def with_sampled_proof(plant: UncertainHeadingPlant, screened):
    """``discretise(plant, Tc)`` (the sampled-data cover proven, sampled_claim.py) from its grid-only
    version ``screened = discretise(plant, Tc, prove_sampled=False)``, without designing W_d again.

    design.design_discrete_weight takes the first weight of its search that is proven on the envelope
    and covers the sampled grid, and with the proof on, the first such weight whose rigorous claim is
    not refuted. ``screened`` holds that first weight; when its claim is not refuted it is the answer
    with the claim added, and otherwise the search goes on in ``discretise``.
    """
    proof = with_sampled_claim(screened.cover, screened, screened.weight)
    if proof.sampled_data_status is CoverStatus.REFUTED:
        return discretise(plant, screened.Tc)
    return dataclasses.replace(screened, cover=proof)


def build_uncertain_plant(scenario, ranges: IdentifiedRanges, *, headroom: float = 1.1) -> UncertainHeadingPlant:
    """The uncertain heading plant of the identified ranges with a calibrated, proven W_m."""
    if abs(scenario.firmware.control_period.value - ranges.frequency.Tc) > 1e-12:
        raise BadInputError(f"ranges identified at Tc = {ranges.frequency.Tc} s, scenario has "
                            f"{scenario.firmware.control_period.value} s", key="firmware.control_period")
    return calibrate(ranges, headroom=headroom).plant


def identified_plant(scenario, *, runs: int, seed: int, corners: bool) -> UncertainHeadingPlant:
    """identify_heading_ranges + build_uncertain_plant in one call (the usual entry point).

    Cached per (scenario, runs, seed): the result is a frozen value and deterministic.
    """
    return _identified_plant(scenario, runs, seed, corners)


@functools.lru_cache(maxsize=8)
def _identified_plant(scenario, runs: int, seed: int, corners: bool) -> UncertainHeadingPlant:
    return build_uncertain_plant(scenario, identify_heading_ranges(scenario, runs=runs, seed=seed, corners=corners))


def identified_discrete(scenario, *, runs: int, seed: int, corners: bool) -> tuple[object, dict]:
    """(discrete plant at the scenario's control period, identification evidence): identify + calibrate.

    Cached per (scenario, runs, seed) like ``identified_plant``; the evidence is
    summary.identification_evidence of the ranges (plain data).
    """
    return _identified_discrete(scenario, runs, seed, corners)


@functools.lru_cache(maxsize=8)
def _identified_discrete(scenario, runs: int, seed: int, corners: bool):
    from robust_pi.uncertain.summary import identification_evidence

    ranges = identify_heading_ranges(scenario, runs=runs, seed=seed, corners=corners)
    build_uncertain_plant(scenario, ranges)         # the control-period check
    return calibrate(ranges).discrete, identification_evidence(ranges)
