"""The rate-additive error measure of the discrete heading plant (discrete.py's module docstring).

With G_ref(z) = Tc z^-n/(z - 1) (the held-input integrator and the nominal delay), the model
G_a = k G_ref R_a and a true sampled response G_d, the uncertainty weight W_d must satisfy

    need(w) = ((1 + c) |G_d - G_a| + c |G_a|) / |G_ref|  <=  |W_d(e^{jwTc})|,

which covers G_d (1 + eps) = k G_ref (R_a + W_d Delta) for every class misfit |eps| <= c
(|G_d (1 + eps) - G_a| <= |G_d - G_a| + c |G_d| <= (1 + c)|G_d - G_a| + c |G_a|). In the numerators of
sampled_terms.py (G = q^{n+1} N/((1 - q)(1 - a q)), q = z^-1) this is
((1 + c)|q^{m-n} N_t - N_m| + c |N_m|) / (Tc |1 - a q|): the reference numerator Tc (1 - a q)
never vanishes on the unit circle, unlike N_m near Nyquist.
"""

from __future__ import annotations

import numpy as np


def reference_response(omega: np.ndarray, Tc: float, n: int) -> np.ndarray:
    """G_ref(e^{jwTc}) = Tc z^-n/(z - 1)."""
    z = np.exp(1j * np.asarray(omega, dtype=float) * Tc)
    return Tc * z ** (-n) / (z - 1.0)


def rate_need(true: np.ndarray, model: np.ndarray, reference: np.ndarray, creep: float) -> np.ndarray:
    """need(w) of the module docstring, elementwise (arrays broadcast)."""
    return ((1.0 + creep) * np.abs(true - model) + creep * np.abs(model)) / np.abs(reference)


def rate_bound_holds(pole, c_coeffs: tuple[float, float, float]) -> bool:
    """c(d) >= a(d) and c(d) <= 1 for every d in [-1, 1] (then |R_a| <= 1: discrete.py).

    a(d) = a0 + s d (pole.centre, pole.scale) and c(d) = c0 + c1 d + c2 d^2: both differences are
    quadratics in d, whose minimum on [-1, 1] is at an end or at the vertex.
    """
    c0, c1, c2 = c_coeffs
    a0, s = pole.centre, pole.scale
    return _min_on_unit_interval(c0 - a0, c1 - s, c2) >= 0.0 and _min_on_unit_interval(1.0 - c0, -c1, -c2) >= 0.0


def _min_on_unit_interval(p0: float, p1: float, p2: float) -> float:
    points = [-1.0, 1.0]
    if p2 > 0.0 and -1.0 < -p1 / (2.0 * p2) < 1.0:
        points.append(-p1 / (2.0 * p2))
    return min(p0 + p1 * d + p2 * d * d for d in points)
