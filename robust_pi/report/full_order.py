"""report.md and plots/*.png of a full-order tune run (robust_pi/fullorder/run.py).

The report opens with what to put on the robot and, in plain words from the nonlinear comparison,
what the full-order controller beats and what it risks; then the proof (certified or grid μ, each
labelled), the D-K record, and the comparison tables of ``robust-pi compare``
(validation.compare_report). Plots: the μ upper bound of the three loops on the design grid, and
the heading error of the three controllers per manoeuvre (compare's plot).
"""

from __future__ import annotations

import io

import numpy as np

from robust_pi.fullorder.outcome import FullOrderOutcome
from robust_pi.report.tune import CACHE_WORDS

NAMES = {"full-order-dk": "full-order D-K controller", "robust": "tuned PI", "traditional": "traditional PI"}
#: Loop margins beyond which a loop is poorly damped (as compare's report says).
POOR_PEAK_S, POOR_PHASE_DEG = 2.0, 30.0

#: the three controllers' names in the comparison, and in the short outcome (the PI tune's names for
#: the two PIs, robust_pi.report.tune_summary)
TUNED, TRADITIONAL, FULL = "robust", "traditional", "full-order-dk"
OUTCOME_NAMES = {FULL: "full-order D-K", TUNED: "robust (tuned)", TRADITIONAL: "traditional (scenario baseline)"}


def report_markdown(o: FullOrderOutcome) -> str:
    """report.md of a full-order tune run, every line from ``o``."""
    from robust_pi.validation.compare_report import report_markdown as comparison_markdown
    from robust_pi.validation.outcome_report import outcome_markdown

    lines = [f"# robust-pi tune: {o.scenario} / {o.formulation} (full-order D-K)", "", f"**{o.verdict}**", "",
             *flash_lines(o), "", *beats_and_risks(o), "", "## The proof", "", *proof_lines(o), "",
             "![mu](plots/mu.png)", "", "![comparison](plots/comparison.png)", "",
             f"Identified uncertain plant: {CACHE_WORDS[o.plant_cache]}", ""]
    if o.validation is not None:
        lines += [outcome_markdown(o.validation)]
    return "\n".join(lines) + "\n" + demoted(comparison_markdown(o.comparison, o.document))


def flash_lines(o: FullOrderOutcome) -> list[str]:
    """What to put on the MCU, in words."""
    return ["## What to flash", "",
            f"`controller.json` (robust-pi/controller@1): a discrete state-space controller of order {o.order} at the "
            f"control period T_c = {o.period:g} s, from the heading error e (rad) to `value` (rad/s; yaw-rate "
            "correction = −value): x ← A x + B e, value = C x + D e once per period, in the PI's incremental form "
            "with the same clamp (docs/firmware.md). Its `continuous` block is the same controller in continuous "
            "time (Tustin at T_c gives the discrete one). `robust-pi export-c` writes C for PI gains only; "
            f"the tuned PI it is compared with is Kp = {o.pi[0]:.6g} 1/s, Ki = {o.pi[1]:.6g} 1/s² "
            "(`robust-pi tune` with the default formulation writes it as gains.json)."]


def beats_and_risks(o: FullOrderOutcome) -> list[str]:
    """What the full-order controller beats and what it risks: the short outcome against each PI, then
    per manoeuvre of the comparison which controller has the smallest worst figure."""
    from robust_pi.report.tune_summary import validation_intro, versus_lines

    lines = ["## What it beats and what it risks", ""]
    if o.validation is not None:
        lines += [*validation_intro(o.validation, o.baseline),
                  *versus_lines(o.validation, OUTCOME_NAMES[FULL], "the full-order controller", OUTCOME_NAMES[TUNED],
                                "the tuned PI"),
                  *versus_lines(o.validation, OUTCOME_NAMES[FULL], "the full-order controller",
                                OUTCOME_NAMES[TRADITIONAL], "the traditional PI"), ""]
    return lines + [*best_per_manoeuvre(o), *_risk_words(o)]


def _figure(manoeuvre: str) -> tuple[str, str, str]:
    """(metrics key, words, unit) that ranks controllers on a manoeuvre: the IAE on the heading step
    (its peak deviation is the command itself), the peak heading deviation on the others."""
    from robust_pi.validation.outcome import TURN

    return ("iae_deg_s", "IAE", "deg s") if manoeuvre == TURN else ("peak_heading_deg", "peak deviation", "deg")


def best_per_manoeuvre(o: FullOrderOutcome) -> list[str]:
    """One line per manoeuvre of the comparison: the three controllers' worst figure, the smallest first."""
    runs = o.comparison.runs
    draws = "the nominal robot" if runs == 1 else f"{runs} parameter draws"
    rows = {n: o.document["controllers"][n]["manoeuvres"] for n in NAMES}
    out = [f"Every manoeuvre of the scenario ({draws}, worst over the runs), the smallest first:", ""]
    for m in rows["full-order-dk"]:
        key, words, unit = _figure(m)
        value = lambda n: np.inf if rows[n][m][key] is None else rows[n][m][key]  # noqa: E731
        ranked = sorted(NAMES, key=value)
        failed = [n for n in NAMES if rows[n][m]["unstable_runs"] or rows[n][m]["oscillating_runs"]]
        text = ", ".join(f"{NAMES[n]} {value(n):.3g}" if np.isfinite(value(n)) else f"{NAMES[n]} unbounded"
                         for n in ranked)
        out.append(f"- {m} ({words}, {unit}): {text}"
                   + (f"; unstable or oscillating runs: {', '.join(NAMES[n] for n in failed)}." if failed else "."))
    return out + [""]


def _risk_words(o: FullOrderOutcome) -> list[str]:
    margins = o.document["controllers"]["full-order-dk"].get("margins") or {}
    out = []
    if not margins.get("corners_stable", True):
        out.append("- **Risk**: a corner of the identified (k, τ) box is unstable in the linear loop.")
    peak, pm = margins.get("peak_sensitivity"), margins.get("phase_margin_deg")
    if peak is not None and pm is not None:
        poor = peak > POOR_PEAK_S or pm < POOR_PHASE_DEG
        out.append(f"- Linear margins on the identified box's corners: worst peak |S| {peak:.2f}, worst phase margin "
                   f"{pm:.1f}°" + (" — **poorly damped**." if poor else "."))
    if not o.goal_met:
        out.append("- **Risk**: robust performance of the full-order loop is not certified for every frequency "
                   "(see the proof below).")
    out.append(f"- A controller of order {o.order} needs its {o.order} states carried in the firmware and is "
               "run in the incremental form: after a large clamped step a K whose step response overshoots can "
               "reverse the correction (robust_pi.model.firmware).")
    return out


def proof_lines(o: FullOrderOutcome) -> list[str]:
    """Certified and grid μ, each labelled for what it is, and the D-K record."""
    mu = o.mu_grid
    if o.beta is not None:
        claim = (f"**Proven for every frequency** (GKYP cover, exact rational check; certificate.json, "
                 f"`robust-pi check certificate.json`): the full-order closed loop has μ < {o.beta:.4g} at every "
                 f"frequency, i.e. robust stability and ‖[W_p y; W_u u]/d‖∞ < {o.beta:.4g} for every plant of the "
                 f"identified set scaled by 1/{o.beta:.4g}. The certificate is about the loop's matrices "
                 "(system.A..D); its system.source.note names controller.json by its sha256.")
    elif not o.certification_attempted:
        claim = "**No certificate**: certification was not attempted in this run; the μ below is a grid bound only."
    else:
        claim = "**No certificate**: no level could be certified for the full-order loop; its μ below is a grid bound."
    r = o.dk
    reduced = "" if r.reduced is None else f"; balanced truncation to order {r.reduced[0]}: verified μ {r.reduced[1]:.4g}"
    return [claim, "",
            "| controller | μ upper bound, design grid only |", "|---|---|",
            *(f"| {NAMES[n]} | {mu[n]:.4g} |" for n in NAMES), "",
            "(Mixed μ, real blocks real, D-G scalings on the formulation's design grid, the same evaluation for the "
            "three loops: upper bounds at those frequencies only, not between them.)", "",
            f"Full-order D-K: {r.iterations} iterations, verified grid μ per iteration "
            + ", ".join(f"{h:.4g}" for h in r.history) + f"; {r.status.value}; best iterate of order {r.full_order}"
            + reduced + f"; kept order {o.order}.", "",
            "Certification attempts: " + ("; ".join(f"β = {b:.4g}: {how}" for b, how in o.tried) or "none"), "",
            f"Method: {r.note}."]


def demoted(markdown: str) -> str:
    """``markdown`` with every heading one level deeper (a section of this report)."""
    return "\n".join("#" + line if line.startswith("#") else line for line in markdown.splitlines()) + "\n"


def plots(omega, curves: dict, comparison) -> dict[str, bytes]:
    """plots/mu.png (the three grid μ curves) and plots/comparison.png (heading error per manoeuvre)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from robust_pi.validation.compare_report import heading_png

    fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
    for (name, style) in (("full-order-dk", "-"), ("robust", "--"), ("traditional", ":")):
        ax.semilogx(omega, curves[name], style, label=f"{NAMES[name]} (peak {np.max(curves[name]):.3g})")
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set(xlabel="ω (rad/s)", ylabel="μ upper bound", title="robust-performance μ on the design grid")
    ax.legend(fontsize=8)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100, metadata={"Software": None})
    plt.close(fig)
    return {"plots/mu.png": buf.getvalue(), "plots/comparison.png": heading_png(comparison)}
