r"""Sensor models as the MCU sees them (docs/math.md §sensors), sampled at the control period.

* Encoder: counts = floor(theta * cpr / 2 pi) of the wheel angle theta; the firmware's speed
  estimate is the count difference over one period, (c_k - c_{k-1}) 2 pi / (cpr T_c), so one count
  is 2 pi / (cpr T_c) rad/s of speed quantisation (0.81 rad/s at 1560 cpr, 5 ms).
* Gyro low-pass (the MPU6050's DLPF, docs/math.md §sensors): the sensor reads w_f, the yaw rate
  through tau_f w_f' = w_z - w_f, tau_f = 1/(2 pi B) for the configured bandwidth B (a
  first-order low-pass: -3 dB at B, group delay tau_f at low frequency; the register map's larger
  delay figure is left to the yaw latency's range). Integrated with the plant: over each
  integrator step of length h, exactly for w_z linear between the step's end values
  (``dlpf_step``), so it is unconditionally stable and second-order accurate like the ROS2 step.
  No filter (B = inf, tau_f = 0): w_f = w_z.
* Gyro (MPU6050 z axis): g_k = (1 + s_g) w_f(t_k) + b + sigma n_k with n_k ~ N(0, 1) i.i.d. and
  sigma = ND / sqrt(T_c), ND the noise density read as an angle-random-walk coefficient
  (the integrated yaw's variance grows as ND^2 t). One-sided-PSD readers would use
  ND / sqrt(2 T_c); ours is the larger, conservative one.
* Bias: b_k = b_0 + sum_{i<k} walk sqrt(T_c) m_i, m_i ~ N(0, 1) i.i.d. (a rate random walk, the
  optional b_g state of docs/math.md §slip-model; walk = 0 keeps the bias constant).
* Yaw (DMP-like): psi_int,k = psi_int,k-1 + g_k T_c; the firmware reads psi_int at k - L, L the
  latency in samples (0 before any sample exists). A fractional L = n + f (0 <= f < 1) reads
  (1 - f) psi_int,{k-n} + f psi_int,{k-n-1}: linear interpolation, the two-tap fractional-delay
  filter (Laakso, Valimaki, Karjalainen & Laine, IEEE Signal Processing Magazine 13(1), 1996),
  whose delay is L samples at low frequency (its gain falls to |1 - 2 f| at Nyquist).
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
def dlpf_step(w_f, w0, w1, h, tau_f):
    """Filtered rate after one step of length h: exact for w_z linear from w0 to w1 (module docstring),

    w_f(h) = e^{-a} w_f(0) + (1 - e^{-a}) w0 + (w1 - w0) (1 - (1 - e^{-a})/a),   a = h/tau_f."""
    if tau_f <= 0.0:
        return w1
    a = h / tau_f
    one_minus = -np.expm1(-a)
    return (1.0 - one_minus) * w_f + one_minus * w0 + (w1 - w0) * (1.0 - one_minus / a)


@njit(cache=True)
def delayed_yaw(yaw_hist, k, lat):
    """The integrated yaw L = ``lat`` samples before step k (linear interpolation; 0 before the first)."""
    n = int(np.floor(lat))
    f = lat - n
    newer = yaw_hist[k - n] if k >= n else 0.0
    if f == 0.0:
        return newer
    older = yaw_hist[k - n - 1] if k >= n + 1 else 0.0
    return (1.0 - f) * newer + f * older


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
