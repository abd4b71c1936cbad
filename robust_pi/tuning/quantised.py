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
                      source: str = "<certificate>") -> QuantisedCheck:
    """``check_certificate_on`` the closed loop with the firmware's gains (module docstring).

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
    kp_q, ki_q = firmware_gains(kp, ki, problem.gp.period, representation)
    report = check_certificate_on(certificate, closed_loop_matrices(problem, kp_q, ki_q), source)
    return QuantisedCheck(representation=representation, kp=kp_q, ki=ki_q, report=report)
