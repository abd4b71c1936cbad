"""Tunable controller blocks K(θ): static gain, PI, PID with derivative filter, fixed-order SS.

Every block maps its parameter vector θ to a state-space realisation (Ak, Bk, Ck, Dk) of the
controller u = K y, both as CasADi expressions (``realisation(theta_sx)``, used for exact AD
derivatives) and as numpy arrays (``numeric(theta)``). Gains are nu×ny matrices (docs/formats.md §plant).

Continuous time (dt None):
  static   u = K y
  pi       u = (Kp + Ki/s) y                     x' = y,            u = Ki x + Kp y
  pid      u = (Kp + Ki/s + Kd s/(Tf s + 1)) y   adds  x_d' = (y - x_d)/Tf,  + (Kd/Tf)(y - x_d)
Discrete time (dt = T), the study's incremental PI (eq. 8): C(z) = Kp + Ki T/(1 - z^-1)
  = Kp + Ki T + Ki T/(z - 1):  x[k+1] = x[k] + y[k],  u = Ki T x + (Kp + Ki T) y,
so Ki keeps continuous-time units. The PID's derivative is backward Euler s -> (1 - z^-1)/T:
  Kd s/(Tf s + 1) -> (Kd/(Tf+T)) (z - 1)/(z - a),  a = Tf/(Tf+T).
Realisations are minimal: with nu < ny the dynamic states live on the u side (x' = Ki y,
u = x + Kp y), else on the y side as above — a y-side integrator per measurement with fewer
inputs would leave an uncontrollable pole at 0 in every closed loop.
Bounds (``lower``/``upper`` per parameter, ±inf when free) are honoured by the solver through
the change of coordinates in ``coordinates.py``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from robust_pi.errors import BadInputError


class AbstractBlock(ABC):
    """A tunable block: ``names`` of the parameters, their bounds, and the realisation."""

    nu: int
    ny: int
    dt: float | None

    @property
    @abstractmethod
    def names(self) -> tuple[str, ...]:
        """One name per entry of θ, e.g. ``Kp[0,0]``."""

    @property
    @abstractmethod
    def n_states(self) -> int:
        """Number of controller states."""

    @abstractmethod
    def realisation(self, theta):
        """(Ak, Bk, Ck, Dk) as CasADi expressions of θ (an SX/MX column)."""

    @abstractmethod
    def gains(self, theta: np.ndarray) -> dict:
        """The gains as named nested lists (for JSON)."""

    @property
    def n_params(self) -> int:
        return len(self.names)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        lower = np.full(self.n_params, -np.inf) if self.lower is None else np.asarray(self.lower, float)
        upper = np.full(self.n_params, np.inf) if self.upper is None else np.asarray(self.upper, float)
        if lower.shape != (self.n_params,) or upper.shape != (self.n_params,) or np.any(lower >= upper):
            raise BadInputError(f"bounds must be two vectors of length {self.n_params} with lower < upper", source=type(self).__name__, key="bounds")
        return lower, upper

    def numeric(self, theta: np.ndarray) -> tuple[np.ndarray, ...]:
        """(Ak, Bk, Ck, Dk) as numpy arrays for a given θ."""
        sym = ca.SX.sym("theta", self.n_params)
        function = ca.Function("K", [sym], list(self.realisation(sym)))
        return tuple(m.full().reshape(m.shape) for m in function(np.asarray(theta, float)))

    def default_theta(self) -> np.ndarray:
        """A starting point inside the bounds (zero gains where allowed)."""
        lower, upper = self.bounds()
        return np.clip(np.zeros(self.n_params), lower, upper) + _interior_shift(lower, upper)


def _interior_shift(lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Move a zero start strictly inside one-sided or two-sided bounds that exclude or touch 0."""
    shift = np.zeros_like(lower)
    both = np.isfinite(lower) & np.isfinite(upper)
    shift[both] = (lower[both] + upper[both]) / 2 - np.clip(0.0, lower[both], upper[both])
    only_lower = np.isfinite(lower) & ~np.isfinite(upper) & (lower >= 0)
    shift[only_lower] = np.maximum(1.0, abs(lower[only_lower]))
    only_upper = np.isfinite(upper) & ~np.isfinite(lower) & (upper <= 0)
    shift[only_upper] = -np.maximum(1.0, abs(upper[only_upper]))
    return shift


def _matrix(theta, start: int, rows: int, cols: int):
    """Row-major rows×cols slice of θ starting at ``start``."""
    return ca.reshape(theta[start:start + rows * cols], cols, rows).T


def _labels(prefix: str, rows: int, cols: int) -> tuple[str, ...]:
    return tuple(f"{prefix}[{i},{j}]" for i in range(rows) for j in range(cols))


def _as_matrix(theta: np.ndarray, start: int, rows: int, cols: int) -> list:
    return np.asarray(theta[start:start + rows * cols], float).reshape(rows, cols).tolist()


@dataclass(frozen=True, kw_only=True)
class StaticGain(AbstractBlock):
    """u = K y, θ = K row-major."""

    nu: int
    ny: int
    dt: float | None = None
    lower: tuple | None = field(default=None)
    upper: tuple | None = field(default=None)

    names = property(lambda self: _labels("K", self.nu, self.ny))
    n_states = property(lambda self: 0)

    def realisation(self, theta):
        return (ca.SX(0, 0), ca.SX(0, self.ny), ca.SX(self.nu, 0), _matrix(theta, 0, self.nu, self.ny))

    def gains(self, theta):
        return {"K": _as_matrix(theta, 0, self.nu, self.ny)}


@dataclass(frozen=True, kw_only=True)
class PI(AbstractBlock):
    """u = (Kp + Ki/s) y, or the incremental (Kp + Ki T/(1 - z^-1)) y when dt = T; θ = [Kp; Ki]."""

    nu: int
    ny: int
    dt: float | None = None
    lower: tuple | None = field(default=None)
    upper: tuple | None = field(default=None)

    names = property(lambda self: _labels("Kp", self.nu, self.ny) + _labels("Ki", self.nu, self.ny))
    n_states = property(lambda self: min(self.nu, self.ny))

    def realisation(self, theta):
        kp = _matrix(theta, 0, self.nu, self.ny)
        ki = _matrix(theta, self.nu * self.ny, self.nu, self.ny)
        n = self.n_states
        ak = ca.SX.zeros(n, n) if self.dt is None else ca.SX.eye(n)
        scale = 1.0 if self.dt is None else self.dt
        if self.nu < self.ny:  # integrate in u-space: x' = Ki y, u = x + Kp y (minimal)
            dk = kp if self.dt is None else kp + ki * scale
            return ak, ki * scale, ca.SX.eye(n), dk
        return ak, ca.SX.eye(n), ki * scale, kp if self.dt is None else kp + ki * scale

    def gains(self, theta):
        size = self.nu * self.ny
        return {"Kp": _as_matrix(theta, 0, self.nu, self.ny), "Ki": _as_matrix(theta, size, self.nu, self.ny)}


@dataclass(frozen=True, kw_only=True)
class PID(AbstractBlock):
    """u = (Kp + Ki/s + Kd s/(Tf s + 1)) y (discrete forms in the module docstring);
    θ = [Kp; Ki; Kd; Tf]. Tf is a tunable scalar kept in [tf_min, tf_max] (s)."""

    nu: int
    ny: int
    dt: float | None = None
    tf_min: float = 1e-3
    tf_max: float = 10.0
    lower: tuple | None = field(default=None)
    upper: tuple | None = field(default=None)

    def __post_init__(self):
        if not 0 < self.tf_min < self.tf_max:
            raise BadInputError(f"need 0 < tf_min < tf_max, got {self.tf_min}, {self.tf_max}", source="PID", key="tf_min")

    names = property(lambda self: _labels("Kp", self.nu, self.ny) + _labels("Ki", self.nu, self.ny)
                     + _labels("Kd", self.nu, self.ny) + ("Tf",))
    n_states = property(lambda self: 2 * min(self.nu, self.ny))

    def bounds(self):
        lower, upper = super().bounds()
        lower[-1], upper[-1] = max(lower[-1], self.tf_min), min(upper[-1], self.tf_max)
        return lower, upper

    def default_theta(self):
        theta = super().default_theta()
        lower, upper = self.bounds()
        theta[-1] = float(np.sqrt(lower[-1] * upper[-1]))
        return theta

    def realisation(self, theta):
        size, n = self.nu * self.ny, min(self.nu, self.ny)
        kp, ki, kd = (_matrix(theta, k * size, self.nu, self.ny) for k in range(3))
        tf = theta[3 * size]
        eye, zero = ca.SX.eye(n), ca.SX.zeros(n, n)
        if self.dt is None:
            pole, gain, direct, ki_s = -1 / tf, 1 / tf, kp + kd / tf, ki
        else:
            pole, gain = tf / (tf + self.dt), 1 / (tf + self.dt)
            direct, ki_s = kp + ki * self.dt + kd * gain, ki * self.dt
        ak = ca.blockcat([[zero if self.dt is None else eye, zero], [zero, pole * eye]])
        # derivative state x_d: continuous x_d' = (Kd y - x_d)/Tf, out (Kd y - x_d)/Tf (u-space form);
        # discrete x_d[k+1] = a x_d + Kd y, out = (Kd y + (a - 1) x_d)/(Tf + T); y-space forms alike.
        c_d = -gain if self.dt is None else gain * (pole - 1)
        b_d = gain if self.dt is None else 1.0
        if self.nu < self.ny:
            return ak, ca.vertcat(ki_s, b_d * kd), ca.horzcat(eye, c_d * eye), direct
        return ak, ca.vertcat(eye, b_d * eye), ca.horzcat(ki_s, c_d * kd), direct

    def gains(self, theta):
        size = self.nu * self.ny
        out = {name: _as_matrix(theta, k * size, self.nu, self.ny) for k, name in enumerate(("Kp", "Ki", "Kd"))}
        out["Tf"] = float(theta[3 * size])
        return out


@dataclass(frozen=True, kw_only=True)
class StateSpaceBlock(AbstractBlock):
    """Fixed-order controller x_k' = Ak x_k + Bk y, u = Ck x_k + Dk y of order ``order``;
    θ = [Ak; Bk; Ck; Dk] row-major (a non-minimal parametrisation, as in hinfstruct's ltiblock.ss)."""

    nu: int
    ny: int
    order: int
    dt: float | None = None
    lower: tuple | None = field(default=None)
    upper: tuple | None = field(default=None)

    def __post_init__(self):
        if self.order < 1:
            raise BadInputError(f"order must be >= 1, got {self.order}", source="StateSpaceBlock", key="order")

    names = property(lambda self: _labels("Ak", self.order, self.order) + _labels("Bk", self.order, self.ny)
                     + _labels("Ck", self.nu, self.order) + _labels("Dk", self.nu, self.ny))
    n_states = property(lambda self: self.order)

    def _shapes(self):
        n = self.order
        return (("Ak", n, n), ("Bk", n, self.ny), ("Ck", self.nu, n), ("Dk", self.nu, self.ny))

    def realisation(self, theta):
        out, start = [], 0
        for _, rows, cols in self._shapes():
            out.append(_matrix(theta, start, rows, cols))
            start += rows * cols
        return tuple(out)

    def gains(self, theta):
        out, start = {}, 0
        for name, rows, cols in self._shapes():
            out[name] = _as_matrix(theta, start, rows, cols)
            start += rows * cols
        return out


def make_block(structure: str, *, nu: int, ny: int, dt: float | None = None, **options) -> AbstractBlock:
    """The block named by the CLI's ``--structure`` (static, pi, pid)."""
    factories = {"static": StaticGain, "pi": PI, "pid": PID}
    if structure not in factories:
        raise BadInputError(f"unknown structure {structure!r}; choose one of {sorted(factories)}", key="--structure")
    return factories[structure](nu=nu, ny=ny, dt=dt, **options)
