r"""The complex block of a μ witness as a stable real-rational Δ_c(z), and the firmware stage F(z).

Interpolant. The witness gives one complex number δ* = Δ_c(e^{jθ}) at θ = ω* T ∈ (0, π). A stable
real-rational Δ_c with Δ_c(e^{jθ}) = δ* and ‖Δ_c‖∞ = |δ*| is a gain times a first-order all-pass,

    Δ_c(z) = σ |δ*| B_a(z),   B_a(z) = (1 − a z)/(z − a) = −a + (1 − a²)/(z − a),   |a| < 1, σ = ±1,

the discrete-time counterpart of the all-pass factors (s − α)/(s + α) in the necessity part of the
small-gain theorem (Zhou, Doyle & Glover 1996, Thm 9.1 and §11.3 for μ; Skogestad & Postlethwaite
2005, §8.5). |B_a(e^{jθ})| = 1 for real a (|1 − a z| = |z̄ − a| on |z| = 1), its pole a lies inside the
unit circle, and its phase −θ + 2 atan2(−a sin θ, 1 − a cos θ) sweeps (−π, 0) monotonically as a goes
from −1 to 1. So σ = +1 for arg δ* ∈ (−π, 0), σ = −1 otherwise (target phase arg δ* − π), and a
solves B_a(e^{jθ}) = e^{jψ} in closed form: a = (e^{jψ} z − 1)/(e^{jψ} − z) at z = e^{jθ}. A real δ*
is a constant Δ_c = δ*.

Stage. In the loop of robust_pi.tuning.loop / robust_pi.uncertain.plant.discrete (rate-additive form,
commit 61c5950) the plant is G = k G_ref (R_a + W_d Δ_c) with G_ref = T z⁻ⁿ/(z − 1) and
R_a(z) = ((1 − c) z + (c − a))/(z − a) at the real part's (a, c) (``curve(δ_a)``): the model
G_a = k G_ref R_a times F(z) = 1 + W_d(z) Δ_c(z) / R_a(z). All of it is SISO LTI, so F may act on
the yaw-rate correction u before the plant (robust_pi.model.lti, FirmwareParams.heading_filter).
1/R_a = (1/(1 − c)) (z − a)/(z − p), p = (a − c)/(1 − c), is stable: c ≥ a and 2c < 1 + a for the
exact ZOH ((1 − e^{−x})/(1 + e^{−x}) = tanh(x/2) < x/2), checked numerically for the interpolated c.
The replay verifies the whole chain: the LFT loop with (δ_k*, δ_a*) and this F, closed by the PI,
has a pole at e^{jω*T} (a structure mismatch shows as a distance far from rounding).
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass

import control
import numpy as np

from robust_pi.errors import BadInputError, NumericalFailure
from robust_pi.model.lti import LtiStage

REAL_TOL = 1e-12     # |Im δ*| / |δ*| below which δ* is taken as real (a constant Δ_c)
POLE_LIMIT = 1.0 - 1e-9


@dataclass(frozen=True, kw_only=True)
class AllPassInterpolant:
    """Δ_c(z) = gain · (1 − a z)/(z − a) (``pole`` = a), or the constant ``gain`` when ``pole`` is None."""

    gain: float          # σ |δ*|
    pole: float | None
    frequency: float     # ω* (rad/s)
    period: float
    target: complex      # δ*

    def stage(self) -> LtiStage:
        """State space x+ = a x + u, y = gain (1 − a²) x − gain a u (or the constant)."""
        if self.pole is None:
            return LtiStage(d=self.gain)
        a = self.pole
        return LtiStage.from_matrices([[a]], [1.0], [self.gain * (1.0 - a * a)], -self.gain * a)

    def response(self, omega) -> np.ndarray:
        return self.stage().response(omega, self.period)

    @property
    def hinf_norm(self) -> float:
        """‖Δ_c‖∞ = |gain| (B_a is all-pass)."""
        return abs(self.gain)


def all_pass_interpolant(delta: complex, omega: float, period: float) -> AllPassInterpolant:
    """The Δ_c of the module docstring for δ* at ω* (0 < ω* T < π; at ω* T ∈ {0, π} only a real δ*)."""
    theta = omega * period
    if not 0.0 <= theta <= math.pi * (1.0 + 1e-12):
        raise BadInputError(f"omega * T must lie in [0, pi], got {theta}", key="frequency")
    delta = complex(delta)
    r, phi = abs(delta), cmath.phase(delta)
    if r == 0.0 or abs(delta.imag) <= REAL_TOL * r:
        return AllPassInterpolant(gain=float(delta.real), pole=None, frequency=omega, period=period, target=delta)
    if min(theta, abs(math.pi - theta)) < 1e-9:
        raise BadInputError(f"a real-rational Delta_c is real at z = +-1, so the non-real witness {delta} at "
                            f"omega * T = {theta:.12g} has no interpolant", key="frequency")
    sigma, psi = (1.0, phi) if phi < 0.0 else (-1.0, phi - math.pi)
    z, e = cmath.exp(1j * theta), cmath.exp(1j * psi)
    a = (e * z - 1.0) / (e - z)
    if abs(a.imag) > 1e-9 * max(1.0, abs(a)) or not abs(a.real) < POLE_LIMIT:
        raise NumericalFailure("all-pass interpolation", f"pole {a} is not real inside the unit circle",
                               "the witness phase is too close to 0 or pi for a first-order all-pass")
    return AllPassInterpolant(gain=sigma * r, pole=float(a.real), frequency=omega, period=period, target=delta)


def inverse_rate_shape(a: float, c: float, period: float) -> control.StateSpace:
    """1/R_a(z) = (z − a)/((1 − c) z + (c − a)) as a one-state system (module docstring)."""
    if not (a <= c < 1.0):
        raise NumericalFailure("replay filter", f"need a <= c < 1 for R_a, got a = {a}, c = {c}",
                               "the pole curve of the discrete plant is outside the exact-ZOH region")
    p = (a - c) / (1.0 - c)
    if not abs(p) < 1.0:
        raise NumericalFailure("replay filter", f"1/R_a has its pole at {p}, not inside the unit circle",
                               "the sampling zero of R_a is on or outside the unit circle")
    return control.ss([[p]], [[1.0]], [[(p - a) / (1.0 - c)]], [[1.0 / (1.0 - c)]], period)


def witness_filter(weight, interpolant: AllPassInterpolant, rate: tuple[float, float]) -> LtiStage:
    """F(z) = 1 + W_d(z) Δ_c(z) / R_a(z) (module docstring); ``weight`` a DiscreteWeight at the same
    period, ``rate`` = (a, c) of the witness's real part."""
    d = interpolant.stage().packed()
    n = d.shape[0] - 1
    dc = control.ss(d[:n, :n], d[:n, n:], d[n:, :n], d[n:, n:], interpolant.period)
    f = 1.0 + weight.ss() * dc * inverse_rate_shape(*rate, interpolant.period)
    return LtiStage.from_statespace(f)


def perturbed_loop_poles(real_plant, filt: LtiStage, kp: float, ki: float, period: float) -> np.ndarray:
    """Eigenvalues of the loop P(z) F(z) closed by the firmware PI (u = −(Kp + Ki T/(1 − z⁻¹)) y)."""
    from robust_pi.tuning.genplant import pi_controller

    s = filt.packed()
    n = filt.order
    f = control.ss(s[:n, :n], s[:n, n:], s[n:, :n], s[n:, n:], period)
    loop = control.feedback(real_plant * f, pi_controller(kp, ki, period), sign=+1)
    return np.linalg.eigvals(np.asarray(loop.A, float))


def unit_circle_distance(poles: np.ndarray, omega: float, period: float) -> float:
    """min |p − e^{jωT}| over the poles: 0 when the loop has a pole on the unit circle at ω."""
    return float(np.min(np.abs(poles - np.exp(1j * omega * period))))


def tail_oscillation(t: np.ndarray, error_deg: np.ndarray, period: float, start: float) -> tuple[float, float]:
    """(RMS in deg, dominant frequency in rad/s) of the heading error for t ≥ ``start``, mean removed:
    the peak of the Hann-windowed periodogram (zero-padded to 8192 points; DC bin excluded). A
    sustained oscillation at the witness frequency ω* shows as a large RMS with its peak near ω*."""
    tail = np.asarray(error_deg, float)[np.asarray(t) >= start]
    tail = tail - tail.mean()
    n = max(8192, tail.size)
    spectrum = np.abs(np.fft.rfft(tail * np.hanning(tail.size), n))
    omega = 2.0 * math.pi * np.fft.rfftfreq(n, period)
    return float(tail.std()), float(omega[1 + int(np.argmax(spectrum[1:]))])
