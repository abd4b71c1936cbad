"""Nominal stability of the discrete heading loop: closed-loop poles and the words that report them.

The nominal loop is the identified plant at delta = 0 (with its delay states) closed by the
incremental PI u = -(Kp + Ki T / (1 - z^-1)) e (study eq. 8). It is stable iff every eigenvalue of
the closed-loop state matrix lies strictly inside the unit circle (z-plane). Gains that fail this
are "nominally unstable": no robustness level means anything for them, so ``certify`` and ``tune``
report the poles instead of a mu bound.
"""

from __future__ import annotations

import numpy as np

from robust_pi.errors import NegativeVerdict


def nominal_poles(problem, kp: float, ki: float) -> np.ndarray:
    """Eigenvalues (z-plane) of the nominal closed loop of ``problem`` with gains (kp, ki)."""
    import control

    from robust_pi.tuning.genplant import pi_controller

    loop = control.feedback(problem.loop.nominal, pi_controller(kp, ki, problem.loop.period), sign=+1)
    return np.linalg.eigvals(np.asarray(loop.A, dtype=float))


def sorted_poles(poles) -> np.ndarray:
    """Poles by decreasing modulus."""
    poles = np.asarray(poles)
    return poles[np.argsort(-np.abs(poles))]


def unstable_words(poles, period: float) -> str:
    """'nominally unstable: ...' with every closed-loop pole (largest modulus first)."""
    ordered = sorted_poles(poles)
    unstable = [p for p in ordered if abs(p) >= 1.0]
    listed = ", ".join(_pole(p) for p in ordered)
    return (f"nominally unstable: {len(unstable)} closed-loop pole(s) of the nominal loop outside the unit circle "
            f"(z-plane, T = {period:g} s; largest |z| = {abs(unstable[0]):.6g}); nothing certified. "
            f"Closed-loop poles: {listed}")


def require_nominally_stable(problem, kp: float, ki: float, what: str) -> None:
    """``NegativeVerdict`` (exit 1) naming ``what`` and the poles when the nominal loop is unstable."""
    poles = nominal_poles(problem, kp, ki)
    if np.max(np.abs(poles)) >= 1.0:
        raise NegativeVerdict(f"{what} Kp = {kp:.6g}, Ki = {ki:.6g}: {unstable_words(poles, problem.loop.period)}")


def _pole(p: complex) -> str:
    return f"{p.real:.6g}" if p.imag == 0 else f"{p.real:.6g}{p.imag:+.6g}j"
