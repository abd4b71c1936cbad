"""``report.md`` and ``plots/heading.png`` of ``robust-pi compare`` (validation/compare.py).

The report lists each controller (what it is, where it came from), the controllers that were not
run and why, and per manoeuvre a table of the metrics@1 figures (worst over the runs) side by
side. The plot overlays the controllers' heading deviation psi_true − psi_ref (deg) per
manoeuvre (the run the metrics' worst case comes from when --runs > 1). Agg backend, no
timestamp metadata: the bytes depend only on the data.
"""

from __future__ import annotations

import io
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from robust_pi.validation.compare import Comparison, ControllerKind  # noqa: E402
from robust_pi.validation.metrics_doc import FIELDS, cell_text, worst_run  # noqa: E402

UNITS = {"peak_heading_deg": "peak [deg]", "final_heading_deg": "final [deg]", "settling_time_s": "settling [s]",
         "iae_deg_s": "IAE [deg s]", "lateral_drift_m": "drift [m]", "saturated_steps": "saturated steps",
         "unstable_runs": "unstable runs", "oscillating_runs": "oscillating runs"}


def _controller_line(spec) -> str:
    if spec.kind is ControllerKind.PI:
        what = f"incremental PI, Kp = {spec.kp:.6g} 1/s, Ki = {spec.ki:.6g} 1/s^2"
    elif spec.kind is ControllerKind.SCHEDULED:
        s = spec.schedule
        what = (f"gain-scheduled incremental PI, {s.kp.shape[0]} x {s.kp.shape[1]} nodes over (|e_y|, |Δe_y|), "
                f"Kp {s.kp.min():.4g}..{s.kp.max():.4g} 1/s, Ki {s.ki.min():.4g}..{s.ki.max():.4g} 1/s^2, bilinear "
                f"(linear margins below: the worst over its frozen nodes)")
    else:
        what = (f"state-space K(z) of order {spec.stage.order}, run in the PI's incremental form with the same "
                f"clamp (after a large clamped step a K whose step response overshoots can reverse the correction: "
                f"robust_pi.model.firmware)")
    return f"- **{spec.name}**: {what} ({spec.source})"


def _cell(value) -> str:
    if value is None:
        return "unbounded"
    return str(value) if isinstance(value, int) else f"{value:.4g}"


def _margin_lines(document: dict, names) -> list[str]:
    """Linear margins on the identified box corners (``margins`` in metrics.json), when present."""
    rows = [(n, document["controllers"][n].get("margins")) for n in names]
    if not any(m is not None for _, m in rows):
        return []
    out = ["", "## Linear margins on the identified plant", "",
           "The 4 corners of the identified (k, τ) box (exact ZOH, nominal delay, no unmodelled dynamics), as "
           "`robust-pi tune` identifies them; a peak |S| of 2 or a phase margin under 30° is a poorly damped loop, "
           "which peak-heading and IAE figures can hide when clamps bound an oscillation.", "",
           "| controller | all corners stable | worst peak \\|S\\| | worst phase margin [deg] |", "|---|---|---:|---:|"]
    for name, m in rows:
        if m is None:
            continue
        out.append(f"| {name} | {'yes' if m['corners_stable'] else 'NO'} | {_cell(m['peak_sensitivity'])} | "
                   f"{_cell(m['phase_margin_deg'])} |")
    return out


def report_markdown(c: Comparison, document: dict, figures: str | None = None) -> str:
    """The report (module docstring); ``figures``: words naming the figure files beyond plots/heading.png."""
    lines = [f"# Controller comparison on {c.scenario}", "",
             f"Nonlinear slip plant, seed {c.seed}, "
             + ("nominal parameters (one run per manoeuvre)." if c.runs == 1 else
                f"{c.runs} parameter draws from the scenario's ranges; each figure is the worst over the runs."),
             "Every controller sees the same parameters, manoeuvres and gyro noise.", "", "## Controllers", ""]
    lines += [_controller_line(s) for s in c.controllers]
    lines += [f"- **{name}**: not run: {reason}" for name, reason in c.unavailable.items()]
    names = [s.name for s in c.controllers]
    lines += _margin_lines(document, names)
    columns = (*FIELDS, "unstable_runs", "oscillating_runs")
    for manoeuvre in next(iter(document["controllers"].values()))["manoeuvres"]:
        lines += ["", f"## {manoeuvre}", "", "| controller | " + " | ".join(UNITS[k] for k in columns) + " |",
                  "|---|" + "---:|" * len(columns)]
        for name in names:
            m = document["controllers"][name]["manoeuvres"][manoeuvre]
            lines.append(f"| {name} | " + " | ".join(cell_text(k, m[k], 4) for k in columns) + " |")
    lines += ["", "## Figures", "", "`plots/heading.png`: every controller's heading deviation, one panel per manoeuvre."]
    lines += [] if figures is None else ["", figures]
    if c.any_unstable():
        lines += ["", "**Some runs were flagged unstable** (diverged, or the heading deviation did not decay)."]
    if c.any_oscillating():
        lines += ["", "**Some runs were flagged oscillating** (the loop error is in a sustained oscillation above "
                  "the sensor floor: a limit cycle)."]
    return "\n".join(lines) + "\n"


def heading_png(c: Comparison) -> bytes:
    first = next(iter(c.results.values()))
    count = len(first.manoeuvres)
    cols = min(count, 2)
    rows = math.ceil(count / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(6.0 * cols, 2.6 * rows), squeeze=False)
    for i, ax in enumerate(axes.flat):
        if i >= count:
            ax.set_visible(False)
            continue
        for k, spec in enumerate(c.controllers):
            m = c.results[spec.name].manoeuvres[i]
            tr = m.trajectory
            j = worst_run(m.per_run) if c.runs > 1 else 0
            ax.plot(tr.t, np.degrees(tr.psi_true[j] - tr.heading_setpoint), color=f"C{k}", linewidth=1.1,
                    label=spec.name)
        ax.axhline(0.0, color="k", linewidth=0.5)
        ax.set_title(first.manoeuvres[i].name, fontsize=10)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("heading error [deg]")
        ax.legend(fontsize=8, loc="best")
    fig.suptitle(f"{c.scenario}: controllers compared, runs = {c.runs}")
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=100, metadata={"Software": None})
    plt.close(fig)
    return buffer.getvalue()
