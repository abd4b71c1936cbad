r"""The effective loop-gain sector of each schedule node, measured on the nonlinear slip plant.

A node (|e_y| = b_i, |Δe_y| = c_j) with proportional gain Kp_ij asks, in an oscillation of the loop
error with amplitude b_i, for a yaw-rate correction of amplitude U_ij = Kp_ij b_i (rad/s). Two
nonlinearities of the model shrink the loop gain the node then sees (describing-function view,
first harmonic; Slotine & Li, *Applied Nonlinear Control*, 1991, ch. 5):

* the heading output clamp u_max (firmware): for U > u_max the ideal saturation's describing
  function N_sat(U) = (2/π) [asin r + r √(1 − r²)], r = u_max / U (N_sat = 1 for U ≤ u_max);
* the wheel loops' PWM saturation and the μ·N traction limit, measured: the first-harmonic gain
  g(U) = |Ω̂(ω_s)| / U of the yaw rate Ω to a correction U sin(ω_s t) (heading loop open,
  ``open_loop_yaw_experiment``, cruising) at min(U, u_max), relative to the small-signal gain
  g(U_0), U_0 = 0.05 rad/s, of the same plant.

The node's sector is [min, max] over the plants (the scenario's nominal and its heavy / slow-wheel
corner) of κ(U) = N_sat(U) g(min(U, u_max)) / g(U_0): the factor by which the small-signal loop
gain is multiplied at that node's amplitude. κ < 1 is the room the clamp and the traction limit
leave for a larger node gain at large errors; κ = 1 at b_i = 0 by definition. This is a measured
description of the model, not a bound over every plant of the scenario, and it is not part of any
certificate (the frozen-point certificates are about the small-signal identified set).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from robust_pi.model.experiments import open_loop_yaw_experiment
from robust_pi.scenario import nominal_draw
from robust_pi.scenario.mapping import engine_inputs
from robust_pi.validation.corner import HEAVY_SLOW_WHEEL

SMALL_SIGNAL = 0.05        #: U_0, rad/s
CRUISE_VX = 0.3            #: m/s while measuring (as the identification experiments)
SETTLE = 1.0               #: s discarded before the harmonic is read


@dataclass(frozen=True, kw_only=True)
class NodeSectors:
    """Per node (same shape as the table): the correction amplitude U (rad/s) and the sector [lo, hi]."""

    amplitude: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    frequency: float            #: ω_s, rad/s
    plants: tuple[str, ...]


def saturation_df(u: float, limit: float) -> float:
    """Describing function of the ideal saturation at ±limit for a sine of amplitude u >= 0."""
    if u <= limit:
        return 1.0
    r = limit / u
    return (2.0 / math.pi) * (math.asin(r) + r * math.sqrt(1.0 - r * r))


def harmonic_gain(trajectory_rate: np.ndarray, t: np.ndarray, omega: float, amplitude: float) -> float:
    """|first harmonic at ω| / amplitude over a whole number of periods after SETTLE."""
    period = 2.0 * math.pi / omega
    cycles = math.floor((t[-1] - SETTLE) / period)
    start = t[-1] - cycles * period
    m = t > start
    c = 2.0 * np.mean(trajectory_rate[m] * np.exp(-1j * omega * t[m]))
    return float(abs(c)) / amplitude


def path_gains(scenario, amplitudes: np.ndarray, omega: float, draw, *, seed: int = 0) -> np.ndarray:
    """g(U) for each amplitude (one engine batch), heading loop open (module docstring)."""
    inputs = engine_inputs(scenario, kp=1.0, ki=0.0, heading_enabled=False, draw=draw)
    period = float(scenario.firmware.control_period.value)
    duration = SETTLE + 8.0 * 2.0 * math.pi / omega
    t = np.arange(int(round(duration / period))) * period
    u = amplitudes[:, None] * np.sin(omega * t)[None, :]
    traj = open_loop_yaw_experiment(inputs.plant, inputs.firmware, inputs.sensors, inputs.floor, cruise_vx=CRUISE_VX,
                                    u_sequence=u, duration=t.size * period, seed=seed, batch=amplitudes.size)
    return np.array([harmonic_gain(traj.yaw_rate[n], traj.t, omega, a) for n, a in enumerate(amplitudes)])


def node_sectors(scenario, e_breakpoints, kp: np.ndarray, omega: float) -> NodeSectors:
    """The sector of every node of a table (module docstring)."""
    limit = float(scenario.firmware.heading_limit.value)
    amplitude = np.asarray(e_breakpoints, float)[:, None] * np.asarray(kp, float)
    asked = np.unique(np.minimum(amplitude[amplitude > 0], limit))
    probe = np.concatenate([[SMALL_SIGNAL], asked])
    kappa = []
    plants = {"nominal": nominal_draw(scenario), HEAVY_SLOW_WHEEL.name: HEAVY_SLOW_WHEEL.draw(scenario, 1)}
    for draw in plants.values():
        columns = {p: np.repeat(v, probe.size) for p, v in draw.values.items()}
        g = path_gains(scenario, probe, omega, type(draw)(n=probe.size, values=columns))
        ratio = dict(zip(asked, g[1:] / g[0]))
        kappa.append(np.vectorize(lambda a: 1.0 if a == 0 else saturation_df(a, limit) * ratio[min(a, limit)])(amplitude))
    stack = np.stack(kappa)
    return NodeSectors(amplitude=amplitude, lo=stack.min(axis=0), hi=stack.max(axis=0), frequency=float(omega),
                       plants=tuple(plants))
