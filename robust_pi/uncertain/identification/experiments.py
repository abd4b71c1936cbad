"""Yaw-rate step experiments on the nonlinear slip plant, for identifying the heading plant.

For each parameter set the engine is run twice with the heading PI off, cruising at ``cruise_vx``:
once with a yaw-rate-correction step of ``u_step`` rad/s at ``t_step`` (after the launch
transient), once without. Same seed, so gyro noise and bias are identical in both runs and cancel
in the difference; what is left is the response of the measured yaw to the step,
y_j = (psi_m,step - psi_m,ref)(t_step + j Tc) / u_step (rad per rad/s), i.e. the sampled step
response from u to y in the loop's own signals (docs/firmware.md §conventions). Encoder and PWM quantisation and the
slip nonlinearity remain in it, so the response depends on the step size: at the default 0.5 rad/s
(docs/math.md §reference-prototype) one encoder count per period is ~40 % of the wheel-speed change; at 0.25 rad/s the lag
range roughly doubles and more runs leave the first-order class (quantisation dominates), at
1 rad/s it narrows (measured on mecanum-heading-v1, 16 draws). The identified set is for
excitations of this size; smaller signals are a validation item (quantisation limit cycles).

The parameter sets (``ExperimentSet``, built by ``experiment_set``): the nominal set first, then
the box's extreme plants (``corners``: corners.py), then ``runs`` seeded uniform draws over every
range of the scenario (``robust_pi.scenario.sample``: mass, inertia, friction mu, motor R/Ke,
V_bat, gyro scale, ...), then all of these again with the front-left wheel on the scenario's
lowest patch friction (the low-mu patch level of its manoeuvres). Every set has a label
("nominal", "corner k+ tau+ delay-", "draw 3", with " on the low-mu patch" for the copies).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robust_pi.model.experiments import open_loop_yaw_experiment
from robust_pi.model.params import FloorMap, FloorPatch
from robust_pi.scenario import nominal_draw, sample
from robust_pi.scenario.mapping import engine_inputs
from robust_pi.scenario.sampling import ParameterDraw


@dataclass(frozen=True, kw_only=True)
class StepOptions:
    cruise_vx: float = 0.3      # m/s (the identification speed of docs/math.md §reference-prototype)
    u_step: float = 0.5         # rad/s (docs/math.md §reference-prototype)
    t_step: float = 0.7         # s, after the launch transient
    duration: float = 2.0       # s (1.3 s of response)


@dataclass(frozen=True, kw_only=True)
class StepData:
    """Unit-step responses y (runs, samples) of measured yaw at t = j Tc after the step."""

    Tc: float
    y: np.ndarray
    low_mu: np.ndarray          # (runs,) FL wheel on the low-mu patch
    conditions: tuple[dict, ...]
    patch_mu: float | None
    options: StepOptions
    labels: tuple[str, ...] = ()


def lowest_patch_mu(scenario) -> float | None:
    """The lowest friction of any patch in the scenario's manoeuvres (None: no patches)."""
    levels = [p.mu for m in scenario.manoeuvres for p in m.patches]
    return min(levels) if levels else None


def _concat(a: ParameterDraw, b: ParameterDraw) -> ParameterDraw:
    return ParameterDraw(n=a.n + b.n, values={k: np.concatenate([a.values[k], b.values[k]]) for k in a.values})


@dataclass(frozen=True, kw_only=True)
class ExperimentSet:
    """The parameter sets of one identification (module docstring), batched; ``labels[i]`` names run i."""

    draw: ParameterDraw
    low_mu: np.ndarray          # (n,) FL wheel on the low-mu patch
    patch_mu: float | None
    labels: tuple[str, ...]


LOW_MU_LABEL = " on the low-mu patch"


def experiment_set(scenario, *, runs: int, seed: int, corners: tuple = ()) -> ExperimentSet:
    """nominal, ``corners`` (corners.Corner), ``runs`` seeded draws; doubled onto the low-mu patch if any."""
    draw = nominal_draw(scenario)
    labels = ["nominal"]
    for corner in corners:
        draw = _concat(draw, corner.draw(scenario))
        labels.append(f"corner {corner.name}")
    if runs:
        draw = _concat(draw, sample(scenario, np.random.default_rng(seed), runs))
        labels += [f"draw {i}" for i in range(runs)]
    patch_mu = lowest_patch_mu(scenario)
    low_mu = np.zeros(draw.n, dtype=bool)
    if patch_mu is not None:
        draw = _concat(draw, draw)
        low_mu = np.r_[low_mu, np.ones_like(low_mu)]
        labels += [label + LOW_MU_LABEL for label in labels]
    return ExperimentSet(draw=draw, low_mu=low_mu, patch_mu=patch_mu, labels=tuple(labels))


def plain_set(draw: ParameterDraw, labels: tuple[str, ...]) -> ExperimentSet:
    """Parameter sets on the scenario's uniform floor only (no low-mu copies), e.g. for screening."""
    return ExperimentSet(draw=draw, low_mu=np.zeros(draw.n, dtype=bool), patch_mu=None, labels=tuple(labels))


def run_step_experiments(scenario, experiments: ExperimentSet, *, seed: int,
                         options: StepOptions = StepOptions()) -> StepData:
    """One batched engine call per branch (step / no step) over every set of ``experiments``."""
    draw, low_mu, patch_mu = experiments.draw, experiments.low_mu, experiments.patch_mu
    inputs = engine_inputs(scenario, kp=0.0, ki=0.0, heading_enabled=False, draw=draw)
    Tc = float(inputs.firmware.t_c)
    steps, k0 = int(round(options.duration / Tc)), int(round(options.t_step / Tc))
    floor = _floor(inputs.plant.mu_nominal, low_mu, patch_mu)
    u = np.zeros(steps)
    u[k0:] = options.u_step

    def measured(sequence):
        trajectory = open_loop_yaw_experiment(inputs.plant, inputs.firmware, inputs.sensors, floor,
                                              cruise_vx=options.cruise_vx, u_sequence=sequence,
                                              duration=options.duration, seed=seed, batch=draw.n)
        return trajectory.psi_measured

    y = (measured(u) - measured(np.zeros(steps)))[:, k0:] / options.u_step
    conditions = tuple(dict(draw.run(i), low_mu_patch=bool(low_mu[i])) for i in range(draw.n))
    return StepData(Tc=Tc, y=y, low_mu=low_mu, conditions=conditions, patch_mu=patch_mu, options=options,
                    labels=experiments.labels)


@dataclass(frozen=True, kw_only=True)
class SineOptions:
    cruise_vx: float = 0.3      # m/s
    amplitude: float = 0.5      # rad/s
    t_start: float = 0.7        # s, sine starts after the launch transient
    settle: float = 0.8         # s, transient allowed to die out before the window
    window: float = 1.0         # s; frequencies are multiples of 2 pi / window (no leakage)
    harmonics: tuple[int, ...] = (1, 2, 4, 8, 16, 32)  # w = 2 pi m / window: 6.3 ... 201 rad/s


@dataclass(frozen=True, kw_only=True)
class FrequencyData:
    """G[i, f]: measured-yaw frequency response of run i at omega[f] (rad/s), discrete at Tc."""

    Tc: float
    omega: np.ndarray
    G: np.ndarray
    conditions: tuple[dict, ...]


def _floor(mu_nominal, low_mu: np.ndarray, patch_mu: float | None) -> FloorMap:
    if patch_mu is None:
        return FloorMap()
    mu = np.broadcast_to(np.asarray(mu_nominal, dtype=float), low_mu.shape)
    return FloorMap(patches=(FloorPatch(x0=-1e9, x1=1e9, y0=-1e9, y1=1e9, wheels=(0,),
                                        mu=np.where(low_mu, patch_mu, mu)),))


def _repeat(draw: ParameterDraw, times: int) -> ParameterDraw:
    return ParameterDraw(n=draw.n * times, values={k: np.repeat(v, times) for k, v in draw.values.items()})


def run_sine_experiments(scenario, experiments: ExperimentSet, *, seed: int,
                         options: SineOptions = SineOptions()) -> FrequencyData:
    """Frequency response at w_m = 2 pi m/window from sinusoidal u (one batched engine call).

    u_k = A sin(w k Tc) from t_start; after ``settle`` seconds, over a window holding an integer
    number of periods, G(e^{jwTc}) = DFT(Delta y)/DFT(u)/(1 - e^{-jwTc}), Delta y the first
    difference dy_k = y_k - y_{k-1} of y = measured yaw - reference run's measured yaw (the difference
    removes the integrator's offset; the DFT over whole periods has no leakage). The backward
    difference matters: the forward one, y_{k+1} - y_k = z (1 - z^-1) Y, would add a spurious
    one-sample phase lead e^{jwTc} (+58 deg at 201 rad/s) to every measured response.
    """
    base, low_mu, patch_mu = experiments.draw, experiments.low_mu, experiments.patch_mu
    nf = len(options.harmonics)
    draw, low = _repeat(base, nf), np.repeat(low_mu, nf)
    inputs = engine_inputs(scenario, kp=0.0, ki=0.0, heading_enabled=False, draw=draw)
    Tc = float(inputs.firmware.t_c)
    duration = options.t_start + options.settle + options.window + Tc
    steps, k0 = int(round(duration / Tc)), int(round(options.t_start / Tc))
    n_win, k1 = int(round(options.window / Tc)), k0 + int(round(options.settle / Tc))
    omega = 2.0 * np.pi * np.asarray(options.harmonics, dtype=float) / (n_win * Tc)
    k = np.arange(steps)
    phase = np.outer(np.tile(omega, base.n), np.maximum(k - k0, 0) * Tc)
    u = np.where(k >= k0, options.amplitude * np.sin(phase), 0.0)
    floor = _floor(inputs.plant.mu_nominal, low, patch_mu)

    def measured(sequence):
        return open_loop_yaw_experiment(inputs.plant, inputs.firmware, inputs.sensors, floor,
                                        cruise_vx=options.cruise_vx, u_sequence=sequence, duration=duration,
                                        seed=seed, batch=draw.n).psi_measured

    # dy_k = y_k - y_{k-1} (the (1 - z^-1) difference, aligned with u_k; np.diff's entry k - 1)
    dy = np.diff(measured(u) - measured(np.zeros_like(u)), axis=1)[:, k1 - 1:k1 - 1 + n_win]
    uw = u[:, k1:k1 + n_win]
    w_rep = np.tile(omega, base.n)[:, None]
    kernel = np.exp(-1j * w_rep * np.arange(k1, k1 + n_win) * Tc)
    G = (np.sum(dy * kernel, axis=1) / np.sum(uw * kernel, axis=1)) / (1 - np.exp(-1j * w_rep[:, 0] * Tc))
    conditions = tuple(dict(base.run(i), low_mu_patch=bool(low_mu[i])) for i in range(base.n))
    return FrequencyData(Tc=Tc, omega=omega, G=G.reshape(base.n, nf), conditions=conditions)


def step_frequency_response(data: StepData, omega: np.ndarray) -> np.ndarray:
    """G(e^{jwTc}) (runs, len(omega)) from unit-step responses: G(z)(1 - z^-1) = sum_j d2_j z^-j.

    y is the response to a held unit step, so Y(z) = G(z)/(1 - z^-1) and the second difference
    d2 of y (y_{-1} = y_{-2} = 0) is the impulse response of G(z)(1 - z^-1), which decays (the
    plant has one integrator). Accurate at low frequencies, where the step has its energy.
    """
    y = np.concatenate([np.zeros((data.y.shape[0], 2)), data.y], axis=1)
    d2 = np.diff(y, n=2, axis=1)
    theta = np.asarray(omega, dtype=float) * data.Tc
    kernel = np.exp(-1j * np.outer(np.arange(d2.shape[1]), theta))
    return (d2 @ kernel) / (1.0 - np.exp(-1j * theta))
