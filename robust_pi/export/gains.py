"""robust-pi/gains@1 for fixed gains or a schedule table, and gains.csv (one row per cell).

Deterministic: no timestamps; floats as Python reprs (shortest round-trip); keys sorted by
``dumps_json``. Fields (docs/formats.md §gains): kind "fixed", kp (1/s), ki (1/s^2),
control_period (s), form "incremental" (value_k = value_{k−1} + Kp Δe_k + Ki T e_k, yaw-rate
correction = −value), mu_peak (μ upper bound on the design grid) and margin (1/β of the certificate; absent when
nothing was certified) for the single cell, provenance, certificate file name. A schedule
(kind "scheduled", ``schedule_document``) has the format of ``robust_pi.export.schedule``.
gains.csv (docs/formats.md §gains-csv) has only the columns that apply to the document.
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


def schedule_document(*, e_breakpoints, de_breakpoints, kp, ki, period: float, mu_peak=None, margin=None,
                      provenance: dict | None = None, certificate: str | None = None) -> dict:
    """A kind "scheduled" gains@1 document: node gains kp[i][j], ki[i][j] at (|e_y| = e_breakpoints[i] rad,
    |Δe_y| = de_breakpoints[j] rad per period); optional per-node mu_peak and margin (same shape)."""
    doc = {
        "schema": SCHEMA, "kind": "scheduled", "control_period": float(period), "form": "incremental",
        "interpolation": "bilinear-clamped", "units": {"kp": "1/s", "ki": "1/s^2", "e_y": "rad", "de_y": "rad"},
        "axes": {"e_y": [float(x) for x in e_breakpoints], "de_y": [float(x) for x in de_breakpoints]},
        "kp": _rows(kp), "ki": _rows(ki),
        "provenance": {"tool_version": TOOL_VERSION, **(provenance or {})},
    }
    for key, grid in (("mu_peak", mu_peak), ("margin", margin)):
        if grid is not None:
            doc[key] = _rows(grid)
    if certificate is not None:
        doc["certificate"] = certificate
    return doc


def _rows(grid) -> list[list[float]]:
    return [[float(x) for x in row] for row in grid]


def gains_csv(doc: dict) -> str:
    """One row per cell: a fixed PI is one row without schedule coordinates; a schedule has one row per
    grid node (cell = i * len(de_y) + j at |e_y| = axes.e_y[i] rad, |Δe_y| = axes.de_y[j] rad/period).
    Only columns that apply: ``mu_peak`` and ``margin`` only when the document has them (no empty cells)."""
    optional = [k for k in ("mu_peak", "margin") if k in doc]
    if doc["kind"] != "scheduled":
        names = ["kp", "ki", "control_period", *optional]
        return ",".join(names) + "\n" + ",".join(repr(doc[k]) for k in names) + "\n"
    e_bp, de_bp = doc["axes"]["e_y"], doc["axes"]["de_y"]
    lines = [",".join(["cell", "e_y", "de_y", "kp", "ki", "control_period", *optional])]
    for i, e in enumerate(e_bp):
        for j, de in enumerate(de_bp):
            lines.append(",".join([str(i * len(de_bp) + j), repr(e), repr(de), repr(doc["kp"][i][j]),
                                   repr(doc["ki"][i][j]), repr(doc["control_period"]),
                                   *(repr(doc[k][i][j]) for k in optional)]))
    return "\n".join(lines) + "\n"
