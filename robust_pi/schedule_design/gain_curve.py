r"""The effective-gain factor κ(U) as a function of the correction amplitude U, measured on the slip plant.

A schedule cell with proportional gain Kp at |e_y| = b asks, in an error oscillation of amplitude b,
for a yaw-rate correction of amplitude U = Kp b. The heading output clamp, the wheels' PWM
saturation and the μ·N traction limit multiply the loop gain the cell then sees by

    κ(U) = N_sat(U; u_max) · g(min(U, u_max)) / g(U_0)

(describing-function view, first harmonic, Slotine & Li 1991 ch. 5; sector.py defines N_sat and
the measured path gain g). Here κ is tabulated once per plant on a log grid of U (one engine batch
per plant: ``sector.path_gains`` on the probe amplitudes up to u_max, the clamp's describing
function beyond), and the cell's uncertainty is the interval [κ_lo(U), κ_hi(U)], lo/hi over the
plants (the scenario's nominal and its heavy / slow-wheel corner). ``interpolants`` are cubic
B-splines of log κ in log U, so that the joint design (joint.py) can move U with Kp smoothly (a piecewise-
linear κ has kinks at the probes, where IPOPT stalls). At U ≤ U_0, κ = 1 by
definition. This is a measured description of the model at the probe frequency, not a bound over
every plant of the scenario.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from robust_pi.errors import NumericalFailure
from robust_pi.schedule_design.sector import SMALL_SIGNAL, path_gains, saturation_df
from robust_pi.scenario import nominal_draw
from robust_pi.validation.corner import HEAVY_SLOW_WHEEL

PROBES = 10          #: measured amplitudes between U_0 and u_max (log-spaced)
DECADES_BEYOND = 2.0  #: the table extends this many decades above u_max (clamp describing function only)


@dataclass(frozen=True, kw_only=True)
class GainCurve:
    """log κ_lo and log κ_hi on the grid log U (natural logs), ascending in U."""

    log_u: np.ndarray
    log_lo: np.ndarray
    log_hi: np.ndarray
    limit: float                  #: u_max, rad/s
    frequency: float              #: probe frequency ω_s, rad/s
    plants: tuple[str, ...]

    def interpolants(self):
        """CasADi cubic B-splines of log κ_lo and log κ_hi in log U (what the joint design differentiates)."""
        import casadi as ca

        return (ca.interpolant("log_kappa_lo", "bspline", [self.log_u], self.log_lo),
                ca.interpolant("log_kappa_hi", "bspline", [self.log_u], self.log_hi))

    def kappa(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(κ_lo, κ_hi) at amplitudes u by the same splines (u clipped to the table's range)."""
        x = np.clip(np.log(np.maximum(np.asarray(u, float), SMALL_SIGNAL)), self.log_u[0], self.log_u[-1])
        lo, hi = self.interpolants()
        shape = x.shape
        flat = x.ravel()
        return (np.exp(np.array([float(lo(v)) for v in flat])).reshape(shape),
                np.exp(np.array([float(hi(v)) for v in flat])).reshape(shape))


def amplitude_grid(limit: float) -> np.ndarray:
    """U_0, PROBES log-spaced amplitudes up to u_max, then beyond u_max (clamp only)."""
    inside = np.geomspace(SMALL_SIGNAL, limit, PROBES + 1)
    beyond = np.geomspace(limit, limit * 10.0 ** DECADES_BEYOND, 9)[1:]
    return np.concatenate([inside, beyond])


def curve_from_gains(u: np.ndarray, gains: list[np.ndarray], limit: float) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) of κ(U) over plants from each plant's path gains g on the probes u[u <= limit]
    (g[0] the small-signal gain at u[0] = U_0)."""
    inside = u <= limit
    kappas = []
    for g in gains:
        ratio = np.empty(u.size)
        ratio[inside] = g / g[0]
        ratio[~inside] = g[-1] / g[0]
        kappas.append(ratio * np.array([saturation_df(a, limit) for a in u]))
    stack = np.stack(kappas)
    stack[:, 0] = 1.0
    return stack.min(axis=0), stack.max(axis=0)


def measure_gain_curve(scenario, omega: float) -> GainCurve:
    """The scenario's κ curve at probe frequency ω (module docstring)."""
    limit = float(scenario.firmware.heading_limit.value)
    u = amplitude_grid(limit)
    probes = u[u <= limit]
    plants = {"nominal": nominal_draw(scenario), HEAVY_SLOW_WHEEL.name: HEAVY_SLOW_WHEEL.draw(scenario, 1)}
    gains = []
    for draw in plants.values():
        columns = {p: np.repeat(v, probes.size) for p, v in draw.values.items()}
        gains.append(path_gains(scenario, probes, omega, type(draw)(n=probes.size, values=columns)))
    lo, hi = curve_from_gains(u, gains, limit)
    if not (np.all(np.isfinite(lo)) and np.all(lo > 0)):
        raise NumericalFailure("effective-gain curve", "a measured path gain is zero or not finite")
    return GainCurve(log_u=np.log(u), log_lo=np.log(lo), log_hi=np.log(hi), limit=limit, frequency=float(omega),
                     plants=tuple(plants))


def describe(curve: GainCurve) -> dict:
    """Plain data for the report and the summary."""
    return {"frequency": curve.frequency, "limit": curve.limit, "plants": list(curve.plants),
            "amplitude": [float(math.exp(x)) for x in curve.log_u],
            "kappa_lo": np.exp(curve.log_lo).tolist(), "kappa_hi": np.exp(curve.log_hi).tolist()}
