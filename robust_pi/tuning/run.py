"""One tune run from loaded inputs to the bytes of every output file (no I/O here)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from robust_pi.export.gains import gains_csv, gains_document, sha256_file
from robust_pi.io.atomic import dumps_json
from robust_pi.tuning.certify_gains import certify_gains
from robust_pi.tuning.cover_words import cover_sentence
from robust_pi.tuning.margins import corner_margins
from robust_pi.tuning.pipeline import build_problem, design_problem, grid_mu
from robust_pi.tuning.report import plots, report_markdown

CERTIFICATE_NAME = "certificate.json"
CACHE_WORDS = {
    None: "identified now (disk cache not used).",
    "hit": "loaded from the disk cache (robust_pi.uncertain.cache; key, continuous and discrete envelope covers "
           "re-proven, sampled-data cover claim taken from the entry).",
    "miss": "identified now (no disk cache entry; one was written).",
    "rejected": "identified now (the disk cache entry failed validation and was overwritten).",
}


@dataclass(frozen=True, kw_only=True)
class TuneRun:
    files: dict[str, bytes]
    summary: dict
    goal_met: bool


def run_tune(scenario, formulation, *, scenario_path: Path, formulation_path: Path, seed: int, log=None) -> TuneRun:
    from robust_pi.certificate import certificate_to_json

    say = log or (lambda text: None)
    say("identifying the uncertain heading plant on the slip plant ...")
    scenario_sha256 = sha256_file(scenario_path)
    problem = build_problem(scenario, formulation, seed=seed, scenario_sha256=scenario_sha256)
    say(f"identified plant: {CACHE_WORDS[problem.plant_cache]}")
    say("structured mu-synthesis (D-K) ...")
    problem, d, level = design_problem(problem, seed=seed, log=say)
    mu_tuned = grid_mu(problem, d.kp, d.ki) if d.musyn is None else d.musyn.upper
    mu_grid = float(np.max(mu_tuned))
    reuse = d.musyn is not None and d.musyn.starts[0] == problem.baseline   # first D step was at the baseline
    mu_base = grid_mu(problem, *problem.baseline, after=d.musyn.first if reuse else None)
    source = {"scenario": scenario.name, "scenario_sha256": scenario_sha256,
              "formulation": formulation.name, "formulation_sha256": sha256_file(formulation_path),
              "performance_level": problem.level, "uncertain_plant": problem.loop.description,
              "identification_evidence": problem.loop.evidence}
    say("certifying every frequency (GKYP cover, exact check) ...")
    outcome = certify_gains(problem, d.kp, d.ki, mu_grid=mu_grid, source=source)
    goal = formulation.objective.goal
    goal_met = outcome.beta is not None and outcome.beta <= goal
    gains = gains_document(kp=d.kp, ki=d.ki, period=problem.loop.period, mu_peak=mu_grid, certified_beta=outcome.beta,
                           scenario_name=scenario.name, scenario_path=str(scenario_path),
                           formulation_name=formulation.name, formulation_path=str(formulation_path), seed=seed,
                           certificate=CERTIFICATE_NAME)
    report = report_markdown(scenario=scenario.name, formulation=formulation.name, kp=d.kp, ki=d.ki,
                             baseline=problem.baseline, mu_grid=mu_grid, mu_baseline=float(np.max(mu_base)),
                             beta=outcome.beta, goal=goal, tried=outcome.tried,
                             history=d.musyn.history if d.musyn else (d.value,))
    report += f"\nIdentified uncertain plant: {CACHE_WORDS[problem.plant_cache]}\n"
    if level is not None:
        report += f"\n{level_sentence(level)}\n"
    report += "\n" + margins_table(problem.loop, (d.kp, d.ki), problem.baseline) + "\n"
    if d.musyn is not None:
        report += f"\n{_k_step_sentence(d.musyn.k_steps)}\n"
        report += "\nD-K runs (start Kp, Ki → verified grid peak; the lowest is kept): " + "; ".join(
            f"({kp:.4g}, {ki:.4g}) → {mu:.4g}" for (kp, ki), mu in d.musyn.runs) + "\n"
    report += f"\n{cover_sentence(problem.loop.cover)}\n"
    files = {"gains.json": dumps_json(gains).encode(), "gains.csv": gains_csv(gains).encode(),
             "report.md": report.encode()}
    if outcome.certificate is not None:
        files[CERTIFICATE_NAME] = dumps_json(certificate_to_json(outcome.certificate)).encode()
    files.update(plots(problem, d.kp, d.ki, problem.omega, mu_tuned, mu_base))
    verdict = report.splitlines()[2].strip("*")
    summary = {"kp": d.kp, "ki": d.ki, "performance_level": problem.level, "mu_grid": mu_grid,
               "mu_certified": outcome.beta, "goal": goal,
               "goal_met": goal_met, "mu_baseline": float(np.max(mu_base)), "verdict": verdict,
               "certificate": CERTIFICATE_NAME if outcome.certificate is not None else None}
    return TuneRun(files=files, summary=summary, goal_met=goal_met)


def margins_table(loop, tuned, baseline) -> str:
    """Classical margins of both PIs on the corners of the identified (k, τ) box (margins.py)."""
    rows = ["Loop margins on the 4 corners of the identified (k, τ) box (exact ZOH, nominal delay, Δ_c = 0; "
            "evidence next to the certificate, not part of it):", "",
            "| controller | all corners stable | worst peak \\|S\\| | worst phase margin (deg) |", "|---|---|---|---|"]
    for name, (kp, ki) in (("robust (tuned)", tuned), ("traditional (scenario baseline)", baseline)):
        m = corner_margins(loop, kp, ki)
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


def _k_step_sentence(methods) -> str:
    """How the D-K K steps were solved (CasADi gradient + nonsmooth BFGS, or the Nelder–Mead fallback)."""
    counts = {m.value: sum(1 for x in methods if x == m) for m in dict.fromkeys(methods)}
    if not counts:
        return "D-K: no K step was run."
    return "D-K K steps: " + ", ".join(f"{n} × {name}" for name, n in counts.items()) + \
        " (casadi-bfgs: CasADi gradient + nonsmooth BFGS; nelder-mead-fallback: BFGS made no progress)."

