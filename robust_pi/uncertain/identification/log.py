"""Reading a recorded heading log: time, applied yaw-rate correction, measured yaw (docs/identify.md).

Two layouts are accepted, told apart by their header:

* the **minimal log**: columns ``t_s`` (s), ``correction_rad_s`` (the yaw-rate correction u the
  firmware applied from that instant, rad/s) and ``yaw_deg`` (the yaw the firmware measured at
  that instant, deg); an optional ``run`` column separates runs (a run is a maximal block of
  consecutive rows with the same value). Other columns are ignored.
* ``simulate``'s **traces.csv** (robust_pi.validation.tables.TRACE_COLUMNS): ``t_s``,
  ``heading_output_rad_s`` (u), ``heading_measured_deg`` (yaw); a run is a block of rows with the
  same (``manoeuvre``, ``run``). Its ``heading_saturated`` and ``pwm_saturated`` flags are kept.

Row k pairs u_k with yaw_k measured at t_k *before* u_k takes effect (the convention of
robust_pi.model.experiments). Every run must start at rest (no correction held before its first
row) and be sampled at the scenario's control period: each interval within ``PERIOD_TOLERANCE``
of it. Bad input is ``BadInputError`` naming the file, the line (1-based, header = line 1) and
the column; nothing is written.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from robust_pi.errors import BadInputError
from robust_pi.io.digest import sha256_bytes

MINIMAL = ("t_s", "correction_rad_s", "yaw_deg")
TRACES = ("t_s", "heading_output_rad_s", "heading_measured_deg")
#: relative deviation of a sampling interval from the control period that is refused (a missed
#: sample is +100 %; timestamp jitter of a 5 ms interrupt logged in ms stays well inside 20 %)
PERIOD_TOLERANCE = 0.2
#: shortest run, s: the step-fit window of identify.py (0.3 s) plus a settling margin
MIN_DURATION = 0.5


@dataclass(frozen=True, kw_only=True)
class LogRun:
    """One run: samples at t (s), correction u (rad/s), measured yaw (rad, unwrapped)."""

    label: str
    first_line: int
    t: np.ndarray
    u: np.ndarray
    yaw: np.ndarray
    heading_saturated: np.ndarray | None = None
    pwm_saturated: np.ndarray | None = None


@dataclass(frozen=True, kw_only=True)
class HeadingLog:
    path: str
    sha256: str
    layout: str               # "minimal" or "traces"
    period: float
    runs: tuple[LogRun, ...]


def _number(text: str, source: str, line: int, column: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise BadInputError(f"line {line}, column {column}: expected a number, got {text!r}", source=source) from None
    if not math.isfinite(value):
        raise BadInputError(f"line {line}, column {column}: expected a finite number, got {text!r}", source=source)
    return value


def _layout(header: list[str], source: str) -> tuple[str, tuple[str, str, str], tuple[str, ...]]:
    names = set(header)
    if set(TRACES) <= names:
        return "traces", TRACES, tuple(c for c in ("manoeuvre", "run") if c in names)
    missing = [c for c in MINIMAL if c not in names]
    if missing:
        raise BadInputError(f"line 1: missing column {missing[0]!r} (a log needs {', '.join(MINIMAL)} [, run], "
                            f"or simulate's traces.csv columns {', '.join(TRACES)})", source=source)
    return "minimal", MINIMAL, ("run",) if "run" in names else ()


def _check_run(run: LogRun, period: float, source: str) -> None:
    dt = np.diff(run.t)
    bad = np.flatnonzero(dt <= 0)
    if bad.size:
        raise BadInputError(f"line {run.first_line + bad[0] + 1}, column t_s: time does not increase "
                            f"({run.t[bad[0]]:g} then {run.t[bad[0] + 1]:g} s)", source=source)
    off = np.flatnonzero(np.abs(dt - period) > PERIOD_TOLERANCE * period)
    if off.size:
        i = off[0]
        raise BadInputError(f"line {run.first_line + i + 1}, column t_s: sampling interval {dt[i] * 1e3:.4g} ms, the "
                            f"scenario's control period is {period * 1e3:.4g} ms (tolerance {PERIOD_TOLERANCE:.0%}); "
                            "log every control period", source=source)
    if run.t[-1] - run.t[0] < MIN_DURATION:
        raise BadInputError(f"line {run.first_line}: run {run.label!r} lasts {run.t[-1] - run.t[0]:.3g} s, "
                            f"at least {MIN_DURATION} s are needed", source=source)
    if not np.any(run.u != 0.0):
        raise BadInputError(f"line {run.first_line}: run {run.label!r} has no excitation (the correction is 0 "
                            "throughout)", source=source)


def parse_log(data: bytes, source: str, period: float) -> HeadingLog:
    """The runs of a log's bytes (module docstring), validated against the control ``period`` (s)."""
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise BadInputError(f"not UTF-8 text ({exc.reason} at byte {exc.start})", source=source) from None
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        raise BadInputError("line 1: empty file (no header)", source=source)
    header = [h.strip() for h in rows[0]]
    layout, (tc, uc, yc), keys = _layout(header, source)
    col = {name: header.index(name) for name in (tc, uc, yc, *keys)}
    flags = {f: header.index(f) for f in ("heading_saturated", "pwm_saturated") if layout == "traces" and f in header}
    groups: list[tuple[tuple, int, list]] = []
    for n, row in enumerate(rows[1:], start=2):
        if not row or all(not cell.strip() for cell in row):
            continue
        if len(row) != len(header):
            raise BadInputError(f"line {n}: {len(row)} fields, the header has {len(header)}", source=source)
        key = tuple(row[col[k]].strip() for k in keys)
        values = [_number(row[col[c]].strip(), source, n, c) for c in (tc, uc, yc)]
        values += [_number(row[i].strip(), source, n, f) for f, i in flags.items()]
        if not groups or groups[-1][0] != key:
            groups.append((key, n, []))
        groups[-1][2].append(values)
    if not groups:
        raise BadInputError("line 2: no data rows", source=source)
    runs = []
    for key, first, values in groups:
        a = np.asarray(values, dtype=float)
        extra = {f: a[:, 3 + i] != 0 for i, f in enumerate(flags)}
        run = LogRun(label=" ".join(key) if key else "run 0", first_line=first, t=a[:, 0], u=a[:, 1],
                     yaw=np.unwrap(np.radians(a[:, 2])), **extra)
        _check_run(run, period, source)
        runs.append(run)
    return HeadingLog(path=source, sha256=sha256_bytes(data), layout=layout, period=float(period), runs=tuple(runs))


def read_log(path: str | Path, period: float) -> HeadingLog:
    """``parse_log`` of a file; an unreadable file is ``BadInputError`` naming it."""
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise BadInputError(f"cannot read file ({exc.strerror})", source=str(path)) from None
    return parse_log(data, str(path), period)
