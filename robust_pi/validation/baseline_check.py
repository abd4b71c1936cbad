"""Re-identify the lag of a scenario's nominal heading model on robust-pi's own slip plant.

The baseline PI of a scenario is SIMC-tuned on P(s) = k e^{-s theta}/(s (tau s + 1))
(``robust_pi.scenario.baseline``). Its ``tau`` is the wheel loops' yaw-rate lag, read here as the
63 % rise time of the yaw-rate response to a step in the yaw-rate correction u, with the heading
PI off, gyro noise and bias off, while cruising forward at nominal parameters:

    t63 = min { t >= 0 : w_z(t) - w_z,ref(t) >= 0.632 * gain * u_step },

with w_z,ref the same run without the step (so the cruise transient cancels), linear
interpolation between control samples, and ``gain`` the mean of the last 20 samples / u_step.
For a first-order lag with no delay t63 equals tau exactly; the engine records at the control
instants, so t63 is resolved to well below one control period by the interpolation.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from robust_pi.model.experiments import open_loop_yaw_experiment
from robust_pi.scenario.mapping import engine_inputs

CRUISE_VX = 0.3        # m/s, as in the identification of docs/math.md §reference-prototype
U_STEP = 0.5           # rad/s
T_STEP, DURATION = 0.7, 1.5   # s: step after the launch transient has settled
TAIL = 20              # samples averaged for the final value


@dataclass(frozen=True, kw_only=True)
class LagEstimate:
    gain: float        # steady yaw rate / u_step (dimensionless)
    t63: float         # s


def identify_lag(scenario, *, seed: int = 0) -> LagEstimate:
    """t63 and gain of the yaw-rate step response at the scenario's nominal parameters."""
    inputs = engine_inputs(scenario, kp=0.0, ki=0.0, heading_enabled=False)
    sensors = replace(inputs.sensors, gyro_noise_density=0.0, gyro_bias=0.0)
    t_c = inputs.firmware.t_c
    steps, k0 = int(round(DURATION / t_c)), int(round(T_STEP / t_c))
    u = np.zeros(steps)
    u[k0:] = U_STEP

    def yaw_rate(sequence):
        trajectory = open_loop_yaw_experiment(inputs.plant, inputs.firmware, sensors, inputs.floor,
                                              cruise_vx=CRUISE_VX, u_sequence=sequence, duration=DURATION,
                                              seed=seed)
        return trajectory.t, trajectory.yaw_rate[0]

    t, stepped = yaw_rate(u)
    _, reference = yaw_rate(np.zeros(steps))
    response, t = (stepped - reference)[k0:], t[k0:] - t[k0]
    final = float(np.mean(response[-TAIL:]))
    return LagEstimate(gain=final / U_STEP, t63=_crossing(t, response, 0.632 * final))


def _crossing(t: np.ndarray, y: np.ndarray, level: float) -> float:
    i = int(np.argmax(y >= level))
    if i == 0:
        return float(t[0])
    return float(t[i - 1] + (level - y[i - 1]) / (y[i] - y[i - 1]) * (t[i] - t[i - 1]))
