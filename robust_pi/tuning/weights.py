"""Frequency weights of a formulation: proper, stable continuous-time transfer functions.

A weight W(s) = num(s)/den(s) (coefficients highest power first) shapes what the closed loop
must achieve: |W_p(jω)·(P S)(jω)| ≤ 1 for the response of the heading to the slip disturbance,
|W_u(jω)·T(jω)| ≤ 1 for the control effort (Skogestad & Postlethwaite, *Multivariable Feedback
Control*, 2nd ed., §2.8 and §3.8: weighted sensitivity and mixed sensitivity). A weight must be
proper (deg num ≤ deg den) and stable (every pole in the open left half plane), otherwise the
weighted closed loop is not a stable system and no μ or H∞ statement about it means anything.

The heading loop runs at the control period T_c, so the weights are used in discrete time. They
are mapped by the bilinear (Tustin) transform s = (2/T_c)(z − 1)/(z + 1), which maps the open left
half plane onto the open unit disc (stability and properness are kept) and the jω axis onto the
unit circle (so the weight's peak value is kept, at a warped frequency).
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from robust_pi.errors import BadInputError
from robust_pi.io.fields import Where, keys, kind_of, numbers


@dataclass(frozen=True, kw_only=True)
class TransferWeight:
    """A proper, stable, continuous-time weight W(s) = num(s)/den(s)."""

    num: tuple[float, ...]
    den: tuple[float, ...]

    def tf(self) -> control.TransferFunction:
        """The weight as a python-control transfer function in s."""
        return control.tf(list(self.num), list(self.den))

    def ss(self) -> control.StateSpace:
        """A minimal state-space realisation of W(s)."""
        return control.ss(self.tf())

    def discrete(self, period: float) -> control.StateSpace:
        """W at sampling period ``period`` by the bilinear (Tustin) transform."""
        return control.c2d(self.ss(), period, method="tustin")

    def magnitude(self, omega: np.ndarray) -> np.ndarray:
        """|W(jω)| of the continuous weight."""
        s = 1j * np.asarray(omega, dtype=float)
        return np.abs(np.polyval(self.num, s) / np.polyval(self.den, s))


def parse_weight(value: object, *, source: str, key: str) -> TransferWeight:
    """Read ``{num = [...], den = [...]}`` and check it is a proper, stable weight."""
    where = Where(source=source, path=key)
    if not isinstance(value, dict):
        raise where.error(f"expected a table {{num = [...], den = [...]}}, got {kind_of(value)}")
    keys(value, ("num", "den"), ("num", "den"), where)
    num = _coefficients(value["num"], where.at("num"))
    den = _coefficients(value["den"], where.at("den"))
    if len(num) > len(den):
        raise BadInputError(
            f"non-proper weight: numerator degree {len(num) - 1} exceeds denominator degree {len(den) - 1}",
            source=source,
            key=key,
        )
    poles = np.roots(den)
    if poles.size and np.max(poles.real) >= 0.0:
        raise BadInputError(
            f"unstable weight: pole at {poles[np.argmax(poles.real)]:.6g}; every pole must have negative real part",
            source=source,
            key=f"{key}.den",
        )
    return TransferWeight(num=num, den=den)


def _coefficients(value: object, where: Where) -> tuple[float, ...]:
    """Polynomial coefficients, highest power first, leading zeros removed, not all zero."""
    if not isinstance(value, list) or not value:
        raise where.error("expected a non-empty list of numbers")
    coefficients = numbers(value, where)
    while coefficients and coefficients[0] == 0.0:
        coefficients.pop(0)
    if not coefficients:
        raise where.error("all coefficients are zero")
    return tuple(coefficients)
