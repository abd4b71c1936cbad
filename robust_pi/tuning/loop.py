"""The uncertain heading plant as tuning consumes it: a discrete LFT with named Δ channels.

::

        ┌────────── Δ = diag(δ_1 I, …, Δ_c) ◄─────────┐
        │ w_Δ                                          │ z_Δ
        └──►┌──────────────────────────────┐───────────┘
     u ────►│   lft (dt = period)           │────► y   (measured yaw, rad)
            └──────────────────────────────┘

``lft`` has inputs [w_Δ; u] and outputs [z_Δ; y]; the plant is the upper LFT F_u(lft, Δ)
(Zhou, Doyle & Glover 1996, §10.1). ``blk`` is the mussv BLK list of Δ (docs/formats.md §mu-problem); u is the
yaw-rate correction (rad/s). ``corners`` are the plants at the vertices of the real parameter box
with Δ_c = 0 (for the multi-model objective), ``nominal`` the plant at δ = 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from robust_pi.mu.blocks import BlockStructure
from robust_pi.uncertain.plant.discrete import discretise


@dataclass(frozen=True, kw_only=True)
class UncertainLoop:
    lft: control.StateSpace
    blk: tuple[tuple[int, int], ...]
    names: tuple[str, ...]
    corners: tuple[control.StateSpace, ...]
    nominal: control.StateSpace
    period: float
    cover: object = None    # the discrete weight's CoverProof (robust_pi.uncertain.weighting.cover), None if not given
    description: dict | None = None   # robust_pi.uncertain.summary.discrete_summary of the plant (plain data)
    evidence: dict | None = None      # robust_pi.uncertain.summary.identification_evidence (plain data)

    @property
    def blocks(self) -> BlockStructure:
        return BlockStructure.from_blk([list(b) for b in self.blk])

    @property
    def n_delta(self) -> tuple[int, int]:
        """(number of w_Δ inputs, number of z_Δ outputs) = Δ's shape (Σm, Σn)."""
        return self.blocks.delta_shape


def close_upper(lft: control.StateSpace, delta: np.ndarray) -> control.StateSpace:
    """F_u(lft, Δ) for a constant real Δ (shape Σm × Σn): w_Δ = Δ z_Δ eliminated exactly."""
    m, n = delta.shape
    A, B, C, D = (np.asarray(x, dtype=float) for x in (lft.A, lft.B, lft.C, lft.D))
    B1, B2, C1, C2 = B[:, :m], B[:, m:], C[:n, :], C[n:, :]
    D11, D12, D21, D22 = D[:n, :m], D[:n, m:], D[n:, :m], D[n:, m:]
    F = np.linalg.solve(np.eye(m) - delta @ D11, delta)       # w = F (C1 x + D12 u)
    return control.ss(A + B1 @ F @ C1, B2 + B1 @ F @ D12, C2 + D21 @ F @ C1, D22 + D21 @ F @ D12, lft.dt)


def uncertain_loop(disc, *, evidence: dict | None = None) -> UncertainLoop:
    """The ``UncertainLoop`` of a robust_pi.uncertain ``DiscreteUncertainHeadingPlant`` (period ``disc.Tc``).

    The Δ channels are named by ``disc.delta_names`` (one name per channel, repeated over a
    block's channels); the corners and nominal are closed from the same discrete LFT so that every
    model tuning sees comes from one realisation. ``evidence``: what the identified set rests on
    (robust_pi.uncertain.summary.identification_evidence), handed on to the certificate.
    """
    from robust_pi.uncertain.summary import discrete_summary

    lft = disc.lft()
    blk = tuple(tuple(int(v) for v in b) for b in disc.blocks)
    structure = BlockStructure.from_blk([list(b) for b in blk])
    corners = tuple(close_upper(lft, _corner_delta(structure, signs)) for signs in _corner_signs(structure))
    nominal = close_upper(lft, np.zeros(structure.delta_shape))
    return UncertainLoop(lft=lft, blk=blk, names=block_names(disc.delta_names, structure),
                         corners=corners, nominal=nominal, period=float(disc.Tc), cover=disc.cover,
                         description=disc.summary() if hasattr(disc, "summary") else discrete_summary(disc),
                         evidence=evidence)


def adapt_uncertain_plant(plant, period: float, **options) -> UncertainLoop:
    """``uncertain_loop`` of a continuous ``UncertainHeadingPlant`` discretised at ``period``."""
    return uncertain_loop(discretise(plant, period, **options))


def block_names(channel_names: tuple[str, ...], structure: BlockStructure) -> tuple[str, ...]:
    """One name per Δ block: the name of the block's first input channel."""
    names, at = [], 0
    for block in structure.blocks:
        names.append(channel_names[at])
        at += block.cols
    return tuple(names)


def _corner_signs(structure: BlockStructure):
    import itertools

    n_real = sum(b.kind == "real" for b in structure.blocks)
    return itertools.product((-1.0, 1.0), repeat=n_real)


def _corner_delta(structure: BlockStructure, signs) -> np.ndarray:
    it = iter(signs)
    values = [next(it) if b.kind == "real" else (0.0 if b.kind == "complex" else np.zeros((b.rows, b.cols)))
              for b in structure.blocks]
    return structure.assemble_delta(values).real
