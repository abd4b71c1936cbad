r"""The schedule's certificate summary ``robust-pi/schedule-certificate@1`` (docs/formats.md §schedule-certificate).

It proves nothing by itself: it lists, per distinct node gain pair, the nodes holding it, the grid μ
upper bound, whether a frozen-point certificate was proven (then the file ``certificates/...`` holds
the proof, re-checkable with ``robust-pi check``) or why not, and states the scope in words: only
frozen-point guarantees hold over the identified set; for the loop while the gains move only the
``hull`` entry (hull.py: quadratic stability for the nominal plant, and for every plant of the
identified real-parameter box with the unmodelled-dynamics block at 0, within the hull of the table's
gains) is claimed, and the large-signal regime is validated by
simulation only.
"""

from __future__ import annotations

import math

SCHEMA = "robust-pi/schedule-certificate@1"
SCOPE = ("over the identified set, frozen-point guarantees only: each proven node's certificate is about the loop with the gains "
         "held at that node (robust performance over the identified small-signal uncertain set, every "
         "frequency, exact re-check). No certificate covers the scheduled loop while the gains move between "
         "nodes over the whole identified set: the \"hull\" entry says what is proven under arbitrarily fast gain "
         "changes within the hull of the table's gains for the nominal plant and for every plant of the identified "
         "real-parameter box, both with the unmodelled-dynamics block at zero (that block is never covered while "
         "the gains move). Nothing covers the large-signal regime of the nodes (output clamp, PWM saturation, traction limit): those are validated "
         "by simulation on the nonlinear slip plant only.")


def certificate_name(verdict) -> str:
    i, j = verdict.nodes[0]
    return f"certificates/node-{i}-{j}.json"


def _number(x):
    return None if x is None or not math.isfinite(x) else float(x)


def schedule_certificate(verdicts, sectors, *, goal: float, provenance: dict) -> dict:
    """The summary document (module docstring); ``sectors`` a sector.NodeSectors."""
    proven = [v for v in verdicts if v.proven]
    nodes_total = sum(len(v.nodes) for v in verdicts)
    nodes_proven = sum(len(v.nodes) for v in proven)
    return {
        "schema": SCHEMA,
        "scope": SCOPE,
        "goal": float(goal),
        "summary": f"{nodes_proven} of {nodes_total} nodes ({len(proven)} of {len(verdicts)} distinct gain pairs) "
                   f"proven at their frozen point",
        "nodes": [{"kp": v.kp, "ki": v.ki, "nodes": [list(n) for n in v.nodes], "mu_grid": _number(v.mu_grid),
                   "proven": v.proven, "beta": _number(v.beta), "reason": v.reason,
                   "certificate": certificate_name(v) if v.proven else None} for v in verdicts],
        "sector": {"frequency": sectors.frequency, "plants": list(sectors.plants),
                   "amplitude": sectors.amplitude.tolist(), "lo": sectors.lo.tolist(), "hi": sectors.hi.tolist()},
        "provenance": provenance,
    }
