"""The opening of a tune report, for the engineer: what to flash, what it beats, what it risks.

Plain words from data tune already has (``TuneOutcome``): the gains, the certificate's margin, the
short nonlinear validation (``robust_pi.validation.outcome``: worst launch peak, worst heading-step
IAE, unstable / oscillating runs) and the linear margins on the identified box's corners. The
proof follows in the report; nothing here claims more than those figures (the validation is a
simulation on finitely many runs, not a proof).
"""

from __future__ import annotations

import math

from robust_pi.tuning.outcome import TuneOutcome

TUNED, TRADITIONAL = "robust (tuned)", "traditional (scenario baseline)"
#: A peak |S| above 2 or a phase margin below 30° is a poorly damped loop (usual rules of thumb).
POOR_PEAK_S, POOR_PHASE_DEG = 2.0, 30.0


def summary_lines(o: TuneOutcome) -> list[str]:
    """The report's first sections (after the verdict): what to flash, what it beats and risks."""
    return [*flash_lines(o), "", "## What it beats and what it risks", "", *beats_lines(o), *risk_lines(o)]


def flash_lines(o: TuneOutcome) -> list[str]:
    return ["## What to flash", "",
            f"**Kp = {o.kp:.6g} 1/s, Ki = {o.ki:.6g} 1/s²** for the incremental heading PI at the scenario's control "
            "period (`gains.json`; `robust-pi export-c gains.json` writes the C code). Yaw-rate correction = −value, "
            "value_k = value_(k−1) + Kp (e_k − e_(k−1)) + Ki T_c e_k, e = measured heading − commanded heading "
            "(docs/firmware.md)."
            + ("" if o.goal_met else " **The robust-performance goal is not certified for these gains** (see the "
               "verdict above).")]


def _deg(x: float, unit: str) -> str:
    return "unbounded" if not math.isfinite(x) else f"{x:.3g} {unit}"


def beats_lines(o: TuneOutcome) -> list[str]:
    """The tuned PI against the traditional one on the nonlinear validation runs."""
    if o.validation is None:
        return ["- No nonlinear validation was run."]
    return [*validation_intro(o.validation, o.baseline),
            *versus_lines(o.validation, TUNED, "the tuned PI", TRADITIONAL, "the traditional PI")]


def validation_intro(v, baseline: tuple[float, float]) -> list[str]:
    """Where the validation figures come from (robust_pi.validation.outcome), in one sentence."""
    lo, hi = v.latency
    span = f"{lo:g}" if lo == hi else f"{lo:g}–{hi:g}"
    where = (f"{v.options.runs} parameter draws (yaw latency {span} samples) and the {v.options.corner.name} corner "
             f"(at {hi:g}), and both at {hi + v.options.extra_latency:g} samples")
    return [f"On the nonlinear slip plant ({where}; a simulation, not a proof; the figures are the worst over the "
            f"draws at their drawn latency; the traditional PI is the scenario's baseline, Kp = {baseline[0]:.4g} "
            f"1/s, Ki = {baseline[1]:.4g} 1/s²):", ""]


def versus_lines(v, subject: str, subject_words: str, rival: str, rival_words: str) -> list[str]:
    """``subject`` against ``rival`` (names in the validation ``v``): robustness, launch peak, heading-step IAE."""
    a, b = v.controller(subject), v.controller(rival)
    lines = []
    if a.robust and not b.robust:
        lines.append(f"- **{_cap(subject_words)} beats {rival_words} on robustness**: {rival_words} had {_count(b)}; "
                     f"{subject_words} had none.")
    elif not a.robust:
        lines.append(f"- **{_cap(subject_words)} had {_count(a)}** (see the outcome section)"
                     + (f"; {rival_words} had none." if b.robust else f"; {rival_words} had {_count(b)}."))
    else:
        lines.append(f"- Neither {subject_words} nor {rival_words} had an unstable or oscillating run.")
    for key, label, unit in (("launch_peak_deg", "worst split-friction-launch heading deviation", "deg"),
                             ("heading_step_iae_deg_s", "worst heading-step IAE", "deg s")):
        x, y = getattr(a, key), getattr(b, key)
        if x <= y:
            lines.append(f"- {_cap(subject_words)} beats {rival_words} on the {label}: {_deg(x, unit)} against "
                         f"{_deg(y, unit)}.")
        else:
            lines.append(f"- {_cap(rival_words)} is better on the {label}: {_deg(y, unit)} against "
                         f"{_deg(x, unit)} for {subject_words}.")
    return lines


def _cap(text: str) -> str:
    return text[:1].upper() + text[1:]


def _count(c) -> str:
    unstable = sum(f.verdict == "unstable" for f in c.failures)
    oscillating = len(c.failures) - unstable
    parts = [f"{n} {what} run{'s' if n != 1 else ''}" for n, what in ((unstable, "unstable"),
                                                                      (oscillating, "oscillating")) if n]
    cases = sorted({f.case.label for f in c.failures})
    return " and ".join(parts) + f" ({', '.join(cases)})"


def risk_lines(o: TuneOutcome) -> list[str]:
    """What the tuned PI risks: the margins, the proof's scope."""
    lines = []
    tuned = dict(o.margins).get(TUNED)
    if tuned is not None and not tuned.stable:
        lines.append("- **Risk**: a corner of the identified (k, τ) box is unstable in the linear loop.")
    elif tuned is not None:
        poor = tuned.peak_sensitivity > POOR_PEAK_S or (math.isfinite(tuned.phase_margin_deg)
                                                        and tuned.phase_margin_deg < POOR_PHASE_DEG)
        pm = f"{tuned.phase_margin_deg:.1f}°" if math.isfinite(tuned.phase_margin_deg) else "none (no crossover)"
        lines.append(f"- Linear margins on the identified box's corners: worst peak |S| {tuned.peak_sensitivity:.2f}, "
                     f"worst phase margin {pm}" + (" — **poorly damped**." if poor else "."))
    if o.goal_met:
        lines.append(f"- What the proof covers: every plant of the identified uncertainty set, at every frequency, with "
                     f"margin {1 / o.beta:.4g}; a robot whose heading plant lies outside that set (e.g. outside the "
                     "scenario's ranges of mass, motors and floor) is not covered.")
    else:
        lines.append("- **Risk**: robust performance for the identified set is not proven for these gains.")
    return lines
