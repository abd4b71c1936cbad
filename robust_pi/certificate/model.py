"""The certificate as frozen values: what is claimed, about which system, and what proves it.

Claim semantics (docs/formats.md §certificate certificate@1): the proof shows mu_Delta(M(j omega)) < beta (strict)
on every covered frequency, i.e. det(I - M Delta) != 0 for every structured Delta with
sigma_max(Delta) <= 1/beta there. ``margin`` is the factor by which the unit uncertainty set is
scaled and still covered; it is valid when margin * beta <= 1 and the loop is robust when
margin >= 1. ``goal`` (optional) is the margin the claim was meant to reach: a valid proof whose
margin is below it (or that covers only some frequencies) proves a weaker claim than its goal.
Only a cover of every frequency, together with a proof that A is stable, gives robust
stability (Packard & Doyle, Automatica 29(1), 1993, Theorem 9.1 style: nominal stability plus
sup_omega mu(M(j omega)) < beta).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np

ALL = "all"
ALL_FREQUENCIES = "all-frequencies"


class ClaimKind(str, Enum):
    ROBUST_STABILITY = "robust-stability"
    ROBUST_PERFORMANCE = "robust-performance"


class TimeDomain(str, Enum):
    CONTINUOUS = "continuous"
    DISCRETE = "discrete"


#: A frequency interval in rad/s; hi None is +infinity (continuous) or Nyquist pi/dt (discrete).
Interval = tuple[float, float | None]


@dataclass(frozen=True, kw_only=True)
class Claim:
    kind: ClaimKind
    beta: float
    margin: float
    covers: str | tuple[Interval, ...]
    blocks: tuple[tuple[int, int], ...]
    names: tuple[str, ...] | None = None
    ranges: tuple[tuple[float, float] | None, ...] | None = None
    domain: TimeDomain = TimeDomain.CONTINUOUS
    dt: float | None = None
    goal: float | None = None        # the margin the claim is meant to reach (None: no goal stated)


@dataclass(frozen=True, kw_only=True)
class FixedGains:
    """The controller a heading-loop certificate is about: fixed PI gains in the incremental form
    value_k = value_{k-1} + Kp (e_k - e_{k-1}) + Ki T e_k, Kp in 1/s, Ki in 1/s^2, T the control
    period in s (None: continuous time). A gain schedule will be a second kind beside this one."""

    kp: float
    ki: float
    control_period: float | None
    kind: str = "fixed"
    form: str = "incremental"


@dataclass(frozen=True, kw_only=True)
class System:
    """The closed loop M(s) = C (sI - A)^{-1} B + D the claim is about (exact floats)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    source: dict | None = None
    controller: FixedGains | None = None


@dataclass(frozen=True, kw_only=True)
class DynamicBasis:
    """Dynamic multipliers (check/dynamic.py): basis poles and, per block, the P_i of the KYP
    inequality proving D_i(lambda) > 0 at every frequency."""

    poles: tuple[float, ...]
    positivity: tuple[np.ndarray, ...]


@dataclass(frozen=True, kw_only=True)
class Piece:
    """One KYP (interval "all") or GKYP (interval [lo, hi]) inequality and its multipliers.

    Matrices are complex Hermitian with dyadic-rational entries (exact in JSON). ``arc`` is the
    stored (c_re, c_im, r) of a discrete-time arc (check/regions.py), None otherwise. With ``dynamic``
    (every-frequency pieces only) d_blocks / g_blocks hold the X_i / Y_i of the dynamic multipliers
    and P is the Lyapunov-like matrix of the augmented system H."""

    interval: str | Interval
    d_blocks: tuple[np.ndarray, ...]
    g_blocks: tuple[np.ndarray | None, ...]
    P: np.ndarray
    Q: np.ndarray | None
    arc: tuple[float, float, float] | None
    slack: float
    dynamic: DynamicBasis | None = None


@dataclass(frozen=True, kw_only=True)
class Proof:
    """Lyapunov matrix proving A stable, the pieces, and how the floats were rounded."""

    method: str
    lyapunov: np.ndarray
    pieces: tuple[Piece, ...]
    eps: float
    rounding_bits: int


@dataclass(frozen=True, kw_only=True)
class Certificate:
    claim: Claim
    system: System
    proof: Proof
