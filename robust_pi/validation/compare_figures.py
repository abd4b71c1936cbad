"""``robust-pi compare``'s figures of the large disturbance (the study's Figure 9 and its overlay).

The study's Figure 9 shows the heading deviation psi_true − psi_ref under a large disturbance for the
traditional and the robust PI. Here the large disturbance is the scenario manoeuvre whose description
says so (``LARGE_WORDS``; in mecanum-heading-v1 that is ``wheel-unloaded``, FL and RR at half load
during the launch). Two figures: ``LARGE_PAIR`` — the robust and the traditional PI in two panels on
the same axes limits (each labelled with its gains), and ``LARGE_ALL`` — every compared controller
overlaid. The run drawn is the one the metrics' worst case comes from when --runs > 1, as in
heading.png. Agg backend, no timestamp metadata: the bytes depend only on the data.
"""

from __future__ import annotations

import io

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from robust_pi.validation.metrics_doc import worst_run  # noqa: E402

LARGE_WORDS = "large disturbance"
LARGE_PAIR = "plots/large-disturbance-robust-vs-traditional.png"
LARGE_ALL = "plots/large-disturbance-all.png"
PAIR = ("traditional", "robust")


def large_disturbance(c) -> str | None:
    """The name of the compared manoeuvre whose description contains ``LARGE_WORDS`` (None: none does)."""
    run = next(iter(c.results.values()))
    for m in run.manoeuvres:
        if LARGE_WORDS in run.scenario.manoeuvre(m.name).description.lower():
            return m.name
    return None


def _deviation(c, name: str, manoeuvre: str):
    """(t, heading deviation in deg) of controller ``name`` on ``manoeuvre`` (worst run when runs > 1)."""
    m = next(x for x in c.results[name].manoeuvres if x.name == manoeuvre)
    j = worst_run(m.per_run) if c.runs > 1 else 0
    tr, row = m.trajectory, m.row(j)
    return tr.t, np.degrees(tr.psi_true[row] - tr.heading_setpoint)


def _label(spec) -> str:
    from robust_pi.validation.compare import ControllerKind

    if spec.kind is ControllerKind.PI:
        return f"{spec.name} PI (Kp = {spec.kp:.4g} 1/s, Ki = {spec.ki:.4g} 1/s²)"
    if spec.kind is ControllerKind.SCHEDULED:
        return f"{spec.name} PI ({spec.schedule.kp.shape[0]} x {spec.schedule.kp.shape[1]} nodes)"
    return f"{spec.name} (state-space K(z), order {spec.stage.order})"


def _png(fig) -> bytes:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=100, metadata={"Software": None})
    plt.close(fig)
    return buffer.getvalue()


def _description(c, manoeuvre: str) -> str:
    return next(iter(c.results.values())).scenario.manoeuvre(manoeuvre).description


def pair_png(c, manoeuvre: str) -> bytes:
    """Two panels: the traditional and the robust PI's heading deviation on ``manoeuvre``, same limits."""
    specs = {s.name: s for s in c.controllers}
    fig, axes = plt.subplots(1, 2, figsize=(11.0, 3.6), sharey=True, squeeze=False)
    for k, (ax, name) in enumerate(zip(axes.flat, PAIR)):
        t, dev = _deviation(c, name, manoeuvre)
        ax.plot(t, dev, color=f"C{k}", linewidth=1.2)
        ax.axhline(0.0, color="k", linewidth=0.5)
        ax.set_title(_label(specs[name]), fontsize=9)
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel("heading deviation ψ − ψ_ref [deg]")
    fig.suptitle(f"{c.scenario}, {manoeuvre}: heading deviation under the large disturbance, traditional vs robust "
                 f"(runs = {c.runs})\n{_description(c, manoeuvre)}", fontsize=9)
    fig.tight_layout()
    return _png(fig)


def overlay_png(c, manoeuvre: str) -> bytes:
    """Every compared controller's heading deviation on ``manoeuvre``, overlaid."""
    fig, ax = plt.subplots(figsize=(8.0, 4.0))
    for k, spec in enumerate(c.controllers):
        t, dev = _deviation(c, spec.name, manoeuvre)
        ax.plot(t, dev, color=f"C{k}", linewidth=1.2, label=_label(spec))
    ax.axhline(0.0, color="k", linewidth=0.5)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("heading deviation ψ − ψ_ref [deg]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    ax.set_title(f"{c.scenario}, {manoeuvre}: all controllers under the large disturbance (runs = {c.runs})\n"
                 f"{_description(c, manoeuvre)}", fontsize=9)
    fig.tight_layout()
    return _png(fig)


def large_disturbance_figures(c) -> tuple[dict[str, bytes], str]:
    """({file name: PNG bytes}, the report's words about them). No file when no compared manoeuvre is the
    large disturbance; the pair only when both the traditional and the robust PI were compared."""
    manoeuvre = large_disturbance(c)
    if manoeuvre is None:
        return {}, (f"No large-disturbance figures: no compared manoeuvre's description says "
                    f"\"{LARGE_WORDS}\" (choose one with --manoeuvre).")
    files, names = {}, {s.name for s in c.controllers}
    if all(n in names for n in PAIR):
        files[LARGE_PAIR] = pair_png(c, manoeuvre)
    files[LARGE_ALL] = overlay_png(c, manoeuvre)
    words = (f"Large disturbance ({manoeuvre}: {_description(c, manoeuvre)}): "
             + (f"`{LARGE_PAIR}` (the study's Figure 9 pair: heading deviation, traditional vs robust PI, two "
                f"panels on the same scale) and " if LARGE_PAIR in files else "")
             + f"`{LARGE_ALL}` (every controller overlaid).")
    return files, words
