r"""The gain-schedule table of ``robust-pi/gains@1`` (``kind = "scheduled"``): format, reader, evaluation.

Document (docs/formats.md §gains-schedule; every key below, no others)::

    {"schema": "robust-pi/gains@1", "kind": "scheduled",
     "axes": {"e_y": [0.0, 0.1, 0.5],      # breakpoints of |e_y|, rad: >= 0, strictly increasing, non-empty
              "de_y": [0.0, 0.002]},       # breakpoints of |Δe_y| = |e_k − e_{k−1}|, rad per control period
     "kp": [[...], [...], [...]],          # 1/s, one row per e_y breakpoint, one column per de_y breakpoint, > 0
     "ki": [[...], [...], [...]],          # 1/s^2, same shape, >= 0 (the per-sample gain is ki T_c)
     "control_period": 0.005,              # s, required (Δe_y is per period); must equal the scenario's
     "form": "incremental",                # optional; the only form
     "interpolation": "bilinear-clamped",  # optional; the only interpolation
     "units": {"kp": "1/s", "ki": "1/s^2", "e_y": "rad", "de_y": "rad"},   # optional; if given, exactly these
     "mu_peak": [[...]], "margin": [[...]],   # optional, per node, same shape, finite >= 0
     "certificate": "certificate.json", "provenance": {...}}                # optional, as for fixed gains

The gains are given at the grid nodes (e_y[i], de_y[j]); between nodes the run-time controller
interpolates bilinearly and outside the grid it holds the border value (``robust_pi.model.heading_law``).
A node is a "cell" of ``gains.csv`` (one row each). Errors name the file and the key path, e.g.
``axes.e_y`` or ``kp[1][2]`` (exit 2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from robust_pi.errors import BadInputError
from robust_pi.export.gains_reader import check_provenance
from robust_pi.io.jsonio import check_keys, check_schema, load_json
from robust_pi.model.heading_law import scheduled_gains

KIND = "scheduled"
TOP_KEYS = ("schema", "kind", "axes", "kp", "ki", "control_period", "form", "interpolation", "units", "mu_peak",
            "margin", "certificate", "provenance")
REQUIRED = ("schema", "kind", "axes", "kp", "ki", "control_period")
AXES = ("e_y", "de_y")
UNITS = {"kp": "1/s", "ki": "1/s^2", "e_y": "rad", "de_y": "rad"}
INTERPOLATION = "bilinear-clamped"


@dataclass(frozen=True, kw_only=True)
class ScheduleTable:
    """Breakpoints (rad; |Δe_y| per control period) and node gains Kp (1/s), Ki (1/s^2)."""

    e_breakpoints: np.ndarray    #: shape (m,)
    de_breakpoints: np.ndarray   #: shape (n,)
    kp: np.ndarray               #: shape (m, n)
    ki: np.ndarray               #: shape (m, n)
    control_period: float
    source: str = ""

    def gains(self, e_abs: float, de_abs: float) -> tuple[float, float]:
        """(Kp, Ki) at (|e_y|, |Δe_y|), exactly as the run-time controller evaluates them."""
        return scheduled_gains(float(e_abs), float(de_abs), self.e_breakpoints, self.de_breakpoints, self.kp, self.ki)

    @property
    def shape(self) -> tuple[int, int]:
        return self.kp.shape


def read_schedule(path: str | Path, *, control_period: float) -> ScheduleTable:
    """Validate a scheduled gains@1 file; ``BadInputError`` names the file and key."""
    source = str(path)
    return schedule_from_document(load_json(path), source=source, control_period=control_period)


def schedule_from_document(document: dict, *, source: str, control_period: float | None) -> ScheduleTable:
    """The table of an already parsed document (``control_period`` None: not compared with a scenario)."""
    check_schema(document, "gains", (1,), source)
    kind = document.get("kind")
    if kind != KIND:
        raise BadInputError(f"expected kind {KIND!r}, got {kind!r}", source=source, key="kind")
    check_keys(document, TOP_KEYS, REQUIRED, source)
    axes = document["axes"]
    if not isinstance(axes, dict):
        raise BadInputError("expected an object with e_y and de_y breakpoints", source=source, key="axes")
    check_keys(axes, AXES, AXES, source, "axes")
    e_bp = _breakpoints(axes["e_y"], source, "axes.e_y")
    de_bp = _breakpoints(axes["de_y"], source, "axes.de_y")
    shape = (e_bp.size, de_bp.size)
    kp = _grid(document["kp"], shape, source, "kp", positive=True)
    ki = _grid(document["ki"], shape, source, "ki", positive=False)
    for key in ("mu_peak", "margin"):
        if key in document:
            _grid(document[key], shape, source, key, positive=False)
    period = _period(document, source, control_period)
    _optional_fields(document, source)
    return ScheduleTable(e_breakpoints=e_bp, de_breakpoints=de_bp, kp=kp, ki=ki, control_period=period, source=source)


def _finite(value: object, source: str, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise BadInputError(f"expected a finite number, got {value!r}", source=source, key=key)
    return float(value)


def _breakpoints(value: object, source: str, key: str) -> np.ndarray:
    if not isinstance(value, list) or not value:
        raise BadInputError("expected a non-empty list of breakpoints", source=source, key=key)
    points = [_finite(v, source, f"{key}[{i}]") for i, v in enumerate(value)]
    if points[0] < 0.0:
        raise BadInputError(f"breakpoints of an absolute value must be >= 0, got {points[0]!r}", source=source,
                            key=f"{key}[0]")
    for i in range(1, len(points)):
        if not points[i] > points[i - 1]:
            raise BadInputError(f"breakpoints must be strictly increasing: {points[i - 1]!r} then {points[i]!r}",
                                source=source, key=f"{key}[{i}]")
    return np.array(points, dtype=float)


def _grid(value: object, shape: tuple[int, int], source: str, key: str, *, positive: bool) -> np.ndarray:
    if not isinstance(value, list) or len(value) != shape[0]:
        raise BadInputError(f"expected {shape[0]} rows (one per e_y breakpoint)", source=source, key=key)
    out = np.empty(shape)
    for i, row in enumerate(value):
        if not isinstance(row, list) or len(row) != shape[1]:
            raise BadInputError(f"expected {shape[1]} entries (one per de_y breakpoint)", source=source,
                                key=f"{key}[{i}]")
        for j, entry in enumerate(row):
            x = _finite(entry, source, f"{key}[{i}][{j}]")
            if x < 0 or (positive and x == 0):
                raise BadInputError(f"must be {'> 0' if positive else '>= 0'}, got {x!r}", source=source,
                                    key=f"{key}[{i}][{j}]")
            out[i, j] = x
    return out


def _period(document: dict, source: str, control_period: float | None) -> float:
    period = _finite(document["control_period"], source, "control_period")
    if period <= 0:
        raise BadInputError(f"must be > 0, got {period!r}", source=source, key="control_period")
    if control_period is not None and abs(period - control_period) > 1e-12 * control_period:
        raise BadInputError(f"the schedule is for T = {period:g} s but the scenario's control period is "
                            f"{control_period:g} s", source=source, key="control_period")
    return period


def _optional_fields(document: dict, source: str) -> None:
    if "form" in document and document["form"] != "incremental":
        raise BadInputError(f"expected 'incremental' (study eq. 8), got {document['form']!r}", source=source, key="form")
    if "interpolation" in document and document["interpolation"] != INTERPOLATION:
        raise BadInputError(f"expected {INTERPOLATION!r}, got {document['interpolation']!r}", source=source,
                            key="interpolation")
    if "units" in document and document["units"] != UNITS:
        raise BadInputError(f"expected {UNITS}, got {document['units']!r}", source=source, key="units")
    if "certificate" in document and not isinstance(document["certificate"], str):
        raise BadInputError("expected a file name (string)", source=source, key="certificate")
    check_provenance(document, source)


def read_controller_gains(path: str | Path, *, control_period: float):
    """A gains@1 file of either kind: ``FixedGains`` (kind ``"fixed"``, gains_reader.read_gains) or
    ``ScheduleTable`` (kind ``"scheduled"``); each reader validates every key of its kind."""
    from robust_pi.export.gains_reader import read_gains

    document = load_json(path)
    check_schema(document, "gains", (1,), str(path))
    if document.get("kind") == KIND:
        return schedule_from_document(document, source=str(path), control_period=control_period)
    return read_gains(path, control_period=control_period)
