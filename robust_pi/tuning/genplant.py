"""The generalised plant of the heading loop and its closure by the incremental PI.

::

             d (slip disturbance, rad/s at the plant input)
             │
     u ──►(+)┴► v ──► [ uncertain heading plant, Δ channels w_Δ/z_Δ ] ──► y ──► W_p ──► z_p
     │                                                                  │
     └──────────────────────────────────────────────► W_u ──► z_u       └──► e = y (set heading 0)

G has inputs [w_Δ; d; u] and outputs [z_Δ; z_p; z_u; e], all at the control period T_c (weights
by Tustin, robust_pi.tuning.weights). The controller is the firmware's heading PI (docs/math.md §incremental-pi):
value = C(z) e with C(z) = Kp + Ki·T_c/(1 − z⁻¹) and u = −value, realised as
x_{k+1} = x_k + e_k, value_k = Ki T_c x_k + (Kp + Ki T_c) e_k (so value/e = Kp + Ki T_c z/(z−1)).

Robust performance (Zhou, Doyle & Glover 1996, Thm 11.9 / Skogestad & Postlethwaite §8.10): with
the performance block Δ_p (1×2 full complex: z_p, z_u → d) appended to Δ, sup_ω μ(M(e^{jωT}))
< 1 iff the loop is robustly stable and ‖[W_p y; W_u u]/d‖∞ < 1 for every plant in the set.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from robust_pi.mu.blocks import BlockStructure
from robust_pi.synthesis.plant import PartitionedPlant
from robust_pi.tuning.loop import UncertainLoop
from robust_pi.tuning.weights import TransferWeight


DELTA_PREFIX = "delta:"     # channel-name prefix of the uncertainty channels w_Δ / z_Δ


@dataclass(frozen=True, kw_only=True)
class GeneralisedPlant:
    """The heading loop's partitioned plant with its Δ structure, at dt = period.

    ``plant`` is synthesis/'s partitioned plant (one plant type for the project) with named channels:
    w = [delta:w0, …; d], u = [u], z = [delta:z0, …; z_p; z_u], y = [e]. The uncertainty channels are
    the ones named with ``DELTA_PREFIX``; ``blk_uncertainty`` is their mussv BLK list.
    """

    plant: PartitionedPlant
    blk_uncertainty: tuple[tuple[int, int], ...]
    period: float

    @property
    def system(self) -> control.StateSpace:
        """G as a python-control StateSpace: inputs [w; u], outputs [z; y] (named)."""
        P = self.plant
        return control.ss(P.A, np.hstack([P.B1, P.B2]), np.vstack([P.C1, P.C2]),
                          np.block([[P.D11, P.D12], [P.D21, P.D22]]), self.period,
                          inputs=list(P.w_names + P.u_names), outputs=list(P.z_names + P.y_names))

    @property
    def delta_inputs(self) -> list[int]:
        """Indices of the w_Δ channels among w (by name)."""
        return [i for i, name in enumerate(self.plant.w_names) if name.startswith(DELTA_PREFIX)]

    @property
    def delta_outputs(self) -> list[int]:
        """Indices of the z_Δ channels among z (by name)."""
        return [i for i, name in enumerate(self.plant.z_names) if name.startswith(DELTA_PREFIX)]

    def uncertainty_part(self, M: np.ndarray) -> np.ndarray:
        """The z_Δ ← w_Δ part of closed-loop data whose last two axes are (z, w)."""
        return M[..., self.delta_outputs, :][..., self.delta_inputs]

    @property
    def blk_robust_performance(self) -> tuple[tuple[int, int], ...]:
        """Uncertainty blocks plus the 1×2 full complex performance block [1, 2]."""
        return self.blk_uncertainty + ((1, 2),)

    def blocks(self, performance: bool) -> BlockStructure:
        blk = self.blk_robust_performance if performance else self.blk_uncertainty
        return BlockStructure.from_blk([list(b) for b in blk])


def build_generalised_plant(loop: UncertainLoop, w_p: TransferWeight, w_u: TransferWeight,
                            uncertainty_scale: float = 1.0) -> GeneralisedPlant:
    """Wire the uncertain loop and the weights by signal names (python-control ``interconnect``)."""
    T = loop.period
    n_wd, n_zd = loop.n_delta
    w = [f"{DELTA_PREFIX}w{i}" for i in range(n_wd)]
    z = [f"{DELTA_PREFIX}z{i}" for i in range(n_zd)]
    lft = _scaled(loop, uncertainty_scale)
    plant = control.ss(lft.A, lft.B, lft.C, lft.D, T, inputs=w + ["v"], outputs=z + ["y"], name="plant")
    junction = control.summing_junction(inputs=["u", "d"], output="v", dt=T, name="sum")
    wp = _named(w_p.discrete(T), "y", "zp", "Wp")
    wu = _named(w_u.discrete(T), "u", "zu", "Wu")
    feed = control.ss([], [], [], [[1.0]], T, inputs="y", outputs="e", name="meas")
    system = control.interconnect([plant, junction, wp, wu, feed], inplist=w + ["d", "u"],
                                  outlist=z + ["zp", "zu", "e"], dt=T)
    plant = PartitionedPlant.from_statespace(system, nw=n_wd + 1, nz=n_zd + 2, w_names=tuple(w) + ("d",),
                                             u_names=("u",), z_names=tuple(z) + ("zp", "zu"), y_names=("e",))
    return GeneralisedPlant(plant=plant, blk_uncertainty=tuple(loop.blk), period=T)


def pi_controller(kp: float, ki: float, period: float) -> control.StateSpace:
    """u = −(Kp + Ki T/(1 − z⁻¹)) e as a one-state discrete system (input e, output u)."""
    return control.ss([[1.0]], [[1.0]], [[-ki * period]], [[-(kp + ki * period)]], period)


def closed_loop(gp: GeneralisedPlant, kp: float, ki: float) -> control.StateSpace:
    """M = F_l(G, K): inputs [w_Δ; d], outputs [z_Δ; z_p; z_u]; K = the PI (state appended last)."""
    return lower_lft(gp.system, pi_controller(kp, ki, gp.period), n_meas=1, n_ctrl=1)


def lower_lft(G: control.StateSpace, K: control.StateSpace, *, n_meas: int, n_ctrl: int) -> control.StateSpace:
    """F_l(G, K) for state-space G, K with the last n_ctrl inputs / n_meas outputs of G closed."""
    A, B, C, D = (np.asarray(x, dtype=float) for x in (G.A, G.B, G.C, G.D))
    Ak, Bk, Ck, Dk = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (K.A, K.B, K.C, K.D))
    nu, ny = n_ctrl, n_meas
    B1, B2, C1, C2 = B[:, :-nu], B[:, -nu:], C[:-ny, :], C[-ny:, :]
    D11, D12, D21, D22 = D[:-ny, :-nu], D[:-ny, -nu:], D[-ny:, :-nu], D[-ny:, -nu:]
    R = np.linalg.inv(np.eye(ny) - D22 @ Dk)                  # y = R (C2 x + D21 w + D22 Ck xk)
    y_x, y_xk, y_w = R @ C2, R @ D22 @ Ck, R @ D21
    u_x, u_xk, u_w = Dk @ y_x, Ck + Dk @ y_xk, Dk @ y_w
    Acl = np.block([[A + B2 @ u_x, B2 @ u_xk], [Bk @ y_x, Ak + Bk @ y_xk]])
    Bcl = np.vstack([B1 + B2 @ u_w, Bk @ y_w])
    Ccl = np.hstack([C1 + D12 @ u_x, D12 @ u_xk])
    Dcl = D11 + D12 @ u_w
    return control.ss(Acl, Bcl, Ccl, Dcl, G.dt)


def _named(sys: control.StateSpace, inp: str, out: str, name: str) -> control.StateSpace:
    return control.ss(sys.A, sys.B, sys.C, sys.D, sys.dt, inputs=inp, outputs=out, name=name)


def _scaled(loop: UncertainLoop, scale: float) -> control.StateSpace:
    """Scale the z rows of the complex (unmodelled-dynamics) blocks by ``scale`` (W_m → scale·W_m)."""
    if scale == 1.0:
        return loop.lft
    structure = loop.blocks
    C, D = np.array(loop.lft.C, dtype=float), np.array(loop.lft.D, dtype=float)
    for block, rows in zip(structure.blocks, structure.row_slices()):
        if block.kind != "real":
            C[rows, :] *= scale
            D[rows, :] *= scale
    return control.ss(loop.lft.A, loop.lft.B, C, D, loop.lft.dt)
