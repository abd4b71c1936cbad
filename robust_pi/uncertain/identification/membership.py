"""Is a measured frequency response inside the uncertain plant's family?

For a run's measured response G(e^{jw Tc}) at frequencies w_f, the run is explained by the
discrete uncertain plant iff there are (delta_k, delta_a) in the box and a Delta_c with
|Delta_c(e^{jw Tc})| <= 1 such that G = k G_ref (R_a + W_d Delta_c) (the rate-additive form of
discrete.py, G_ref = Tc z^-n/(z - 1), G(k, a) = k G_ref R_a), i.e. iff

    rho = min over (k, a) in the box of max_f |G(w_f) - G(k, a)(w_f)| / (k |G_ref(w_f)| |W_d(w_f)|)  <=  1.

rho is computed over a grid of (k, a); a grid minimum is >= the true minimum, so rho <= 1 on the
grid is a sound conclusion (for the measured frequencies; up to the measurement's own error).
"""

from __future__ import annotations

import numpy as np

from robust_pi.uncertain.plant.rate_error import reference_response


def family_responses(plant, omega: np.ndarray, points: int = 81) -> np.ndarray:
    """G(1, a)(e^{jwTc}) (points, len(omega)) over the pole range (k = 1)."""
    Tc, n = plant.Tc, plant.delay_samples
    z = np.exp(1j * np.asarray(omega, dtype=float) * Tc)
    rows = []
    for da in np.linspace(-1.0, 1.0, points):
        a, c = plant.curve(float(da))
        rows.append(Tc * ((1.0 - c) * z + (c - a)) / ((z - 1.0) * (z - a)) * z ** (-n))
    return np.array(rows)


def membership_ratios(plant, omega: np.ndarray, G: np.ndarray, *, k_points: int = 41) -> np.ndarray:
    """rho for every run (rows of G, columns at omega); rho <= 1: the run is in the family."""
    scale = np.abs(plant.weight.response(omega)) * np.abs(reference_response(omega, plant.Tc, plant.delay_samples))
    base = family_responses(plant, omega)
    ks = np.linspace(plant.k.lo, plant.k.hi, k_points)
    model = ks[None, None, :, None] * base[None, :, None, :]
    ratio = np.abs(G[:, None, None, :] - model) / (ks[None, None, :, None] * scale)
    return ratio.max(axis=3).min(axis=(1, 2))
