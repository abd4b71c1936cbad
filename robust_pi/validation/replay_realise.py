"""Step 2 of robust_pi.validation.replay: a slip-plant parameter set that realises a target (k, τ).

``candidates`` seeded uniform draws of the lag-driving parameters (LAG_PATHS) over the scenario's
ranges, all else nominal, are identified by the same step experiment and fit as
robust_pi.uncertain.identification.identify (fit_run, 0.3 s window); k is then trimmed by the gyro scale error
(measured rate = (1 + e) × true rate, sensors.py, so k ∝ 1 + e, clipped to the scenario's range).
The chosen set is re-identified: the *achieved* (k, τ) are reported next to the targets.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

LAG_PATHS = ("robot.mass", "robot.inertia", "robot.wheel_inertia", "motor.resistance", "motor.back_emf",
             "motor.viscous_friction", "motor.efficiency", "motor.coulomb_torque", "motor.battery_voltage", "floor.mu")
GYRO_SCALE = "sensors.gyro_scale_error"
WINDOW = 0.3   # s, as identify_heading_ranges



@dataclass(frozen=True, kw_only=True)
class ParameterRealisation:
    target_k: float
    target_tau: float
    achieved_k: float
    achieved_tau: float
    achieved_delay: float
    residual: float               # relative RMS misfit of the first-order fit on the chosen set
    values: dict                  # scenario key path -> SI value (one run)
    changed: tuple[str, ...]      # paths whose value differs from the nominal


def with_values(scenario, n: int, columns: dict):
    from types import MappingProxyType

    from robust_pi.scenario import ParameterDraw, nominal_draw

    base = nominal_draw(scenario).values
    values = {p: np.array(columns[p], float) if p in columns else np.repeat(v, n) for p, v in base.items()}
    return ParameterDraw(n=n, values=MappingProxyType(values))


def step_fits(scenario, draw, *, seed: int):
    """identify.fit_run of each run's unit-step response (experiments.py's experiment, no patch)."""
    from robust_pi.model.experiments import open_loop_yaw_experiment
    from robust_pi.scenario.mapping import engine_inputs
    from robust_pi.uncertain.identification.experiments import StepOptions
    from robust_pi.uncertain.identification.identify import fit_run

    o = StepOptions()
    inputs = engine_inputs(scenario, kp=0.0, ki=0.0, heading_enabled=False, draw=draw)
    Tc = float(inputs.firmware.t_c)
    steps, k0 = int(round(o.duration / Tc)), int(round(o.t_step / Tc))
    u = np.where(np.arange(steps) >= k0, o.u_step, 0.0)

    def measured(seq):
        return open_loop_yaw_experiment(inputs.plant, inputs.firmware, inputs.sensors, inputs.floor,
                                        cruise_vx=o.cruise_vx, u_sequence=seq, duration=o.duration, seed=seed,
                                        batch=draw.n).psi_measured

    y = (measured(u) - measured(np.zeros(steps)))[:, k0:] / o.u_step
    return [fit_run(row, Tc, WINDOW) for row in y]


def realise(scenario, k: float, tau: float, *, seed: int, candidates: int = 31) -> ParameterRealisation:
    """Step 2 of the module docstring: a global round of ``candidates`` uniform draws (plus the
    nominal set), a local round of candidates // 2 draws within ±1/8 of each range around the best,
    the gyro-scale trim of k, and a re-identification of the chosen set."""
    ranges = scenario.parameters()
    rng = np.random.default_rng(seed)
    nominal = {p: float(q.nominal) for p, q in ranges.items()}
    lo, hi = ({p: float(getattr(ranges[p], side)) for p in LAG_PATHS} for side in ("lo", "hi"))
    cols = {p: np.r_[nominal[p], lo[p] + (hi[p] - lo[p]) * rng.random(candidates)] for p in LAG_PATHS}
    values, _ = _best(scenario, cols, k, tau, nominal, seed)
    local = {p: np.clip(values[p] + (hi[p] - lo[p]) * (rng.random(candidates // 2) - 0.5) / 4.0, lo[p], hi[p])
             for p in LAG_PATHS}
    cols = {p: np.r_[values[p], local[p]] for p in LAG_PATHS}
    values, scale = _best(scenario, cols, k, tau, nominal, seed)
    values[GYRO_SCALE] = scale
    check = step_fits(scenario, with_values(scenario, 1, {p: [v] for p, v in values.items()}), seed=seed)[0]
    changed = tuple(p for p in values if values[p] != nominal[p])
    return ParameterRealisation(target_k=k, target_tau=tau, achieved_k=check.k, achieved_tau=check.tau,
                                achieved_delay=check.delay, residual=check.residual, values=values, changed=changed)


def _best(scenario, cols: dict, k: float, tau: float, nominal: dict, seed: int) -> tuple[dict, float]:
    """The candidate (column index) closest to (k, τ) after the gyro-scale trim: cost
    ((k_i (1 + e_i)/(1 + e_0) − k)/k)² + (ln τ_i/τ)²; returns its values and trimmed e_i."""
    n = len(next(iter(cols.values())))
    fits = step_fits(scenario, with_values(scenario, n, cols), seed=seed)
    g, e0 = scenario.parameters()[GYRO_SCALE], nominal[GYRO_SCALE]
    scale = [float(np.clip((1.0 + e0) * k / f.k - 1.0, g.lo, g.hi)) for f in fits]
    cost = [((f.k * (1 + e) / (1 + e0) - k) / k) ** 2 + math.log(f.tau / tau) ** 2 for f, e in zip(fits, scale)]
    i = int(np.argmin(cost))
    return dict(nominal, **{p: float(cols[p][i]) for p in LAG_PATHS}), scale[i]
