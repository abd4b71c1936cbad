"""The heading-loop mixed-sensitivity problem used as a benchmark and a test case.

Plant (yaw-rate correction u in rad/s → measured yaw y in rad; docs/firmware.md §conventions):
  G(s) = k / (s (τ s + 1)) · (1 - s T_d/2)/(1 + s T_d/2)   (first-order Padé of the delay T_d),
defaults k = 1, τ = 0.02 s, T_d = 7.5 ms (the nominal loop delay of docs/math.md §reference-prototype).
Weights (Skogestad & Postlethwaite, Multivariable Feedback Control, 2nd ed., eq. 2.105):
  W1(s) = (s/M + ω_b)/(s + ω_b A)   (|S| ≤ 1/|W1|: peak M, bandwidth ω_b, DC error A),
  W2 = w_u (static control-effort weight).
Generalised plant (what control.augw builds, written out here): w = r, z = [W1 e; W2 u],
y = e = r - G u, so T_zw = [W1 S; W2 K S] with u = K e, K = Kp + Ki/s. With
``input_disturbance`` a second input d adds to u at the plant input (a wheel-slip yaw rate):
w = [r, d], e = r - G(u + d), and T_zw gains the columns [-W1 S G; -W2 K S G].
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from robust_pi.synthesis.plant import PartitionedPlant


@dataclass(frozen=True, kw_only=True)
class HeadingProblem:
    k: float = 1.0
    tau: float = 0.02
    delay: float = 0.0075
    M: float = 2.0
    omega_b: float = 10.0
    A: float = 1e-3
    w_u: float = 0.1
    input_disturbance: bool = False

    def plant_tf(self, integrator_shift: float = 0.0):
        """G(s); ``integrator_shift`` ε moves the pole at 0 to -ε (only for full-order synthesis)."""
        s = control.tf("s")
        pade = (1 - s * self.delay / 2) / (1 + s * self.delay / 2)
        return self.k / ((s + integrator_shift) * (self.tau * s + 1)) * pade

    def weight_w1(self):
        s = control.tf("s")
        return control.ss((s / self.M + self.omega_b) / (s + self.omega_b * self.A))

    def partitioned(self, integrator_shift: float = 0.0) -> PartitionedPlant:
        """The generalised plant with named channels (module docstring), state [x_G; x_W1]."""
        g = control.ss(self.plant_tf(integrator_shift))
        w1 = self.weight_w1()
        ag, bg, cg = g.A, g.B, g.C
        a1, b1, c1, d1 = w1.A, w1.B, w1.C, w1.D
        ng, n1 = ag.shape[0], a1.shape[0]
        A = np.block([[ag, np.zeros((ng, n1))], [-b1 @ cg, a1]])
        B_r = np.vstack([np.zeros((ng, 1)), b1])
        B_u = np.vstack([bg, np.zeros((n1, 1))])
        C_e = np.hstack([-cg, np.zeros((1, n1))])
        C1 = np.vstack([np.hstack([-d1 @ cg, c1]), np.zeros((1, ng + n1))])
        D11 = np.array([[float(d1[0, 0])], [0.0]])
        D12 = np.array([[0.0], [self.w_u]])
        B1, D21, w_names = B_r, np.ones((1, 1)), ("r",)
        if self.input_disturbance:
            B1, D11, D21, w_names = np.hstack([B_r, B_u]), np.hstack([D11, np.zeros((2, 1))]), np.array([[1.0, 0.0]]), ("r", "d")
        return PartitionedPlant(A=A, B1=B1, B2=B_u, C1=C1, C2=C_e, D11=D11, D12=D12, D21=D21, D22=np.zeros((1, 1)),
                                w_names=w_names, u_names=("u",), z_names=("W1e", "W2u"), y_names=("e",))
