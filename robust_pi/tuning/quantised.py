"""The certificate re-checked for the gains the firmware really runs.

The firmware does not run the certified (Kp, Ki): the float build stores them as IEEE single
precision, the fixed-point build as Q16.16 numbers Kp_q = round(Kp 2^16) / 2^16 and
(Ki T)_q = round(Ki T 2^16) / 2^16 (export/c_fixed.py, export/q16_model.py). The certificate's
proof is a set of strict matrix inequalities about one closed loop M(Kp, Ki); the same scalings,
Lyapunov and KYP matrices prove the loop with the quantised gains when the inequalities still
hold for *its* matrices, which the exact checker decides (certificate/check/certificate.py,
``check_certificate_on``). The quantised loop is built by the same code path as the certified one
(``pipeline.closed_loop_matrices``); that path is first shown to reproduce the certificate's
stored closed loop bit for bit, so the re-check is about the certificate's own plant and weights.

A gain schedule's guarantee is per frozen node (robust_pi.schedule_design.cells): each distinct node
gain pair with a certificate is re-checked the same way, on the loop with the gains the generated
table stores at that node (float32 Kp and Ki T, or their Q16.16 values: robust_pi.export.c_schedule),
so each frozen-point claim holds for the exported node. Between nodes the interpolated gains are
covered by no certificate, exported or not (robust_pi.schedule_design.certificate_doc.SCOPE).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robust_pi.certificate.check.certificate import CheckReport, check_certificate_on
from robust_pi.errors import BadInputError
from robust_pi.tuning.pipeline import TuneProblem, closed_loop_matrices

Q16 = 2.0 ** 16


@dataclass(frozen=True, kw_only=True)
class QuantisedCheck:
    """The gains the firmware runs, and the certificate's proof checked exactly on their loop."""

    representation: str          # "float32" or "q16.16"
    kp: float                    # 1/s
    ki: float                    # 1/s^2 (Ki T)_q / T for Q16.16
    report: CheckReport


def firmware_gains(kp: float, ki: float, period: float, representation: str) -> tuple[float, float]:
    """(Kp, Ki) as the firmware represents them (module docstring)."""
    if representation == "float32":
        return float(np.float32(kp)), float(np.float32(ki))
    if representation == "q16.16":
        return round(kp * Q16) / Q16, round(ki * period * Q16) / Q16 / period
    raise ValueError(f"unknown representation {representation!r}")


def recheck_quantised(problem: TuneProblem, certificate: dict, representation: str, *,
                      source: str = "<certificate>", gains: tuple[float, float] | None = None) -> QuantisedCheck:
    """``check_certificate_on`` the closed loop with the firmware's gains (module docstring).

    ``gains``: the (Kp, Ki) the firmware runs when the caller knows them (a schedule's node as the
    generated table stores it); default ``firmware_gains`` of the certificate's gains.
    BadInputError if the certificate names no fixed gains, or if its stored closed loop is not the
    one ``problem`` builds for those gains (another scenario, formulation or plant).
    """
    controller = certificate.get("system", {}).get("controller") or {}
    if controller.get("kind") != "fixed":
        raise BadInputError("the certificate names no fixed gains to quantise", source=source,
                            key="system.controller")
    kp, ki = float(controller["kp"]), float(controller["ki"])
    stored = [np.asarray(certificate["system"][k], dtype=float) for k in "ABCD"]
    rebuilt = closed_loop_matrices(problem, kp, ki)
    if any(a.shape != b.shape or not np.array_equal(a, b) for a, b in zip(rebuilt, stored)):
        raise BadInputError("the certificate's closed loop is not the one this scenario and formulation build "
                            "for its gains (another plant, weights or version)", source=source, key="system")
    kp_q, ki_q = firmware_gains(kp, ki, problem.gp.period, representation) if gains is None else gains
    report = check_certificate_on(certificate, closed_loop_matrices(problem, kp_q, ki_q), source)
    return QuantisedCheck(representation=representation, kp=kp_q, ki=ki_q, report=report)


@dataclass(frozen=True, kw_only=True)
class NodeCheck:
    """One distinct gain pair of a schedule: its nodes, the table's and the exported gains, and the
    re-check of its frozen-point certificate (``report`` None: the pair has no certificate, ``reason``)."""

    nodes: tuple[tuple[int, int], ...]
    table: tuple[float, float]            # (Kp 1/s, Ki 1/s^2) of the node table
    kp: float                             # as the generated C stores it, 1/s
    ki: float                             # (Ki T)_exported / T, 1/s^2
    certificate: str | None
    report: CheckReport | None
    reason: str | None = None


@dataclass(frozen=True, kw_only=True)
class ScheduleQuantisedCheck:
    """Every certified node's frozen-point certificate checked exactly on the loop with its exported gains."""

    representation: str
    nodes: tuple[NodeCheck, ...]

    @property
    def valid(self) -> bool:
        return all(n.report.valid for n in self.nodes if n.report is not None)

    def failed(self) -> tuple[NodeCheck, ...]:
        return tuple(n for n in self.nodes if n.report is not None and not n.report.valid)


def recheck_schedule_quantised(problem: TuneProblem, pairs, exported, representation: str) -> ScheduleQuantisedCheck:
    """Re-check each certified node pair (module docstring, per frozen node).

    ``pairs``: (nodes, (Kp, Ki) of the table, certificate document or None, its source, reason when
    None); ``exported(i, j)``: the (Kp, Ki) the generated C stores at node (i, j). The nodes of one
    pair hold the same table gains, so they hold the same exported gains; that is checked, as is the
    certificate's being about the table's gains (BadInputError otherwise, naming the certificate).
    """
    out = []
    for nodes, table, document, source, reason in pairs:
        gains = {exported(i, j) for i, j in nodes}
        if len(gains) != 1:
            raise BadInputError(f"nodes {[list(n) for n in nodes]} share table gains but not exported ones",
                                source=source, key="nodes")
        kp_q, ki_q = gains.pop()
        if document is None:
            out.append(NodeCheck(nodes=tuple(nodes), table=table, kp=kp_q, ki=ki_q, certificate=None, report=None,
                                 reason=reason))
            continue
        controller = document.get("system", {}).get("controller") or {}
        if (controller.get("kp"), controller.get("ki")) != table:
            raise BadInputError(f"the certificate is about Kp = {controller.get('kp')!r}, Ki = {controller.get('ki')!r}, "
                                f"not the node table's {table[0]!r}, {table[1]!r} at {[list(n) for n in nodes]}",
                                source=source, key="system.controller")
        check = recheck_quantised(problem, document, representation, source=source, gains=(kp_q, ki_q))
        out.append(NodeCheck(nodes=tuple(nodes), table=table, kp=kp_q, ki=ki_q, certificate=source,
                             report=check.report))
    return ScheduleQuantisedCheck(representation=representation, nodes=tuple(out))
