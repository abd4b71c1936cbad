"""The tune report's launch-vs-margin section and plots/front.png (robust_pi.tuning.front)."""

from __future__ import annotations

import io
import math

from robust_pi.tuning.front import REQUIRED_MARGINS, FrontPoint, MarginFront


def _deg(x: float) -> str:
    return "diverged" if math.isinf(x) else f"{x:.2f}°"


def _corner(p: FrontPoint) -> str:
    if not p.corner_failures:
        return "ok"
    return f"**{len(p.corner_failures)} failing** ({p.corner_failures[0]}{', …' if len(p.corner_failures) > 1 else ''})"


def _row(p: FrontPoint, bold: bool = False) -> str:
    name = f"**{p.label}**" if bold else p.label
    required = "—" if p.required is None else f"{p.required:g}"
    return (f"| {name} | {required} | {p.kp:.4g} | {p.ki:.4g} | {p.mu_rs:.3f} | {p.margin:.3f} | "
            f"{_deg(p.launch_peak_deg)} | {p.heading_step_iae_deg_s:.1f} | {_corner(p)} |")


def front_markdown(front: MarginFront) -> str:
    """The section: how the family is made, the table, the reading, the figure."""
    o = front.options
    pool = ("the μ_RS values the max-Kp design computed" if front.pool_source == "design" else
            "a log grid spanning the tuned and the traditional gains, one batched D/G step")
    missed = [x for x in REQUIRED_MARGINS if x not in {p.required for p in front.family}]
    lines = [
        "## What each degree of margin costs: launch peak against guaranteed margin", "",
        f"A family of robust-stability-max-Kp designs (robust_pi/tuning/migo.py): for each required margin x, the "
        f"largest Kp with grid μ_RS ≤ {front.goal:g}/x, then the largest Ki within {100 * front.kp_slack:g} % of that "
        f"Kp, among {front.pool_size} evaluated pairs ({pool}). The margin is 1/μ_RS: every range of the identified "
        "set may grow by this factor with the loop still stable, as far as the grid upper bound of robust-stability "
        "μ (uncertainty blocks only, design-grid frequencies) shows; it is not the every-frequency certificate, "
        "which is about the chosen design alone. The figures are from the nonlinear slip plant: the worst "
        f"split-friction-launch peak and heading-step IAE over {o.runs} parameter draws (seed {o.seed}) at the "
        f"scenario's yaw latency, and every slip manoeuvre and the heading step at the {o.corner.name} corner at "
        f"+0 and +{o.extra_latency} samples of latency (the draws at +{o.extra_latency} are in the validation above, "
        "not here). A grid optimum per level on few runs: evidence of the trade-off, not a proof.", "",
        "| design | required margin | Kp (1/s) | Ki (1/s²) | μ_RS (grid) | margin 1/μ_RS | worst launch peak | "
        "worst heading-step IAE (deg·s) | heavy corner +0/+1 |", "|---|---:|---:|---:|---:|---:|---:|---:|---|"]
    lines += [_row(p) for p in front.family]
    lines += [_row(front.chosen, bold=True), _row(front.baseline)]
    lines += ["", front_reading(front)]
    if missed:
        lines += ["", "No pair of the pool meets a required margin of " + ", ".join(f"{x:g}" for x in missed) + "."]
    lines += ["", "![front](plots/front.png)", ""]
    return "\n".join(lines)


def front_reading(front: MarginFront) -> str:
    """One paragraph: the family's span, and the chosen design against the family point with at least its margin."""
    fam = sorted(front.family, key=lambda p: -p.margin)
    if not fam:
        return "No pair of the pool meets any required margin: there is no front to show."
    text = (f"Along the family, the margin goes from {fam[0].margin:.3f} to {fam[-1].margin:.3f} and the worst launch "
            f"peak from {_deg(fam[0].launch_peak_deg)} to {_deg(fam[-1].launch_peak_deg)}")
    span = fam[0].margin - fam[-1].margin
    if span > 0 and all(math.isfinite(p.launch_peak_deg) for p in (fam[0], fam[-1])):
        text += (f": each 0.01 of margin costs {0.01 * (fam[0].launch_peak_deg - fam[-1].launch_peak_deg) / span:.2f}° "
                 "of launch peak on average")
    text += "."
    c = front.chosen
    rivals = [p for p in fam if p.margin >= c.margin and not p.corner_failures]
    if rivals:
        best = min(rivals, key=lambda p: p.launch_peak_deg)
        verdict = ("no family point with at least its margin and no failure at the heavy corner has a lower launch "
                   "peak" if c.launch_peak_deg <= best.launch_peak_deg else
                   f"{best.label} ({best.kp:.4g}, {best.ki:.4g}) has at least its margin ({best.margin:.3f}) and a "
                   f"{100 * (1 - best.launch_peak_deg / c.launch_peak_deg):.0f} % lower launch peak "
                   f"({_deg(best.launch_peak_deg)}; heading-step IAE {best.heading_step_iae_deg_s:.1f} deg·s)")
        text += f" The chosen design (margin {c.margin:.3f}, launch peak {_deg(c.launch_peak_deg)}): {verdict}."
    b = front.baseline
    text += (f" The traditional PI's margin is {b.margin:.3f}" + (" (below 1: robust stability over the identified "
             "set is not shown)" if b.margin < 1 else "") + f", its launch peak {_deg(b.launch_peak_deg)}.")
    return text


def front_plot(front: MarginFront) -> dict[str, bytes]:
    """plots/front.png: worst launch peak against margin 1/μ_RS; hollow markers fail at the heavy corner."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.8))
    fam = sorted({(p.kp, p.ki): p for p in front.family}.values(), key=lambda p: p.margin)
    ax.plot([p.margin for p in fam], [p.launch_peak_deg for p in fam], "-", color="C0", lw=1, label="max-Kp family")
    for p in fam:
        ax.plot(p.margin, p.launch_peak_deg, "o", color="C0", mfc="white" if p.corner_failures else "C0")
        ax.annotate(f"({p.kp:.3g}, {p.ki:.3g})", (p.margin, p.launch_peak_deg), fontsize=7,
                    textcoords="offset points", xytext=(4, 4))
    for p, marker, color in ((front.chosen, "*", "C3"), (front.baseline, "X", "C2")):
        ax.plot(p.margin, p.launch_peak_deg, marker, ms=12, color=color, mfc="white" if p.corner_failures else color,
                label=f"{p.label} ({p.kp:.3g}, {p.ki:.3g})")
    ax.axvline(1.0, color="k", lw=0.8)
    ax.set(xlabel=r"margin 1/$\mu_{RS}$ over the identified set (grid upper bound)", ylabel="worst launch peak (deg)",
           title=f"launch peak vs margin ({front.options.runs} draws; hollow: fails at the heavy corner)")
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, metadata={"Software": None})
    plt.close(fig)
    return {"plots/front.png": buf.getvalue()}
