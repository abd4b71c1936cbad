"""The w-plane of a discrete system: z = (α + s)/(α − s), α = 2/T (the inverse of Tustin's map).

The bilinear map sends the unit circle onto the imaginary axis, e^{jωT} ↦ jν with
ν = α tan(ωT/2), and the open unit disc onto the open left half plane, so stability, H∞ norms
and μ peaks of a discrete system are those of its w-plane image (Franklin, Powell & Workman,
*Digital Control of Dynamic Systems*, §6.3; Zhou, Doyle & Glover 1996, §21.1). Used by the
full-order D-K baseline (continuous H∞ synthesis for a discrete plant, mapped back by Tustin).
"""

from __future__ import annotations

import control
import numpy as np


def w_plane(sys: control.StateSpace, period: float) -> tuple[np.ndarray, ...]:
    """Continuous (Ac, Bc, Cc, Dc) with Gc(s) = Gd((α + s)/(α − s)), α = 2/T (A + I invertible)."""
    A, B, C, D = (np.asarray(x, dtype=float) for x in (sys.A, sys.B, sys.C, sys.D))
    a = 2.0 / period
    X = np.linalg.inv(A + np.eye(A.shape[0]))
    r = np.sqrt(2.0 * a)
    return a * X @ (A - np.eye(A.shape[0])), r * X @ B, r * C @ X, D - C @ X @ B


def w_frequency(omega: np.ndarray, period: float) -> np.ndarray:
    """ν = (2/T) tan(ωT/2): the w-plane frequency of the discrete frequency ω (rad/s)."""
    return (2.0 / period) * np.tan(0.5 * np.asarray(omega, dtype=float) * period)
