"""Frequency responses with a bound on their error, for the sweep's bounds.

For P = zI - A (z = jw, or exp(jw dt)) and X the float64 solution of P X = B, the exact solution
X* satisfies ||X - X*||_2 <= ||P^{-1}||_2 ||B - P X||_2. The residual is computed in floating
point, with error at most gamma (||P||_F ||X||_F + ||B||_F), gamma = (n + 2) u (u = 2^-53,
Higham, "Accuracy and Stability of Numerical Algorithms", 2nd ed., sec. 3.5), and
||P^{-1}||_2 = 1 / sigma_min(P), where the computed sigma_min is within n u sigma_max(P) of the
exact one (backward-stable SVD, Weyl). The response M = C X + D then has

    ||M - M*||_2 <= ||C||_2 ||X - X*||_2 + gamma (||C||_F ||X||_F + ||D||_F) + u ||M||_F.

This is a rounding-error bound evaluated in floating point (not interval arithmetic). Where it
exceeds ``rtol`` ||M||_F, the response is re-evaluated in ball arithmetic (python-flint acb_mat,
precision doubled from 128 bits until the enclosure is tight): its midpoint, rounded to float64,
is used, and the enclosure radius plus the rounding is its error bound. Where even that fails
(M is numerically singular there), the error is infinite and no bound there is proven.
"""

from __future__ import annotations

import numpy as np

from robust_pi.mu.system import StateSpace

UNIT_ROUNDOFF = 2.0**-53


def response_with_error(system: StateSpace, omegas: np.ndarray, rtol: float = 1e-10) -> tuple[np.ndarray, np.ndarray]:
    """(M at each frequency, bound on ||M_computed - M_exact||_2 per frequency)."""
    omegas = np.asarray(omegas, dtype=float)
    m = system.response(omegas)
    if system.a.shape[0] == 0:
        return m, UNIT_ROUNDOFF * np.linalg.norm(m, axis=(1, 2))
    errors = float_error(system, omegas, m)
    size = np.linalg.norm(m, axis=(1, 2))
    loose = ~(errors <= rtol * np.maximum(size, 1e-300))
    for k in np.flatnonzero(loose):
        m[k], errors[k] = ball_response(system, float(omegas[k]), rtol)
    return m, errors


def float_error(system: StateSpace, omegas: np.ndarray, m: np.ndarray) -> np.ndarray:
    """The float64 rounding-error bound of the module docstring, per frequency."""
    n = system.a.shape[0]
    points = 1j * omegas if system.dt is None else np.exp(1j * omegas * system.dt)
    pencil = points[:, None, None] * np.eye(n) - system.a[None, :, :]
    b = np.broadcast_to(system.b.astype(complex), (len(omegas),) + system.b.shape)
    with np.errstate(all="ignore"):
        x = np.linalg.solve(pencil, b)
        residual = np.linalg.norm(b - pencil @ x, axis=(1, 2))
        gamma = (n + 2) * UNIT_ROUNDOFF
        x_norm = np.linalg.norm(x, axis=(1, 2))
        # z itself is rounded in discrete time: |dz| <= 2u |z| perturbs P by that much
        residual = residual + gamma * (np.linalg.norm(pencil, axis=(1, 2)) * x_norm + np.linalg.norm(system.b)) \
            + 2.0 * UNIT_ROUNDOFF * np.abs(points) * x_norm
        sigma = np.linalg.svd(pencil, compute_uv=False)
        sigma_min = sigma[:, -1] - n * UNIT_ROUNDOFF * sigma[:, 0]
        x_error = np.where(sigma_min > 0, residual / np.where(sigma_min > 0, sigma_min, 1.0), np.inf)
        error = np.linalg.norm(system.c, 2) * x_error + gamma * (np.linalg.norm(system.c) * x_norm +
                                                                 np.linalg.norm(system.d)) \
            + UNIT_ROUNDOFF * np.linalg.norm(m, axis=(1, 2))
    return np.where(np.isfinite(error), error, np.inf)


def ball_response(system: StateSpace, omega: float, rtol: float, max_bits: int = 1024) -> tuple[np.ndarray, float]:
    """M at one frequency from an acb_mat enclosure (module docstring): (midpoint, error bound)."""
    import flint

    n, (p, q) = system.a.shape[0], system.d.shape
    old = flint.ctx.prec
    bits = 128
    try:
        while True:
            flint.ctx.prec = bits
            z = flint.acb(0, omega) if system.dt is None else flint.acb(0, flint.arb(omega) * flint.arb(system.dt)).exp()
            pencil = flint.acb_mat([[(z if i == j else 0) - float(system.a[i, j]) for j in range(n)] for i in range(n)])
            try:
                x = pencil.solve(_acb(system.b))
                m = _acb(system.c) * x + _acb(system.d)
            except ZeroDivisionError:
                m = None
            if m is not None:
                mid = np.array([[complex(float(e.real.mid()), float(e.imag.mid())) for e in row] for row in m.tolist()])
                rad = np.array([[float(e.real.rad()) + float(e.imag.rad()) for e in row] for row in m.tolist()])
                error = float(np.linalg.norm(rad)) + UNIT_ROUNDOFF * float(np.linalg.norm(mid))
                if error <= rtol * max(float(np.linalg.norm(mid)), 1e-300) or bits >= max_bits:
                    return mid.reshape(p, q), error
            elif bits >= max_bits:
                return system.response(np.array([omega]))[0], np.inf
            bits *= 2
    finally:
        flint.ctx.prec = old


def _acb(matrix: np.ndarray):
    import flint

    rows = [[flint.acb(float(np.real(v)), float(np.imag(v))) for v in row] for row in np.atleast_2d(matrix)]
    return flint.acb_mat(rows) if rows and rows[0] else flint.acb_mat(matrix.shape[0], matrix.shape[1])


def inflated_upper(beta: float, scalings, m_norm: float, error: float) -> float:
    """An upper bound of mu for every M' with ||M' - M||_2 <= error, given that these scalings
    prove mu(M) <= beta: with E = M' - M the LMI matrix moves by at most
    error (2 ||M|| + error) ||D_L|| + 2 error ||G|| in norm, which a level beta' with
    (beta'^2 - beta^2) lambda_min(D_R) >= that change absorbs (scalings.py)."""
    if error == 0.0:
        return beta
    if not np.isfinite(error):
        return np.inf
    d_left = float(np.linalg.norm(scalings.d_left, 2))
    g = float(np.linalg.norm(scalings.g, 2)) if scalings.has_g else 0.0
    d_min = float(np.linalg.eigvalsh(0.5 * (scalings.d_right + scalings.d_right.conj().T))[0])
    if not d_min > 0:
        return np.inf
    change = error * (2.0 * m_norm + error) * d_left + 2.0 * error * g
    return float(np.sqrt(beta * beta + change / d_min))
