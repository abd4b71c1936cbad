"""report.md of a schedule tune run: the table, each node's sector and frozen-point verdict, the
nonlinear outcome against the traditional and the small-error PI, and what is and is not proven."""

from __future__ import annotations

import math

import numpy as np

from robust_pi.schedule_design.certificate_doc import SCOPE
from robust_pi.schedule_design.hull import hull_words
from robust_pi.validation.outcome_report import outcome_markdown


def _grid(name: str, e_bp, de_bp, values, fmt) -> list[str]:
    lines = [f"| {name} | " + " | ".join(f"\\|Δe_y\\| = {d:g}" for d in de_bp) + " |",
             "|---|" + "---:|" * len(de_bp)]
    for i, e in enumerate(e_bp):
        lines.append(f"| \\|e_y\\| = {e:g} | " + " | ".join(fmt(values[i][j]) for j in range(len(de_bp))) + " |")
    return lines


def design_lines(joint, e_bp, de_bp) -> list[str]:
    """How the table was made: as written, or the joint design with its exact robust-stability check."""
    if joint is None:
        return ["Node table: as written in the formulation.", ""]
    r = joint.result
    record = {None: "the formulation records no table",
              True: "it reproduces the table recorded in the formulation",
              False: "it does NOT reproduce the table recorded in the formulation"}[joint.recorded_matches]
    return [f"Node table: joint design of all cells (CasADi / IPOPT, robust_pi/schedule_design/joint.py; {r.status}); "
            f"{record}. Per-cell uncertainty: the effective-gain factor κ ∈ [κ_lo(U), κ_hi(U)] at U = Kp |e_y|, "
            f"measured on the model at {joint.curve.frequency:g} rad/s (gain_curve.py). Exact μ_RS at the cells' "
            f"effective gains: max {float(np.max(r.mu_exact / r.level)):.4f} × the cell's level ℓ against the bound "
            f"{joint.bound:.4f} (a frozen-point, describing-function argument, not a certificate; a cell with ℓ > 1 "
            "is allowed more gain than the identified set proves robustly stable).", "",
            *_grid("level ℓ", e_bp, de_bp, r.level, lambda x: f"{x:.4g}"), "",
            *_grid("exact μ_RS over the cell's κ", e_bp, de_bp, r.mu_exact, lambda x: f"{x:.3f}"), ""]


def goal_lines(validation, scheduled: str, traditional: str, fixed: str) -> list[str]:
    """The scheduled controller's launch peak and heading-step IAE relative to the traditional PI and the fixed PI."""
    s, t, f = (validation.controller(n) for n in (scheduled, traditional, fixed))
    ratio = lambda a, b: a / b if math.isfinite(a) and b > 0 else math.inf  # noqa: E731
    return [f"- launch peak scheduled / traditional = {ratio(s.launch_peak_deg, t.launch_peak_deg):.3f} "
            f"(scheduled / {fixed} = {ratio(s.launch_peak_deg, f.launch_peak_deg):.3f})",
            f"- heading-step IAE scheduled / traditional = {ratio(s.heading_step_iae_deg_s, t.heading_step_iae_deg_s):.3f}",
            f"- robust in simulation: scheduled {'yes' if s.robust else 'no'}, traditional {'yes' if t.robust else 'no'}, "
            f"{fixed} {'yes' if f.robust else 'no'}"]


def schedule_report(*, name: str, scenario: str, table, sectors, verdicts, validation, names: tuple[str, str, str],
                    goal: float, cache_words: str, joint=None, hull=None) -> str:
    e_bp, de_bp = table.e_breakpoints, table.de_breakpoints
    proven = sum(len(v.nodes) for v in verdicts if v.proven)
    total = sum(len(v.nodes) for v in verdicts)
    lines = [f"# Gain schedule {name} on {scenario}", "",
             f"**{proven} of {total} nodes are proven at their frozen point** (goal μ ≤ {goal:g}). Scope: {SCOPE}", "",
             f"Identified plant: {cache_words.rstrip('.')}.", "", *design_lines(joint, e_bp, de_bp), "## Node gains", "",
             *_grid("Kp [1/s]", e_bp, de_bp, table.kp, lambda x: f"{x:.4g}"), "",
             *_grid("Ki [1/s²]", e_bp, de_bp, table.ki, lambda x: f"{x:.4g}"), "",
             "## Effective-gain sector of each node", "",
             f"κ = N_sat(U) g(min(U, u_max)) / g(U_0) at ω = {sectors.frequency:g} rad/s, U = Kp |e_y| "
             f"(robust_pi/schedule_design/sector.py), [min, max] over {', '.join(sectors.plants)}; "
             "the effective proportional gain is Kp κ. Measured on the model; not in any certificate.", "",
             *_grid("[κ lo, κ hi] (Kp κ lo .. Kp κ hi)", e_bp, de_bp,
                    [[(sectors.lo[i][j], sectors.hi[i][j], table.kp[i][j]) for j in range(len(de_bp))]
                     for i in range(len(e_bp))],
                    lambda c: f"[{c[0]:.3f}, {c[1]:.3f}] ({c[2] * c[0]:.3g} .. {c[2] * c[1]:.3g})"), "",
             "## Frozen-point verdicts", "",
             "| Kp | Ki | nodes (i, j) | grid μ | proven | certified β / reason |", "|---:|---:|---|---:|---|---|"]
    for v in verdicts:
        mu = "—" if v.mu_grid is None else f"{v.mu_grid:.4g}"
        what = f"β = {v.beta:.4g}" if v.proven else v.reason
        lines.append(f"| {v.kp:g} | {v.ki:g} | {', '.join(f'({i}, {j})' for i, j in v.nodes)} | {mu} | "
                     f"{'yes' if v.proven else '**no**'} | {what} |")
    if hull is not None:
        lines += ["", "## While the gains move", "", f"{hull_words(hull)[0].upper()}{hull_words(hull)[1:]} "
                  "(robust_pi/schedule_design/hull.py; `hull` in schedule-certificate.json).", ""]
        lines += [f"- {a['plants']}: {'proven' if a['proven'] else 'not proven: ' + a['reason']}" for a in hull["attempts"]]
    lines += ["", outcome_markdown(validation).rstrip(), "", "### The schedule against the fixed PIs", "",
              *goal_lines(validation, *names), ""]
    return "\n".join(lines)
