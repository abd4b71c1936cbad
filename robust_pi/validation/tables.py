"""CSV outputs of ``simulate``: ``traces.csv`` (time series) and ``runs.csv`` (one row per run).

``traces.csv``: one row per control sample t_k = k T_c of each manoeuvre, for one run per
manoeuvre: the nominal run (``--runs 1``) or the worst run by peak heading deviation (``--runs``
> 1; its index is in column ``run``). Angles in degrees, speeds in SI, duty as a fraction.

``runs.csv``: one row per (manoeuvre, run): the per-run metrics, the ``unstable`` and
``oscillating`` verdicts (0/1) and the run's parameter values (SI; header ``path [unit]``); a run
that has not settled has ``not settled`` in ``settling_time_s``. Numbers are printed with 10 significant digits, so the files are
deterministic for a given seed.
"""

from __future__ import annotations

import csv
import io

import numpy as np

from robust_pi.scenario.manoeuvres import WHEELS
from robust_pi.validation.metrics_doc import FIELDS, worst_run
from robust_pi.validation.runner import ValidationRun

TRACE_COLUMNS = ("manoeuvre", "run", "t_s", "heading_deg", "heading_measured_deg", "heading_setpoint_deg",
                 "yaw_rate_rad_s", "x_m", "y_m", "vx_m_s", "vy_m_s", "heading_output_rad_s",
                 *(f"duty_{w}" for w in WHEELS), "pwm_saturated", "heading_saturated")


def _fmt(value) -> str:
    if isinstance(value, (bool, np.bool_)):
        return str(int(value))
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return f"{float(value):.10g}"


def _settling(value: float):
    return value if np.isfinite(value) else "not settled"


def _csv(header, rows) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    writer.writerows([[_fmt(v) if not isinstance(v, str) else v for v in row] for row in rows])
    return buffer.getvalue()


def trace_rows(name: str, trajectory, j: int, run: int | None = None):
    """Rows of row ``j`` of one manoeuvre's trajectory, labelled run ``run`` (default ``j``)."""
    deg = np.degrees
    columns = (trajectory.t, deg(trajectory.psi_true[j]), deg(trajectory.psi_measured[j]),
               deg(trajectory.heading_setpoint), trajectory.yaw_rate[j], trajectory.X[j], trajectory.Y[j],
               trajectory.vx[j], trajectory.vy[j], trajectory.heading_output[j],
               *(trajectory.duty[j, :, w] for w in range(4)), trajectory.pwm_saturated[j],
               trajectory.heading_saturated[j])
    for k in range(trajectory.t.size):
        yield (name, j if run is None else run, *(column[k] for column in columns))


def traces_csv(run: ValidationRun) -> str:
    rows = []
    for m in run.manoeuvres:
        j = worst_run(m.per_run) if run.runs > 1 else 0
        rows.extend(trace_rows(m.name, m.trajectory, m.row(j), run=j))
    return _csv(TRACE_COLUMNS, rows)


def runs_csv(run: ValidationRun) -> str:
    parameters = run.scenario.parameters()
    header = ("manoeuvre", "run", *FIELDS, "unstable", "oscillating",
              *(f"{p} [{q.unit}]" for p, q in parameters.items()))
    rows = []
    for m in run.manoeuvres:
        for j, r in enumerate(m.per_run):
            values = run.draw.run(j)
            figures = (_settling(r[k]) if k == "settling_time_s" else r[k] for k in FIELDS)
            rows.append((m.name, j, *figures, bool(r["unstable"]), bool(r["oscillating"]),
                         *(values[p] for p in parameters)))
    return _csv(header, rows)
