r"""Sustained oscillation (a limit cycle) of the heading loop, read from one run's loop error.

The signal is the loop error the heading PI acts on, e_k = psi_meas,k - psi_ref,k (degrees,
``psi_meas`` the latency-delayed gyro yaw): the PI's integral action drives it to zero whatever
the gyro bias does to the true heading, so a well-damped loop leaves only sensor noise in it.

Rule, on the window W = the last ``WINDOW_FRACTION`` of the run's samples:

1. remove the least-squares straight line from e over W (a slow monotone convergence, e.g. the
   tail of a large turn, is not an oscillation): d_k;
2. count the alternations of d through a Schmitt trigger of half-width ``AMPLITUDE_FLOOR_DEG``:
   a count each time d reaches -A after last reaching +A, or +A after -A;
3. amplitudes a_1 = max |d| over the first half of W, a_2 over the second half.

The run oscillates when there are at least ``MIN_ALTERNATIONS`` alternations (two full cycles of
an amplitude above the floor), a_2 >= A (still above the floor at the end) and
a_2 >= ``DECAY_RATIO`` a_1 (it has not decayed).

Thresholds and why:

* ``WINDOW_FRACTION`` = 1/2: on the 2 s slip manoeuvres the window starts 0.25 s after the launch
  patch is left, and holds two cycles of a 2 Hz oscillation (the slowest seen on the slip plant:
  the scenario's SIMC PI at its heavy corner, about 2.3 Hz);
* ``AMPLITUDE_FLOOR_DEG`` A = 0.1 deg: above the sensor floor by an order of magnitude. The
  gyro's angle random walk over a 1 s window is ND sqrt(1 s) <= 0.01 deg at the largest noise
  density of the default scenario (0.010 deg/s/sqrt(Hz)); the encoder-count quantisation of
  the wheel loops leaves 0.005-0.04 deg in the loop error of well-damped PIs on the slip plant.
  A fifth of the settling band's 0.5 deg floor (robust_pi.model.metrics), so a cycle that keeps
  the loop out of that band is always seen;
* ``MIN_ALTERNATIONS`` = 4: two full periods; one or two sign changes are a transient's overshoot;
* ``DECAY_RATIO`` = 1/2: a linear mode of damping ratio zeta and frequency f decays by
  exp(-2 pi f zeta |W|/2) over half the window, so with |W| = 1 s the rule also flags modes with
  zeta < ln 2 / (pi f) (0.09 at 2.5 Hz, 0.02 at 10 Hz): so lightly damped that a little more gain
  or delay makes them sustained.

A simulation verdict about one run, not a proof: a limit cycle of a period longer than W/2 or an
amplitude under A is not seen.
"""

from __future__ import annotations

import numpy as np

WINDOW_FRACTION = 0.5
AMPLITUDE_FLOOR_DEG = 0.1
MIN_ALTERNATIONS = 4
DECAY_RATIO = 0.5


def detrended_window(error_deg: np.ndarray) -> np.ndarray:
    """d over the last WINDOW_FRACTION of the samples: e minus its least-squares line."""
    window = np.asarray(error_deg, dtype=float)[int(np.floor((1.0 - WINDOW_FRACTION) * len(error_deg))):]
    k = np.arange(window.size, dtype=float)
    if window.size < 2:
        return window - window.mean()
    slope, intercept = np.polyfit(k, window, 1)
    return window - (slope * k + intercept)


def alternations(d: np.ndarray, floor: float) -> int:
    """Schmitt-trigger alternations of d between >= +floor and <= -floor (step 2 of the rule)."""
    level = np.where(d >= floor, 1, np.where(d <= -floor, -1, 0))
    signs = level[level != 0]
    return int(np.count_nonzero(np.diff(signs))) if signs.size else 0


def is_oscillating(error_deg: np.ndarray) -> bool:
    """The rule of the module docstring on one run's loop error (degrees); False if not finite."""
    error_deg = np.asarray(error_deg, dtype=float)
    if error_deg.size < 8 or not np.all(np.isfinite(error_deg)):
        return False
    d = detrended_window(error_deg)
    half = d.size // 2
    a1, a2 = float(np.max(np.abs(d[:half]))), float(np.max(np.abs(d[half:])))
    return (alternations(d, AMPLITUDE_FLOOR_DEG) >= MIN_ALTERNATIONS and a2 >= AMPLITUDE_FLOOR_DEG
            and a2 >= DECAY_RATIO * a1)
