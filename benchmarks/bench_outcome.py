"""Brute-force (Kp, Ki) search on the nonlinear slip plant against the tuned and the traditional PI.

Run: ``python benchmarks/bench_outcome.py [--gains gains.json] [--runs N] [--seed S] [--json FILE]``.

Every gain pair of a grid is evaluated by ``robust_pi.validation.outcome`` on the default
scenario: its worst split-friction-launch peak and worst heading-step IAE over N parameter draws
at the scenario's yaw latency, and its verdict — robust when no run is unstable or in sustained
oscillation on the draws at one extra sample of latency, nor at the heavy / slow-wheel corner at
latency +0 and +1 (all slip manoeuvres and the heading step). The engine runs each manoeuvre's
4 cases of a pair as one vectorised batch (numba, parallel over the runs).

Grid (bounded, documented): stage 1, ``--grid`` values of Kp and of Ki, log-spaced over
Kp in [4, 80] 1/s and Ki in [4, 320] 1/s^2 (12 x 12 by default); stage 2, a 5 x 5 log grid spanning
one stage-1 step either side of the best robust pair. About 1-2 s per pair at N = 16.

Prints the robust set as a map, the best robust pair, the robust (launch peak, heading-step IAE)
front, the scenario's SIMC baseline and the tuned gains (``--gains`` robust-pi/gains@1, default:
the design ``robust-pi tune`` makes on the default scenario, run in process) with the ratio
tuned launch peak / best robust launch peak (issue target: robust and <= 1.10).
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

KP_RANGE, KI_RANGE = (4.0, 80.0), (4.0, 320.0)


def evaluate(scenario, pairs, options, draws, say) -> list:
    from robust_pi.validation.outcome import controller_outcome

    done = []
    for i, (kp, ki) in enumerate(pairs):
        done.append(controller_outcome(scenario, f"grid {i}", kp, ki, options, draws))
        if (i + 1) % 12 == 0:
            say(f"  {i + 1}/{len(pairs)} pairs")
    return done


def robust_map(kps, kis, results) -> list[str]:
    """One line per Kp: the launch peak of robust pairs, '--' for the others."""
    by = {(r.kp, r.ki): r for r in results}
    lines = ["Kp \\ Ki " + " ".join(f"{ki:6.3g}" for ki in kis)]
    for kp in kps:
        cells = [by[(float(kp), float(ki))] for ki in kis]
        lines.append(f"{kp:7.3g} " + " ".join(f"{c.launch_peak_deg:6.2f}" if c.robust else "    --" for c in cells))
    return lines


def front(results) -> list:
    """Robust pairs not beaten on both the launch peak and the heading-step IAE, by launch peak."""
    robust = sorted((r for r in results if r.robust), key=lambda r: (r.launch_peak_deg, r.heading_step_iae_deg_s))
    kept, best_iae = [], math.inf
    for r in robust:
        if r.heading_step_iae_deg_s < best_iae:
            kept.append(r)
            best_iae = r.heading_step_iae_deg_s
    return kept


def refine(best, kps, kis) -> list[tuple[float, float]]:
    step_p, step_i = math.log(kps[1] / kps[0]), math.log(kis[1] / kis[0])
    fine_p = np.exp(np.linspace(math.log(best.kp) - step_p, math.log(best.kp) + step_p, 5))
    fine_i = np.exp(np.linspace(math.log(best.ki) - step_i, math.log(best.ki) + step_i, 5))
    return [(float(p), float(i)) for p in fine_p for i in fine_i]


def tuned_gains(path: Path | None, scenario_path: Path, period: float) -> tuple[tuple[float, float], str]:
    if path is not None:
        from robust_pi.export.gains_reader import read_gains

        g = read_gains(path, control_period=period)
        return (g.kp, g.ki), str(path)
    from robust_pi.export.gains import sha256_file
    from robust_pi.scenario import load_scenario
    from robust_pi.formulation import default_formulation_path, load_formulation
    from robust_pi.tuning.pipeline import build_problem, design_problem

    problem = build_problem(load_scenario(scenario_path), load_formulation(default_formulation_path()), seed=0,
                            scenario_sha256=sha256_file(scenario_path))
    _, d, _ = design_problem(problem, seed=0)
    return (d.kp, d.ki), "robust-pi tune (default scenario and formulation, in process)"


def describe(r) -> str:
    verdict = "robust" if r.robust else f"NOT robust ({_failure_summary(r)})"
    return (f"Kp = {r.kp:.4g}, Ki = {r.ki:.4g}: launch peak {r.launch_peak_deg:.2f} deg, "
            f"heading-step IAE {r.heading_step_iae_deg_s:.1f} deg s, {verdict}")


def _failure_summary(r) -> str:
    counts: dict = {}
    for f in r.failures:
        key = f"{f.verdict} {f.case.label}"
        counts[key] = counts.get(key, 0) + 1
    return ", ".join(f"{n} {k}" for k, n in sorted(counts.items()))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gains", type=Path, default=None)
    parser.add_argument("--runs", type=int, default=16)
    parser.add_argument("--seed", type=int, default=2)
    parser.add_argument("--grid", type=int, default=12)
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args()

    from robust_pi.scenario import default_scenario_path, load_scenario, sample
    from robust_pi.validation.outcome import OutcomeOptions, controller_outcome

    scenario_path = default_scenario_path()
    scenario = load_scenario(scenario_path)
    options = OutcomeOptions(runs=args.runs, seed=args.seed)
    draws = sample(scenario, np.random.default_rng(args.seed), args.runs)
    say = lambda text: print(text, flush=True)  # noqa: E731
    kps = np.geomspace(*KP_RANGE, args.grid)
    kis = np.geomspace(*KI_RANGE, args.grid)
    t0 = time.perf_counter()
    say(f"stage 1: {args.grid} x {args.grid} grid, N = {args.runs} draws (seed {args.seed})")
    results = evaluate(scenario, [(float(p), float(i)) for p in kps for i in kis], options, draws, say)
    t1 = time.perf_counter()
    say(f"stage 1: {t1 - t0:.0f} s")
    say("\n".join(robust_map(kps, kis, results)))
    robust = [r for r in results if r.robust]
    if robust:
        best1 = min(robust, key=lambda r: r.launch_peak_deg)
        say(f"stage 2: 5 x 5 around {describe(best1)}")
        results += evaluate(scenario, refine(best1, kps, kis), options, draws, say)
        robust = [r for r in results if r.robust]
    t2 = time.perf_counter()
    say(f"grid total {t2 - t0:.0f} s for {len(results)} pairs, {len(robust)} robust")
    best = min(robust, key=lambda r: r.launch_peak_deg) if robust else None
    say("best robust: " + (describe(best) if best else "none"))
    say("robust front (launch peak vs heading-step IAE):")
    for r in front(results):
        say(f"  {describe(r)}")
    simc = controller_outcome(scenario, "traditional", scenario.baseline.kp.value, scenario.baseline.ki.value,
                              options, draws)
    say(f"traditional (SIMC): {describe(simc)}")
    (kp, ki), source = tuned_gains(args.gains, scenario_path, scenario.firmware.control_period.value)
    tuned = controller_outcome(scenario, "tuned", kp, ki, options, draws)
    say(f"tuned [{source}]: {describe(tuned)}")
    if best:
        say(f"ratio tuned launch peak / best robust launch peak = {tuned.launch_peak_deg / best.launch_peak_deg:.3f} "
            f"(target <= 1.10, and robust); traditional / best robust = "
            f"{simc.launch_peak_deg / best.launch_peak_deg:.3f}")
    if args.json:
        rows = [{"kp": r.kp, "ki": r.ki, "launch_peak_deg": r.launch_peak_deg, "robust": r.robust,
                 "heading_step_iae_deg_s": r.heading_step_iae_deg_s, "failures": _failure_summary(r)}
                for r in [*results, simc, tuned]]
        args.json.write_text(json.dumps({"runs": args.runs, "seed": args.seed, "pairs": rows}, indent=1))


if __name__ == "__main__":
    main()
