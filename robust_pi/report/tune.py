"""report.md of a tune run: what to flash, what it beats and risks (tune_summary), then the proof:
the claim in words, the gains, μ bounds, the plots (tune_plots), the validation and the margins."""

from __future__ import annotations

import numpy as np

from robust_pi.report.cover_words import cover_sentence
from robust_pi.report.front import front_markdown
from robust_pi.tuning.outcome import TuneOutcome
from robust_pi.report.tune_plots import plot_lines
from robust_pi.report.tune_summary import summary_lines
from robust_pi.validation.outcome_report import outcome_markdown


CACHE_WORDS = {
    None: "identified now (disk cache not used).",
    "hit": "loaded from the disk cache (robust_pi.uncertain.cache; key, continuous and discrete envelope covers "
           "re-proven, sampled-data cover claim taken from the entry).",
    "shipped": "loaded from the package's shipped entry for this scenario (robust_pi/data/plants/, identified when "
               "the package was built from the same source; key, continuous and discrete envelope covers re-proven, "
               "sampled-data cover claim taken from the entry).",
    "miss": "identified now (no disk cache entry; one was written).",
    "rejected": "identified now (the disk cache entry failed validation and was overwritten).",
    "log": "from a heading model identified on a robot log (tune --plant; the log and its sha256 are in the "
           "certificate's identification evidence).",
}


def report_markdown(o: TuneOutcome) -> str:
    """report.md of a tune run, every line from the outcome ``o``."""
    beta = o.beta
    claim = (f"**Proven for every frequency** (GKYP cover, exact rational check): μ(M(e^(jωT))) < {beta:.4g} for all ω, "
             f"i.e. robust stability and ‖[W_p y; W_u u]/d‖∞ < {beta:.4g} for every plant in the identified uncertainty "
             f"set scaled by 1/{beta:.4g} (margin {1 / beta:.4g}). "
             + ("This is robust performance for the full set (margin ≥ 1)." if beta <= 1.0 else
                "The margin is below 1: robust performance for the full identified set is NOT proven.")
             if beta is not None else "**No certificate**: no level could be certified (see the attempts below).")
    lines = [f"# robust-pi tune: {o.scenario} / {o.formulation}", "", f"**{o.verdict}**", "", *summary_lines(o), "",
             "## The proof", "", claim, "",
             "| controller | Kp (1/s) | Ki (1/s²) | peak μ upper bound (design grid) |", "|---|---|---|---|",
             f"| robust (tuned) | {o.kp:.6g} | {o.ki:.6g} | {o.mu_grid:.4g} |",
             f"| traditional (scenario baseline) | {o.baseline[0]:.6g} | {o.baseline[1]:.6g} | {o.mu_baseline:.4g} |", "",
             "D-K history (verified grid peak after each D/G step): " + ", ".join(f"{h:.4g}" for h in o.history), "",
             "Certification attempts: " + "; ".join(f"β = {b:.4g}: {how}" for b, how in o.tried), "",
             "The μ values in the table are upper bounds at the design-grid frequencies only; the certificate "
             "(certificate.json, `robust-pi check certificate.json`) is the every-frequency statement.", "",
             *plot_lines(), ""]
    report = "\n".join(lines)
    if o.validation is not None:
        report += "\n" + outcome_markdown(o.validation)
    if o.front is not None:
        report += "\n" + front_markdown(o.front)
    report += f"\nIdentified uncertain plant: {CACHE_WORDS[o.plant_cache]}\n"
    if o.level is not None:
        report += f"\n{level_sentence(o.level)}\n"
    report += "\n" + margins_table(o.margins) + "\n"
    if o.k_steps is not None:
        report += f"\n{k_step_sentence(o.k_steps)}\n"
        report += "\nD-K runs (start Kp, Ki → verified grid peak; the lowest is kept): " + "; ".join(
            f"({kp:.4g}, {ki:.4g}) → {mu:.4g}" for (kp, ki), mu in o.dk_runs) + "\n"
    return report + f"\n{cover_sentence(o.cover, form=o.cover_form)}\n"


def margins_table(margins) -> str:
    """Classical margins of both PIs on the corners of the identified (k, τ) box (margins.py)."""
    rows = ["Loop margins on the 4 corners of the identified (k, τ) box (exact ZOH, nominal delay, Δ_c = 0; "
            "evidence next to the certificate, not part of it):", "",
            "| controller | all corners stable | worst peak \\|S\\| | worst phase margin (deg) |", "|---|---|---|---|"]
    for name, m in margins:
        peak = f"{m.peak_sensitivity:.2f}" if m.stable else "—"
        pm = f"{m.phase_margin_deg:.1f}" if m.stable and np.isfinite(m.phase_margin_deg) else "—"
        rows.append(f"| {name} | {'yes' if m.stable else 'NO'} | {peak} | {pm} |")
    return "\n".join(rows)


def level_sentence(level) -> str:
    """What the performance-level search found (robust_pi.tuning.level)."""
    steps = ", ".join(f"α = {a:.3g} → μ {m:.4f}" for a, m in level.tried)
    if not level.feasible:
        return (f"Performance level: even α = {level.level:.3g} × W_p missed the grid target μ ≤ {level.target:.4f} "
                f"(tried: {steps}); the gains are the D-K result at that level.")
    return (f"Performance level: the loop is designed and certified with α* = {level.level:.3g} × W_p, the largest "
            f"level D-K found with grid μ ≤ {level.target:.4f} (goal / 1.04, room for the every-frequency "
            f"certificate); D-K is local, so α* is a lower bound of the best level. Tried: {steps}. The μ of the "
            f"traditional PI in the table is for the same α* × W_p.")


def k_step_sentence(methods) -> str:
    """How the D-K K steps were solved (CasADi gradient + nonsmooth BFGS, or the Nelder–Mead fallback)."""
    counts = {m.value: sum(1 for x in methods if x == m) for m in dict.fromkeys(methods)}
    if not counts:
        return "D-K: no K step was run."
    return "D-K K steps: " + ", ".join(f"{n} × {name}" for name, n in counts.items()) + \
        " (casadi-bfgs: CasADi gradient + nonsmooth BFGS; nelder-mead-fallback: BFGS made no progress)."
