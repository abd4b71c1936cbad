r"""Validation metrics of a heading manoeuvre (docs/scenarios.md §manoeuvres), per run.

With dev_k = psi_true(t_k) - psi_ref(t_k) (true heading minus setpoint, degrees; the *true*
heading, since gyro bias makes the measured one lie), on the control grid t_k = k T_c:

* ``peak_heading_deg`` = max_k |dev_k|;  ``final_heading_deg`` = dev at the last sample (signed);
* ``settling_time_s``: on the *loop error* e_k = psi_meas,k - psi_ref,k, the error the heading PI
  sees (latency-delayed gyro yaw minus setpoint; the gyro bias makes the true heading drift by
  design, so the true deviation of a biased run never settles). Band = max(2 % of max |e|,
  0.5 deg); t_s = the time of the first sample after the last one with |e| > band (0 if |e| never
  leaves the band). The run has *not settled* (``math.inf``; null in metrics.json, "not settled"
  in tables) when it stays inside the band for less than the last 10 % of the run
  (T - t_s < T / 10, T the duration): entering the band at the very end is no evidence;
* ``iae_deg_s`` = sum_k |dev_k| T_c (rectangle rule);
* ``lateral_drift_m``: the reference path p_ref = int R(psi_ref) [v_x,cmd, v_y,cmd] dt (same rule,
  periods before the last sample); e = p - p_ref at the last sample; the component of e across the reference's net displacement d
  (|d x e| / |d|), or |e| when |d| < 1 mm (in-place manoeuvres);
* ``saturated_steps``: samples where a speed PI or the heading PI clipped;
* ``unstable``: the run stopped on a non-finite state, or over the last 10 % of the samples
  max |dev| > max(10 deg, peak / 2) *and* that maximum is at least 0.98 times the maximum over
  the 10 % before (the deviation is large and not decreasing: divergence, a large limit cycle, or
  a loop that does not recover). A large deviation that is still decreasing is a slow recovery
  (e.g. a 90 deg turn of a PI with a long integral time Kp/Ki, whose output clamp makes the turn
  proceed with that time constant), not instability: its settling time says "not settled". This
  is a simulation verdict, not a proof of instability;
* ``oscillating``: the loop error is in sustained oscillation over the last part of the run (a
  limit cycle; rule and thresholds in ``robust_pi.model.oscillation``). A verdict of its own:
  a run can be oscillating and not unstable (a small limit cycle) or both.
"""

from __future__ import annotations

import math

import numpy as np

from robust_pi.model.oscillation import is_oscillating

BAND_FRACTION, BAND_FLOOR_DEG = 0.02, 0.5
TAIL_FRACTION, TAIL_FLOOR_DEG, RECOVERY_RATIO = 0.10, 10.0, 0.98


def settling_time(error_abs: np.ndarray, t: np.ndarray, t_c: float) -> float:
    """Settling time of one run's |loop error| (degrees), band and dwell of the module docstring;
    ``math.inf`` when not settled (a non-finite error never settles)."""
    if not np.all(np.isfinite(error_abs)):
        return math.inf
    band = max(BAND_FRACTION * float(np.max(error_abs)), BAND_FLOOR_DEG)
    outside = np.flatnonzero(error_abs > band)
    if outside.size == 0:
        return 0.0
    settled_at, duration = float(t[outside[-1]] + t_c), float(t[-1] + t_c)
    return settled_at if duration - settled_at >= TAIL_FRACTION * duration - 1e-9 * t_c else math.inf


def not_decaying(dev_abs: np.ndarray, peak: float) -> bool:
    """The divergence part of ``unstable`` (module docstring) on one run's |dev| (degrees)."""
    n = int(np.floor(TAIL_FRACTION * dev_abs.size))
    tail, before = dev_abs[dev_abs.size - n:], dev_abs[max(dev_abs.size - 2 * n, 0):dev_abs.size - n]
    if n == 0 or before.size == 0:
        return False
    tail_max = float(np.max(tail))
    return tail_max > max(TAIL_FLOOR_DEG, 0.5 * peak) and tail_max >= RECOVERY_RATIO * float(np.max(before))


def lateral_drift(traj, j: int, t_c: float) -> float:
    """Cross-track error (m) of run j at the end, against the commanded reference path."""
    ref = traj.heading_setpoint[:-1]  # positions are recorded at t_k: sum over periods i < k
    vx, vy = traj.command[:-1, 0], traj.command[:-1, 1]
    px = np.sum(vx * np.cos(ref) - vy * np.sin(ref)) * t_c
    py = np.sum(vx * np.sin(ref) + vy * np.cos(ref)) * t_c
    ex, ey = traj.X[j, -1] - px, traj.Y[j, -1] - py
    d = np.hypot(px, py)
    if d < 1e-3:
        return float(np.hypot(ex, ey))
    return float(abs(px * ey - py * ex) / d)


def run_metrics(traj, j: int, t_c: float) -> dict:
    """Metrics of run j of a Trajectory."""
    dev = np.degrees(traj.psi_true[j] - traj.heading_setpoint)
    loop_error = np.degrees(traj.psi_measured[j] - traj.heading_setpoint)
    finite = bool(np.all(np.isfinite(dev))) and traj.status[j] == 0
    dev_abs = np.abs(np.nan_to_num(dev, nan=np.inf))
    peak = float(np.max(dev_abs))
    diverged = not_decaying(dev_abs, peak)
    sat = traj.pwm_saturated[j] | traj.heading_saturated[j]
    return {"peak_heading_deg": peak, "final_heading_deg": float(dev[-1]),
            "settling_time_s": settling_time(np.abs(loop_error), traj.t, t_c),
            "iae_deg_s": float(np.sum(dev_abs) * t_c), "lateral_drift_m": lateral_drift(traj, j, t_c),
            "saturated_steps": int(np.sum(sat)), "unstable": (not finite) or diverged,
            "oscillating": is_oscillating(loop_error)}


def heading_metrics(traj, manoeuvre) -> list[dict]:
    """Per-run metrics of a Trajectory of ``manoeuvre`` (list in batch order)."""
    t_c = float(traj.t[1] - traj.t[0]) if traj.t.size > 1 else float(manoeuvre.duration)
    return [run_metrics(traj, j, t_c) for j in range(traj.batch)]
