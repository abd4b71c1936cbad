r"""Sensor models as the MCU sees them (docs/math.md §sensors), sampled at the control period.

* Encoder: counts = floor(theta * cpr / 2 pi) of the wheel angle theta; the firmware's speed
  estimate is the count difference over one period, (c_k - c_{k-1}) 2 pi / (cpr T_c), so one count
  is 2 pi / (cpr T_c) rad/s of speed quantisation (0.81 rad/s at 1560 cpr, 5 ms).
* Gyro (MPU6050 z axis): g_k = (1 + s_g) w_z(t_k) + b + sigma n_k with n_k ~ N(0, 1) i.i.d. and
  sigma = ND / sqrt(T_c), ND the noise density read as an angle-random-walk coefficient
  (the integrated yaw's variance grows as ND^2 t). One-sided-PSD readers would use
  ND / sqrt(2 T_c); ours is the larger, conservative one.
* Bias: b_k = b_0 + sum_{i<k} walk sqrt(T_c) m_i, m_i ~ N(0, 1) i.i.d. (a rate random walk, the
  optional b_g state of docs/math.md §slip-model; walk = 0 keeps the bias constant).
* Yaw (DMP-like): psi_int,k = psi_int,k-1 + g_k T_c; the firmware reads psi_int,{k-L}, L the
  latency in samples (0 before any sample exists).
"""

from __future__ import annotations

import numpy as np
from numba import njit

TWO_PI = 2.0 * np.pi


@njit(cache=True)
def encoder_count(theta, cpr):
    """Quadrature count of a wheel at angle theta (rad): floor(theta cpr / 2 pi)."""
    return np.floor(theta * cpr / TWO_PI)


@njit(cache=True)
def encoder_speed(count, count_prev, cpr, t_c):
    """Wheel speed estimate (rad/s) from two successive counts."""
    return (count - count_prev) * TWO_PI / (cpr * t_c)


@njit(cache=True)
def gyro_sample(wz, scale_error, bias, sigma, n):
    """One gyro reading (rad/s) given the true yaw rate and a standard normal draw n."""
    return (1.0 + scale_error) * wz + bias + sigma * n


def gyro_noise(seed: int, batch: int, steps: int) -> np.ndarray:
    """Standard normal draws (batch, steps, 2) from numpy's PCG64 with ``seed``: [..., 0] the
    white rate noise n_k, [..., 1] the bias-walk increments m_k (drawn after all of [..., 0])."""
    rng = np.random.default_rng(seed)
    white = rng.standard_normal((batch, steps))
    return np.stack([white, rng.standard_normal((batch, steps))], axis=-1)
