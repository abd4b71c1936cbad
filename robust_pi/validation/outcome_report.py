"""Markdown of an ``Outcome`` (robust_pi.validation.outcome): the figures side by side and, in plain
words, which gain set wins the launch, which the heading step, and which are robust.

A gain set that is not robust does not "win" a figure outright: the sentence says it has the
smaller figure but is not robust, and names the best robust one beside it.
"""

from __future__ import annotations

import math

from robust_pi.validation.outcome import ControllerOutcome, Outcome

FIGURES = (("launch_peak_deg", "split-friction-launch peak", "deg"),
           ("heading_step_iae_deg_s", "heading-step IAE", "deg s"))


def _number(x: float, digits: int = 3) -> str:
    return "unbounded" if not math.isfinite(x) else f"{x:.{digits}g}"


def _gain(c: ControllerOutcome, x: float) -> str:
    """A PI gain; "scheduled" for a gain schedule, "—" for a state-space controller (NaN gains)."""
    if c.schedule is not None:
        return "scheduled"
    return "—" if math.isnan(x) else f"{x:.4g}"


def failure_text(c: ControllerOutcome) -> str:
    """E.g. ``"oscillating: strafe-step (heavy / slow-wheel +1); unstable: ..."``."""
    if c.robust:
        return "none"
    parts = []
    for verdict in ("unstable", "oscillating"):
        where: dict = {}
        for f in c.failures:
            if f.verdict == verdict:
                where.setdefault(f.manoeuvre, set()).add(f.case.label)
        if where:
            cases = "; ".join(f"{m} ({', '.join(sorted(labels))})" for m, labels in where.items())
            count = sum(f.verdict == verdict for f in c.failures)
            parts.append(f"{count} {verdict}: {cases}")
    return " — ".join(parts)


def _winner_sentence(o: Outcome, key: str, label: str, unit: str) -> str:
    ranked = sorted(o.controllers, key=lambda c: getattr(c, key))
    best = ranked[0]
    figure = lambda c: f"{_number(getattr(c, key))} {unit}"  # noqa: E731
    others = ", ".join(f"{c.name} {figure(c)}" for c in ranked[1:])
    if best.robust:
        return f"- **{label}**: {best.name} wins with {figure(best)}" + (f" (against {others})." if others else ".")
    robust = [c for c in ranked if c.robust]
    tail = (f"; the best robust one is {robust[0].name} with {figure(robust[0])}" if robust
            else "; none of the gain sets is robust")
    return f"- **{label}**: {best.name} has the smallest, {figure(best)}, but is **not robust**{tail}."


def _latency(span: tuple[float, float]) -> str:
    lo, hi = span
    return f"{lo:g}" if lo == hi else f"{lo:g} to {hi:g}"


def outcome_markdown(o: Outcome, heading_level: int = 2) -> str:
    """The outcome section: method, table, who wins where, and each failure."""
    h = "#" * heading_level
    opts = o.options
    corner = ", ".join(f"{path} = {value:.4g}" for path, value in o.corner_values.items())
    lines = [f"{h} Outcome on the nonlinear slip plant", "",
             f"Scenario {o.scenario}: {opts.runs} parameter draws (seed {opts.seed}) at their drawn yaw latency "
             f"({_latency(o.latency)} sample(s)) and at {o.latency[1] + opts.extra_latency:g}, plus the "
             f"{opts.corner.name} corner ({corner}; the rest nominal) at {o.latency[1]:g} and "
             f"{o.latency[1] + opts.extra_latency:g}, on {', '.join(o.manoeuvres)}. Figures are the worst "
             f"over the draws at their drawn latency. Robust = no run unstable or oscillating "
             f"(over the last half of the run the loop error keeps oscillating above 0.1° and does not decay to half: "
             f"a limit cycle or a very lightly damped mode) in any of these cases: a simulation verdict, not a proof.", "",
             "| gain set | Kp [1/s] | Ki [1/s²] | worst launch peak [deg] | worst heading-step IAE [deg s] | robust |",
             "|---|---:|---:|---:|---:|---|"]
    for c in o.controllers:
        lines.append(f"| {c.name} | {_gain(c, c.kp)} | {_gain(c, c.ki)} | {_number(c.launch_peak_deg)} | "
                     f"{_number(c.heading_step_iae_deg_s)} | {'yes' if c.robust else '**no**'} |")
    lines += ["", *(_winner_sentence(o, key, label, unit) for key, label, unit in FIGURES)]
    robust = [c.name for c in o.controllers if c.robust]
    lines.append(f"- **Robustness**: {', '.join(robust) if robust else 'none'} "
                 f"{'is' if len(robust) == 1 else 'are'} robust in this sense.")
    for c in o.controllers:
        if not c.robust:
            lines.append(f"- {c.name} is not robust: {failure_text(c)}.")
    return "\n".join(lines) + "\n"
