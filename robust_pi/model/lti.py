r"""Small SISO discrete LTI stages run inside the firmware step, once per control period.

A stage is x_{k+1} = A x_k + B u_k, y_k = C x_k + D u_k (n states, x_0 = 0, sample time T_c).
Two places use one (FirmwareParams, firmware.py):

* ``heading_filter`` F(z): the yaw-rate correction u (the heading loop's output plus any external
  input) becomes u' = F(z) u before it is added to the body yaw-rate command. It models
  dynamics the slip plant has no knob for, e.g. the multiplicative factor 1 + W_d(z) Δ_c(z) of a
  μ witness (robust_pi.validation.replay). Absent (None) the engine runs exactly as without it.
* ``heading_controller`` K(z): value = K(z) e replaces the incremental PI's C(z) = Kp + Ki T_c/(1 − z⁻¹),
  run in the same incremental form (firmware.heading_ss).

The kernel takes a stage as one (n+1) × (n+1) array S = [[A, B], [C, D]] (``packed``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robust_pi.errors import BadInputError

SOURCE = "engine inputs"


@dataclass(frozen=True, kw_only=True)
class LtiStage:
    """x_{k+1} = A x_k + B u_k, y_k = C x_k + D u_k; ``a`` n × n, ``b`` and ``c`` length n, ``d`` scalar."""

    a: tuple[tuple[float, ...], ...] = ()
    b: tuple[float, ...] = ()
    c: tuple[float, ...] = ()
    d: float = 1.0

    def __post_init__(self) -> None:
        n = len(self.b)
        a = np.asarray(self.a, dtype=float).reshape(-1)
        if a.size != n * n or len(self.c) != n:
            raise BadInputError(f"needs A {n}x{n}, B and C of length {n}; got A with {a.size} entries, "
                                f"C of length {len(self.c)}", source=SOURCE, key="LtiStage")
        if not np.all(np.isfinite(self.packed())):
            raise BadInputError("must be finite", source=SOURCE, key="LtiStage")

    @classmethod
    def from_matrices(cls, a, b, c, d) -> LtiStage:
        """From array-likes (A n × n, B n × 1, C 1 × n, D 1 × 1 or their flat forms)."""
        a = np.asarray(a, dtype=float)
        n = a.shape[0] if a.size else 0
        return cls(a=tuple(tuple(float(v) for v in row) for row in a.reshape(n, n)),
                   b=tuple(float(v) for v in np.asarray(b, dtype=float).reshape(-1)),
                   c=tuple(float(v) for v in np.asarray(c, dtype=float).reshape(-1)),
                   d=float(np.asarray(d, dtype=float).reshape(-1)[0]))

    @classmethod
    def from_statespace(cls, system) -> LtiStage:
        """From a SISO python-control (or any .A/.B/.C/.D) discrete system."""
        return cls.from_matrices(system.A, system.B, system.C, system.D)

    @property
    def order(self) -> int:
        return len(self.b)

    def packed(self) -> np.ndarray:
        """S = [[A, B], [C, D]], shape (n+1, n+1): the kernel's form."""
        n = self.order
        s = np.zeros((n + 1, n + 1))
        if n:
            s[:n, :n] = np.asarray(self.a, dtype=float).reshape(n, n)
            s[:n, n] = self.b
            s[n, :n] = self.c
        s[n, n] = self.d
        return s

    def spectral_radius(self) -> float:
        """max |eig A| (0 for a static gain)."""
        return float(np.max(np.abs(np.linalg.eigvals(self.packed()[:-1, :-1])))) if self.order else 0.0

    def response(self, omega, dt: float) -> np.ndarray:
        """The frequency response C (e^{jωT} I − A)⁻¹ B + D at frequencies ``omega`` (rad/s)."""
        s, n = self.packed(), self.order
        out = []
        for z in np.exp(1j * np.asarray(omega, dtype=float).reshape(-1) * dt):
            g = s[n, n] + (s[n, :n] @ np.linalg.solve(z * np.eye(n) - s[:n, :n], s[:n, n]) if n else 0.0)
            out.append(complex(g))
        return np.array(out)

    def run(self, u) -> np.ndarray:
        """y for an input sequence u from x_0 = 0 (a numpy reference of the kernel's stage)."""
        s, n = self.packed(), self.order
        x, y = np.zeros(n), []
        for uk in np.asarray(u, dtype=float):
            y.append(s[n, :n] @ x + s[n, n] * uk)
            x = s[:n, :n] @ x + s[:n, n] * uk
        return np.array(y)


def packed_stage(stage: LtiStage | None) -> tuple[np.ndarray, bool]:
    """(S, on) for the kernel; an absent stage is S = [[1]] with on = False (the step is skipped)."""
    if stage is None:
        return np.ones((1, 1)), False
    if not isinstance(stage, LtiStage):
        raise BadInputError(f"expected an LtiStage, got {type(stage).__name__}", source=SOURCE, key="LtiStage")
    return np.ascontiguousarray(stage.packed()), True
