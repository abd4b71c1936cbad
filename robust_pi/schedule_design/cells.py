r"""Frozen-point certificates of a gain schedule's nodes.

For each distinct node gain pair (Kp, Ki) the loop is frozen at those gains (the scheduled PI with
the gains held constant is the fixed incremental PI, docs/math.md §incremental-pi) and the tuner's
certificate for fixed gains is attempted (robust_pi.tuning.certify_gains: robust performance over
the identified uncertain set, every frequency, exact re-check), against the formulation's goal:

* nominal loop unstable at the frozen gains → not proven (the poles are given);
* grid upper bound of μ (robust performance, the formulation's weights) ≥ goal → not attempted:
  the set cannot prove the node (not a verdict that the node is unstable);
* otherwise the cover is tried at levels ≤ goal only (certify_gains with ``up_to_goal``: a certificate at
  a higher level would not prove the node; when (1 + headroom)·(grid μ) is above the goal, the goal
  itself is tried); proven when one certifies. The certificate states what it
  is about (the goal and the frozen gains) before its exact check, so the node's certificate file is
  finished inside the job, with one exact check, where it runs in parallel with the others.

What this proves is a property of each frozen node only. A node certificate says nothing about the
loop while the gains move between nodes (a time-varying loop can be unstable though every frozen
point is stable), nor about the large-signal regime the node is meant for (its effective-gain sector,
sector.py, is not in the identified set): for the scheduled loop as a whole only the frozen-point
guarantees of the proven nodes hold, and the nonlinear simulation carries the rest.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robust_pi.tuning.certify_gains import certify_gains
from robust_pi.tuning.nominal import nominal_poles, unstable_words
from robust_pi.tuning.pipeline import grid_mu


@dataclass(frozen=True, kw_only=True)
class NodeVerdict:
    """The frozen-point verdict of one distinct gain pair and the nodes (i, j) that hold it."""

    kp: float
    ki: float
    nodes: tuple[tuple[int, int], ...]
    mu_grid: float | None          #: grid upper bound of μ (None when nominally unstable)
    beta: float | None             #: certified level (None: not proven)
    reason: str                    #: "certified" or why not
    certificate: object | None     #: robust_pi.certificate.Certificate when proven (with goal and gains stated)

    @property
    def proven(self) -> bool:
        return self.certificate is not None and self.beta is not None


def distinct_pairs(kp: np.ndarray, ki: np.ndarray) -> dict[tuple[float, float], list[tuple[int, int]]]:
    """(Kp, Ki) -> the nodes holding it, in row-major order of first appearance."""
    pairs: dict[tuple[float, float], list[tuple[int, int]]] = {}
    for i in range(kp.shape[0]):
        for j in range(kp.shape[1]):
            pairs.setdefault((float(kp[i, j]), float(ki[i, j])), []).append((i, j))
    return pairs


def certify_nodes(problem, kp: np.ndarray, ki: np.ndarray, *, source: dict, log=None) -> tuple[NodeVerdict, ...]:
    """The verdict of every distinct node pair (module docstring), serially in this process."""
    return tuple(certify_pair(problem, p, i, tuple(nodes), source=source, log=log)
                 for (p, i), nodes in distinct_pairs(kp, ki).items())


def certify_pair(problem, p: float, i: float, nodes: tuple[tuple[int, int], ...], *, source: dict,
                 log=None) -> NodeVerdict:
    """The verdict of one distinct gain pair (Kp, Ki) = (p, i) held by ``nodes`` (module docstring): a pure
    function of its arguments, the unit of work an executor runs (robust_pi.schedule_design.jobs)."""
    say = log or (lambda text: None)
    goal = problem.formulation.objective.goal
    poles = nominal_poles(problem, p, i)
    if np.max(np.abs(poles)) >= 1.0:
        return NodeVerdict(kp=p, ki=i, nodes=nodes, mu_grid=None, beta=None, certificate=None,
                           reason=f"nominal loop unstable: {unstable_words(poles, problem.loop.period)}")
    mu = float(np.max(grid_mu(problem, p, i)))
    if mu >= goal:
        return NodeVerdict(kp=p, ki=i, nodes=nodes, mu_grid=mu, beta=None, certificate=None,
                           reason=f"grid upper bound of mu {mu:.4g} >= goal {goal:g}: not provable on this set")
    say(f"certifying node Kp = {p:g}, Ki = {i:g} (grid mu {mu:.4g}) ...")
    result = certify_gains(problem, p, i, mu_grid=mu, source=source, stated=True, up_to_goal=True)
    ok = result.certificate is not None and result.beta <= goal
    return NodeVerdict(kp=p, ki=i, nodes=nodes, mu_grid=mu, beta=result.beta if ok else None,
                       certificate=result.certificate if ok else None,
                       reason="certified" if ok else "; ".join(f"{b:.4g}: {t}" for b, t in result.tried))

