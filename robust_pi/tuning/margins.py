"""Classical loop margins of a PI on the corners of the identified real-parameter box.

For each corner plant G (exact ZOH, nominal integer delay, Δ_c = 0: ``UncertainLoop.corners``) and
the firmware PI C(z) = Kp + Ki T/(1 − z⁻¹), the loop gain is L = G C (negative feedback, docs/firmware.md §conventions).
On a dense grid over (0, π/T]: the peak sensitivity max|S| = max 1/|1 + L| (1/max|S| is the distance
of the Nyquist curve from −1, the modulus margin; Skogestad & Postlethwaite 2005, §2.4.3) and the
phase margin at the first gain crossover |L| = 1. These are nominal-corner evidence that the tune
report shows next to the μ certificate: they say how close each corner loop is to instability,
which time-domain manoeuvre metrics (peak heading, IAE) hide when clamps bound an oscillation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, kw_only=True)
class CornerMargins:
    peak_sensitivity: float      # max over corners of max_w |S|
    phase_margin_deg: float      # min over corners (nan if no crossover)
    worst_corner: int            # index into loop.corners of the largest max|S|
    stable: bool                 # every corner loop is stable (closed-loop poles inside the unit circle)


def corner_margins(loop, kp: float, ki: float, points: int = 4000) -> CornerMargins:
    """Margins of the firmware PI C(z) = Kp + Ki T/(1 − z⁻¹) (module docstring)."""
    T = loop.period
    K = (np.array([[1.0]]), np.array([[1.0]]), np.array([[ki * T]]), np.array([[kp + ki * T]]))  # e -> value
    return controller_margins(loop, K, points=points)


def controller_margins(loop, K: tuple, points: int = 4000) -> CornerMargins:
    """Margins of a discrete controller K(z) = Ck (zI − Ak)⁻¹ Bk + Dk from the heading error e to the
    firmware's ``value`` (correction u = −value, docs/firmware.md §conventions; the PI and robust_pi.export.controller)."""
    Ak, Bk, Ck, Dk = (np.atleast_2d(np.asarray(x, dtype=float)) for x in K)
    T = loop.period
    omega = np.geomspace(1e-2, np.pi / T, points)
    z = np.exp(1j * omega * T)
    eye = np.eye(Ak.shape[0])
    C = np.array([(Ck @ np.linalg.solve(zk * eye - Ak, Bk) + Dk)[0, 0] for zk in z]) if Ak.size else np.full(z.shape, Dk[0, 0])
    peaks, margins, stable = [], [], True
    for G in loop.corners:
        L = np.asarray(G(z)).reshape(-1) * C
        peaks.append(float(np.max(1.0 / np.abs(1.0 + L))))
        margins.append(_phase_margin(L))
        stable &= _closed_loop_stable(G, (Ak, Bk, -Ck, -Dk))
    worst = int(np.argmax(peaks))
    finite = [m for m in margins if np.isfinite(m)]
    return CornerMargins(peak_sensitivity=max(peaks), phase_margin_deg=min(finite) if finite else float("nan"),
                         worst_corner=worst, stable=bool(stable))


def _phase_margin(L: np.ndarray) -> float:
    above = np.abs(L) >= 1.0
    crossings = np.nonzero(above[:-1] & ~above[1:])[0]
    if crossings.size == 0:
        return float("nan")
    i = crossings[0]
    return float(180.0 + np.degrees(np.angle(L[i] if abs(abs(L[i]) - 1) < abs(abs(L[i + 1]) - 1) else L[i + 1])))


def _closed_loop_stable(G, K: tuple) -> bool:
    """Spectral radius < 1 of the loop y = G u, u = K y (K = (Ak, Bk, Ck, Dk), the minus sign included),
    closed by the synthesis package's numpy lower LFT (G carried as a plant whose z is y and w enters nowhere)."""
    from robust_pi.synthesis.plant import PartitionedPlant
    from robust_pi.synthesis.verify import closed_loop_numpy, stability_abscissa

    A, B, C, D = (np.asarray(x, dtype=float) for x in (G.A, G.B, G.C, G.D))
    plant = PartitionedPlant(A=A, B1=np.zeros((A.shape[0], 1)), B2=B, C1=C, C2=C, D11=np.zeros((1, 1)), D12=D,
                             D21=np.zeros((1, 1)), D22=D, dt=float(G.dt))
    A_cl = closed_loop_numpy(plant, *K)[0]
    return stability_abscissa(A_cl, float(G.dt)) < 0.0
