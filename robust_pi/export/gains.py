"""robust-pi/gains@1 for fixed gains, and gains.csv (one row per cell; one cell when fixed).

Deterministic: no timestamps; floats as Python reprs (shortest round-trip); keys sorted by
``dumps_json``. Fields (CONTRACT.md "Gain table"): kind "fixed", kp (1/s), ki (1/s^2),
control_period (s), form "incremental" (value_k = value_{k−1} + Kp Δe_k + Ki T e_k, yaw-rate
correction = −value), mu_peak (μ upper bound on the design grid) and margin (1/β of the certificate; absent when
nothing was certified) for the single cell, provenance, certificate file name.
"""

from __future__ import annotations

from robust_pi import __version__ as TOOL_VERSION
from robust_pi.io.digest import sha256_file

SCHEMA = "robust-pi/gains@1"


def gains_document(*, kp: float, ki: float, period: float, mu_peak: float, certified_beta: float | None,
                   scenario_name: str, scenario_path: str, formulation_name: str,
                   formulation_path: str, seed: int, certificate: str) -> dict:
    doc = {
        "schema": SCHEMA, "kind": "fixed", "kp": float(kp), "ki": float(ki), "control_period": float(period),
        "form": "incremental", "units": {"kp": "1/s", "ki": "1/s^2"}, "mu_peak": float(mu_peak),
        "provenance": {"scenario": scenario_name, "scenario_sha256": sha256_file(scenario_path),
                       "formulation": formulation_name, "formulation_sha256": sha256_file(formulation_path),
                       "tool_version": TOOL_VERSION, "seed": int(seed)},
        "certificate": certificate,
    }
    if certified_beta is not None:
        doc["margin"] = 1.0 / float(certified_beta)       # the certificate's claim.margin
    return doc


def gains_csv(doc: dict) -> str:
    """One row per cell (a fixed table has one cell, with empty schedule coordinates)."""
    margin = repr(doc["margin"]) if "margin" in doc else ""
    return ("cell,e_y,de_y,kp,ki,control_period,mu_peak,margin\n"
            f"0,,,{doc['kp']!r},{doc['ki']!r},{doc['control_period']!r},{doc['mu_peak']!r},{margin}\n")
