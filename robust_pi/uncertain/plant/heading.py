"""The uncertain heading plant P(s) = k e^{-sT}/(s (tau s + 1)) as an LFT (continuous time).

Input u: yaw-rate correction (rad/s) added to the body yaw-rate command; output y: measured yaw
(rad) (docs/firmware.md §conventions). k = slip efficiency x gyro scale (dimensionless), tau = wheel-loop lag (s),
T = delay (s). Study: docs/math.md §heading-plant; LFT method: Zhou, Doyle & Glover 1996, ch. 10.

Uncertainty set: k = k_c + s_k delta_k, tau = tau_c + s_tau delta_tau (real, |delta| <= 1,
centred at the range midpoints, see ``parameters.py``) and a complex multiplicative block
P = P_0 (1 + W_m Delta_c), |Delta_c| <= 1. In continuous time the delay has no finite
realisation, so the rational part carries no delay and W_m covers the *whole* delay
e^{-sT}, T in [T_lo, T_hi], together with neglected lags tau_x <= tau_x,max and a relative misfit
of the first-order class of size <= c (``creep``, identified in identify.py); cover.py proves it.
The delay is therefore never in the real set (the double-counting trap of docs/math.md §delay-cover).

LFT realisation (states x_lag, x_int, then the states x_w of W_m; v = u + w_c):

    x_lag' = (-x_lag + v - w_tau)/tau_c      z_tau = (s_tau/tau_c)(-x_lag + v - w_tau)
    x_int' = x_lag                            z_k   = s_k x_int
    x_w'   = A_w x_w + B_w u                  z_c   = C_w x_w + D_w u
    y      = k_c x_int + w_k

Closing w_tau = delta_tau z_tau gives x_lag' = (v - x_lag)/(tau_c + s_tau delta_tau), so each
parameter appears once: Delta = diag(delta_k, delta_tau, Delta_c), BLK [[-1,0],[-1,0],[1,1]].
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import control
import numpy as np

from robust_pi.errors import BadInputError
from robust_pi.uncertain.plant.lft import Realisation, upper_lft
from robust_pi.uncertain.plant.parameters import UncertainParameter
from robust_pi.uncertain.weighting.weights import ContinuousWeight

#: Order of the perturbation channels in every heading LFT.
DELTA_NAMES = ("k", "tau", "multiplicative")


def heading_model(k: float, tau: float) -> control.StateSpace:
    """The rational part k/(s (tau s + 1)) built directly (no LFT), states [lag, integral]."""
    return control.ss([[-1.0 / tau, 0.0], [1.0, 0.0]], [[1.0 / tau], [0.0]], [[0.0, k]], [[0.0]])


def keep_states(system: control.StateSpace, n: int) -> control.StateSpace:
    """The first n states of a system whose remaining states are unobservable and decoupled."""
    return control.ss(system.A[:n, :n], system.B[:n, :], system.C[:, :n], system.D, system.dt)


@dataclass(frozen=True, kw_only=True)
class Corner:
    """One vertex of the real parameter box: normalised deltas, physical values, model."""

    deltas: tuple[float, ...]
    values: dict
    system: control.StateSpace


@dataclass(frozen=True, kw_only=True)
class UncertainHeadingPlant:
    """k, tau real (ranges), delay range [delay_lo, delay_hi] s, neglected lag <= neglected_lag s.

    ``weight`` is the multiplicative weight W_m; ``cover`` (a ``cover.CoverProof``) states what
    proves that W_m covers the delay range, the neglected lag and a relative class misfit of
    size <= ``creep`` (cover.py; None: not proven).
    """

    k: UncertainParameter
    tau: UncertainParameter
    delay_lo: float
    delay_hi: float
    neglected_lag: float
    weight: ContinuousWeight
    cover: object = None
    creep: float = 0.0

    def __post_init__(self) -> None:
        if not 0.0 <= self.delay_lo <= self.delay_hi:
            raise BadInputError(f"need 0 <= delay_lo <= delay_hi, got {self.delay_lo}, {self.delay_hi}", key="delay")
        if self.tau.lo <= 0.0 or self.k.lo <= 0.0:
            raise BadInputError("k and tau must be positive over their whole ranges", key="k/tau")
        if self.neglected_lag < 0.0:
            raise BadInputError(f"neglected lag must be >= 0, got {self.neglected_lag}", key="neglected_lag")
        if not 0.0 <= self.creep < 1.0:
            raise BadInputError(f"creep must be in [0, 1), got {self.creep}", key="creep")

    @property
    def W_m(self) -> control.StateSpace:
        """The multiplicative weight as a system (continuous time)."""
        return self.weight.ss()

    @property
    def blocks(self) -> list[list[int]]:
        """mussv BLK rows of Delta = diag(delta_k, delta_tau, Delta_c)."""
        return [self.k.block, self.tau.block, [1, 1]]

    def lft(self) -> control.StateSpace:
        """M with inputs [w_k, w_tau, w_c, u] and outputs [z_k, z_tau, z_c, y]."""
        kc, sk, tc, st = self.k.centre, self.k.scale, self.tau.centre, self.tau.scale
        w = self.weight.ss()
        A = np.zeros((3, 3))
        A[0, 0], A[1, 0], A[2, 2] = -1.0 / tc, 1.0, w.A[0, 0]
        B = np.zeros((3, 4))
        B[0, :] = [0.0, -1.0 / tc, 1.0 / tc, 1.0 / tc]
        B[2, 3] = w.B[0, 0]
        C = np.zeros((4, 3))
        C[0, 1], C[1, 0], C[2, 2], C[3, 1] = sk, -st / tc, w.C[0, 0], kc
        D = np.zeros((4, 4))
        D[1, :] = [0.0, -st / tc, st / tc, st / tc]
        D[2, 3], D[3, 0] = w.D[0, 0], 1.0
        return control.ss(A, B, C, D)

    def closed(self, delta_k: float, delta_tau: float, delta_c: complex = 0.0) -> Realisation:
        """F_u(M, diag(delta_k, delta_tau, delta_c)); delta_c may be complex (|delta_c| <= 1)."""
        for name, d in zip(DELTA_NAMES, (delta_k, delta_tau, delta_c)):
            if abs(d) > 1.0 + 1e-12:
                raise BadInputError(f"|delta| must be <= 1, got {d}", key=name)
        dtype = complex if np.iscomplexobj(delta_c) else float
        return upper_lft(self.lft(), np.diag(np.array([delta_k, delta_tau, delta_c], dtype=dtype)))

    def at(self, delta_k: float, delta_tau: float, delta_c: float = 0.0) -> control.StateSpace:
        """The plant for normalised real values (delta_c real here; use ``closed`` for complex).

        With delta_c = 0 the weight's states are unobservable and are dropped (2 states left).
        """
        system = self.closed(delta_k, delta_tau, delta_c).to_statespace()
        return system if delta_c != 0 else keep_states(system, 2)

    def nominal(self) -> control.StateSpace:
        """The plant at the nominal k and tau (not the range midpoints), Delta_c = 0."""
        return self.at(self.k.nominal_delta, self.tau.nominal_delta)

    def corners(self) -> tuple[Corner, ...]:
        """The four vertices of the (k, tau) box with Delta_c = 0."""
        out = []
        for dk, dt in itertools.product((-1.0, 1.0), repeat=2):
            values = {"k": self.k.value(dk), "tau": self.tau.value(dt)}
            out.append(Corner(deltas=(dk, dt), values=values, system=self.at(dk, dt)))
        return tuple(out)
