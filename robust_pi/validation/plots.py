"""``plots/heading.png``: true heading deviation from the set-point versus time, per manoeuvre.

One panel per manoeuvre. With ``--runs`` > 1 every run is drawn thin and grey (or, for a chunked
job that keeps one trajectory, robust_pi.validation.chunks, the band between the smallest and
the largest deviation over all runs at each instant is shaded grey) and the worst run (by peak
deviation) in colour. The deviation is psi_true - psi_ref in degrees (the quantity
behind the metrics, ``robust_pi.model.metrics``). Rendered with the Agg backend and no
timestamp metadata, so the bytes depend only on the data.
"""

from __future__ import annotations

import io
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from robust_pi.validation.metrics_doc import worst_run  # noqa: E402
from robust_pi.validation.runner import ValidationRun  # noqa: E402


def heading_png(run: ValidationRun) -> bytes:
    count = len(run.manoeuvres)
    cols = min(count, 2)
    rows = math.ceil(count / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(6.0 * cols, 2.6 * rows), squeeze=False)
    for ax, m in zip(axes.flat, run.manoeuvres):
        _panel(ax, m, run.runs)
    for ax in list(axes.flat)[count:]:
        ax.set_visible(False)
    fig.suptitle(f"{run.scenario.name}: Kp = {run.kp:.4g} 1/s, Ki = {run.ki:.4g} 1/s^2, runs = {run.runs}")
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=100, metadata={"Software": None})
    plt.close(fig)
    return buffer.getvalue()


def _panel(ax, m, runs: int) -> None:
    trajectory = m.trajectory
    deviation = np.degrees(trajectory.psi_true - trajectory.heading_setpoint[None, :])
    if runs > 1 and m.band is not None:
        lo, hi = np.degrees(m.band)
        ax.fill_between(trajectory.t, lo, hi, color="0.8", linewidth=0, label=f"all {runs} runs (min to max)")
    elif runs > 1:
        for j in range(trajectory.batch):
            ax.plot(trajectory.t, deviation[j], color="0.75", linewidth=0.5)
    j = worst_run(m.per_run) if runs > 1 else 0
    ax.plot(trajectory.t, deviation[m.row(j)], color="C0", linewidth=1.2, label="worst run" if runs > 1 else "nominal")
    ax.axhline(0.0, color="k", linewidth=0.5)
    ax.set_title(m.name, fontsize=10)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("heading error [deg]")
    ax.legend(fontsize=8, loc="best")
