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
(the enclosure stays wide at 1024 bits), the error is infinite and no bound there is proven; a
pencil that is singular even in ball arithmetic is a pole on the axis (LinAlgError).
"""

from __future__ import annotations

import numpy as np

from robust_pi.mu.system import StateSpace

UNIT_ROUNDOFF = 2.0**-53


def response_with_error(system: StateSpace, omegas: np.ndarray, rtol: float = 1e-10) -> tuple[np.ndarray, np.ndarray]:
    """(M at each frequency, bound on ||M_computed - M_exact||_2 per frequency)."""
    omegas = np.asarray(omegas, dtype=float)
    if system.a.shape[0] == 0:
        m = system.response(omegas)
        return m, UNIT_ROUNDOFF * np.linalg.norm(m, axis=(1, 2))
    try:
        m = system.response(omegas)
        errors = float_error(system, omegas, m)
    except np.linalg.LinAlgError:  # an exactly singular float pencil somewhere: per frequency, ball arithmetic
        m = np.zeros((len(omegas),) + system.d.shape, dtype=complex)
        errors = np.full(len(omegas), np.inf)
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
                raise np.linalg.LinAlgError(f"zI - A is singular at w = {omega} (a pole on the axis)")
            bits *= 2
    finally:
        flint.ctx.prec = old


def _acb(matrix: np.ndarray):
    import flint

    rows = [[flint.acb(float(np.real(v)), float(np.imag(v))) for v in row] for row in np.atleast_2d(matrix)]
    return flint.acb_mat(rows) if rows and rows[0] else flint.acb_mat(matrix.shape[0], matrix.shape[1])


def inflated_upper(beta: float, scalings, m: np.ndarray, error: float) -> float:
    """An upper bound of mu for every M' with ||M' - M||_2 <= error, given that these scalings
    prove mu(M) <= beta (scalings.py), i.e. lambda_max of R (M^* D_L M + j(G M - M^* G^*)) R is
    beta^2 with R = D_R^{-1/2}. For M' = M + E that matrix moves by at most (Weyl)
    2 k e s + k^2 e^2 + 2 e ||G|| / d, with e = error, d = lambda_min(D_R),
    k = sqrt(||D_L|| / d) >= ||D_L^{1/2} E R|| / e and s = ||D_L^{1/2} M R||; so
    beta' = sqrt(beta^2 + that) is proven for all of them."""
    if error == 0.0:
        return beta
    if not np.isfinite(error):
        return np.inf
    d_left = 0.5 * (scalings.d_left + scalings.d_left.conj().T)
    d_right = 0.5 * (scalings.d_right + scalings.d_right.conj().T)
    if not scalings.has_g:  # then beta = ||D_L^{1/2} M R|| itself (scalings.py): s = beta
        el, er = _eig_range(d_left), _eig_range(d_right)
        if not (er[0] > 0 and el[0] >= 0):
            return np.inf
        s, g = beta, 0.0
    else:
        el, vl = np.linalg.eigh(d_left)
        er, vr = np.linalg.eigh(d_right)
        if not (er[0] > 0 and el[0] >= 0):
            return np.inf
        half_left = (vl * np.sqrt(np.clip(el, 0.0, None))) @ vl.conj().T
        inv_half_right = (vr / np.sqrt(er)) @ vr.conj().T
        s = float(np.linalg.norm(half_left @ m @ inv_half_right, 2))
        g = float(np.linalg.norm(scalings.g, 2))
    k = float(np.sqrt(el[-1] / er[0]))
    change = 2.0 * k * error * s + (k * error) ** 2 + 2.0 * error * g / float(er[0])
    return float(np.sqrt(beta * beta + change))


def _eig_range(h: np.ndarray) -> tuple[float, float]:
    """(smallest, largest) eigenvalue of a Hermitian matrix; read off the diagonal when diagonal."""
    diag = np.real(np.diag(h))
    if np.count_nonzero(h - np.diag(np.diag(h))) == 0:
        return float(diag.min()), float(diag.max())
    e = np.linalg.eigvalsh(h)
    return float(e[0]), float(e[-1])
