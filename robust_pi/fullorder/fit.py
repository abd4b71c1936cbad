"""D step of the full-order D-K baseline, part 2: fit d(jν) by a stable, minimum-phase F(s).

Classical D-K (Doyle 1985; the μ-Analysis and Synthesis Toolbox's ``musynfit`` and MATLAB's
``fitmagfrd``, Balas, Doyle, Glover, Packard & Smith 1993) replaces the per-frequency scaling
d_k = d(jν_k) > 0 by a rational F(s) with |F(jν_k)| ≈ d_k, F and F⁻¹ stable, so that D(s) P D(s)⁻¹
is again a finite-dimensional plant. Only the magnitude matters (a phase of F cancels in
F z / F w for a scalar channel), so the fit is a **log-magnitude** least-squares problem:

    min  Σ_k w_k (ln|F(jν_k)| − ln d_k)²

over a parametrisation that is stable and minimum phase by construction (biproper, so F⁻¹ is
proper too):

    order 0:  F = e^g
    order 1:  F = e^g (s + e^a)/(s + e^b)
    order 2:  F = e^g (s² + 2ζ_z ω_z s + ω_z²)/(s² + 2ζ_p ω_p s + ω_p²),  ω = e^a, ζ = e^c

(a monic quadratic with positive coefficients is Hurwitz). Corner frequencies are kept inside the
data's range [ν_min, ν_max] and ζ ∈ [0.2, 5]: a pole or zero far below the data (the fit is free
there) would sit next to the imaginary axis and make the scaled plant's Riccati equations
ill-conditioned. Solved by ``scipy.optimize.least_squares``
from deterministic starts; the order is the lowest one whose weighted RMS log error is within
``tolerance`` (else the best of 0..max_order). The weights w_k are the caller's (the D step uses
μ_k/μ_peak: the fit matters where μ is near its peak, as in musynfit's sensitivity weighting).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import control
import numpy as np
from scipy.optimize import least_squares


@dataclass(frozen=True, kw_only=True)
class MagnitudeFit:
    gain: float
    num: tuple[float, ...]       # monic numerator coefficients, highest power first
    den: tuple[float, ...]       # monic denominator coefficients
    rms_error: float             # weighted RMS of ln|F(jν_k)| − ln d_k on the data
    max_error: float             # max_k |ln|F(jν_k)| − ln d_k| on the data (unweighted)

    @property
    def order(self) -> int:
        return len(self.den) - 1

    def response(self, nu: np.ndarray) -> np.ndarray:
        s = 1j * np.asarray(nu, dtype=float)
        return self.gain * np.polyval(self.num, s) / np.polyval(self.den, s)

    def system(self) -> control.StateSpace:
        """F(s) in state space (controllable form, then diagonally balanced)."""
        return _realise(self.gain, np.asarray(self.num), np.asarray(self.den))

    def inverse(self) -> control.StateSpace:
        """F(s)⁻¹ (stable because F is minimum phase)."""
        return _realise(1.0 / self.gain, np.asarray(self.den), np.asarray(self.num))


def fit_magnitude(nu: np.ndarray, d: np.ndarray, weights: np.ndarray | None = None, *,
                  max_order: int = 2, tolerance: float = 0.05) -> MagnitudeFit:
    """The lowest-order fit within ``tolerance`` (weighted RMS, natural log), else the best one."""
    nu, target = np.asarray(nu, dtype=float), np.log(np.asarray(d, dtype=float))
    w = np.ones_like(nu) if weights is None else np.asarray(weights, dtype=float)
    w = w / np.sum(w)
    fits = []
    for order in range(max_order + 1):
        fit = _fit_order(nu, target, w, order)
        fits.append(fit)
        if fit.rms_error <= tolerance:
            return fit
    return min(fits, key=lambda f: f.rms_error)


def _fit_order(nu, target, w, order) -> MagnitudeFit:
    lo, hi = np.log(nu.min()), np.log(nu.max())
    if order == 0:
        return _result(np.array([float(np.sum(w * target))]), nu, target, w, order)
    zl, zh = np.log(0.2), np.log(5.0)
    per = ([lo], [hi]) if order == 1 else ([lo, zl], [hi, zh])
    bounds = ([-60.0] + per[0] * 2, [60.0] + per[1] * 2)
    corners = np.linspace(lo, hi, 7)[1:-1]
    best = None
    for za, pb in itertools.permutations(corners, 2):
        x0 = [float(np.sum(w * target))] + ([za, pb] if order == 1 else [za, np.log(0.7), pb, np.log(0.7)])
        sol = least_squares(lambda x: np.sqrt(w) * (_logmag(x, nu, order) - target), x0, bounds=bounds,
                            xtol=1e-10, ftol=1e-12, max_nfev=400)
        if best is None or sol.cost < best.cost:
            best = sol
    return _result(best.x, nu, target, w, order)


def _polys(x, order):
    if order == 0:
        return np.array([1.0]), np.array([1.0])
    if order == 1:
        return np.array([1.0, np.exp(x[1])]), np.array([1.0, np.exp(x[2])])
    quad = lambda a, c: np.array([1.0, 2.0 * np.exp(c + a), np.exp(2.0 * a)])  # noqa: E731
    return quad(x[1], x[2]), quad(x[3], x[4])


def _logmag(x, nu, order):
    num, den = _polys(x, order)
    s = 1j * nu
    return x[0] + np.log(np.abs(np.polyval(num, s))) - np.log(np.abs(np.polyval(den, s)))


def _result(x, nu, target, w, order) -> MagnitudeFit:
    num, den = _polys(x, order)
    err = _logmag(x, nu, order) - target
    return MagnitudeFit(gain=float(np.exp(x[0])), num=tuple(map(float, num)), den=tuple(map(float, den)),
                        rms_error=float(np.sqrt(np.sum(w * err**2))), max_error=float(np.max(np.abs(err))))


def _realise(gain, num, den) -> control.StateSpace:
    n = den.size - 1
    if n == 0:
        return control.ss([], [], [], [[gain * num[0] / den[0]]])
    A = np.zeros((n, n))
    A[0, :] = -den[1:]
    A[1:, :-1] = np.eye(n - 1)
    B = np.zeros((n, 1))
    B[0, 0] = 1.0
    C = gain * (num[1:] - num[0] * den[1:])[None, :]
    D = np.array([[gain * num[0]]])
    from scipy.linalg import matrix_balance

    _, (scale, perm) = matrix_balance(A, permute=False, separate=True)
    T, Ti = np.diag(scale), np.diag(1.0 / scale)
    return control.ss(Ti @ A @ T, Ti @ B, C @ T, D)
