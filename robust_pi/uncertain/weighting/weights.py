"""First-order multiplicative-uncertainty weights W_m, continuous and discrete.

Continuous: W(s) = (b1 s + b0)/(a1 s + 1), b0 > 0, b1 >= 0, a1 > 0 (stable, minimum phase);
|W(jw)|^2 = (b1^2 w^2 + b0^2)/(a1^2 w^2 + 1) is rational in w^2, which is what the exact cover
proof in ``cover.py`` uses. DC gain b0, high-frequency gain b1/a1.

Discrete (sample time dt): W(z) = (n0 + n1 z^-1 + ...)/(1 + d1 z^-1 + ...), stable; on the unit
circle z = e^{j theta}, theta = w*dt in [0, pi].
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from robust_pi.errors import BadInputError


@dataclass(frozen=True, kw_only=True)
class ContinuousWeight:
    """W(s) = (b1 s + b0)/(a1 s + 1)."""

    b1: float
    b0: float
    a1: float

    def __post_init__(self) -> None:
        if not (self.b0 > 0.0 and self.b1 >= 0.0 and self.a1 > 0.0):
            raise BadInputError(f"need b0 > 0, b1 >= 0, a1 > 0, got {self}", key="weight")

    def response(self, omega) -> np.ndarray:
        """W(j omega) for an array of frequencies (rad/s)."""
        s = 1j * np.asarray(omega, dtype=float)
        return (self.b1 * s + self.b0) / (self.a1 * s + 1.0)

    def ss(self) -> control.StateSpace:
        """Minimal state-space realisation (one state)."""
        d = self.b1 / self.a1
        return control.ss([[-1.0 / self.a1]], [[1.0]], [[(self.b0 - d) / self.a1]], [[d]])

    def scaled(self, factor: float) -> "ContinuousWeight":
        """factor * W."""
        return ContinuousWeight(b1=factor * self.b1, b0=factor * self.b0, a1=self.a1)

    def tustin(self, dt: float) -> "DiscreteWeight":
        """Bilinear (Tustin) map s = (2/dt)(1 - z^-1)/(1 + z^-1): a discrete weight of the same shape."""
        c = 2.0 / dt
        den0, den1 = self.a1 * c + 1.0, -self.a1 * c + 1.0
        num0, num1 = self.b1 * c + self.b0, -self.b1 * c + self.b0
        return DiscreteWeight(num=(num0 / den0, num1 / den0), den=(den1 / den0,), dt=dt)


@dataclass(frozen=True, kw_only=True)
class DiscreteWeight:
    """W(z) = (n_0 + n_1 z^-1 + ... + n_m z^-m)/(1 + d_1 z^-1 + ... + d_m z^-m) at sample time dt."""

    num: tuple[float, ...]
    den: tuple[float, ...]
    dt: float

    def __post_init__(self) -> None:
        if len(self.num) != len(self.den) + 1 or not self.dt > 0.0:
            raise BadInputError(f"need len(num) == len(den) + 1 and dt > 0, got {self}", key="weight")
        if self.den and np.max(np.abs(np.roots([1.0, *self.den]))) >= 1.0:
            raise BadInputError(f"weight must be stable, got den {self.den}", key="weight")

    @property
    def order(self) -> int:
        return len(self.den)

    def response(self, omega) -> np.ndarray:
        """W(e^{j omega dt}) for an array of frequencies (rad/s)."""
        zinv = np.exp(-1j * np.asarray(omega, dtype=float) * self.dt)
        return np.polyval(self.num[::-1], zinv) / np.polyval((1.0, *self.den)[::-1], zinv)

    def ss(self) -> control.StateSpace:
        """A minimal realisation (order ``order``) at sample time dt."""
        if self.order == 0:
            return control.ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[self.num[0]]], self.dt)
        return control.ss(control.tf(list(self.num), [1.0, *self.den], self.dt))

    def scaled(self, factor: float) -> "DiscreteWeight":
        """factor * W."""
        return DiscreteWeight(num=tuple(factor * n for n in self.num), den=self.den, dt=self.dt)

    def times(self, other: "DiscreteWeight") -> "DiscreteWeight":
        """The product W * other (same dt)."""
        num = np.convolve(self.num, other.num)  # ascending powers of z^-1
        den = np.convolve((1.0, *self.den), (1.0, *other.den))
        return DiscreteWeight(num=tuple(float(v) for v in num), den=tuple(float(v) for v in den[1:]), dt=self.dt)


def nyquist_boost(q: float, dt: float) -> DiscreteWeight:
    """F(z) = (1 + q)/(1 + q z^-1), 0 <= q < 1: F(1) = 1, F(-1) = (1 + q)/(1 - q).

    Raises a weight near the Nyquist frequency, where the relative sampled-data error of the
    heading model is large (its numerator nearly vanishes at z = -1, see design.py).
    """
    return DiscreteWeight(num=(1.0 + q, 0.0), den=(q,), dt=dt)
