"""The identified set's conservatism: loop-gain margin proven by μ against the one found on the slip plant.

Run: ``python benchmarks/bench_conservatism.py [--seed 0] [--steps 7] [--hi 16] [--json FILE]``.

For five gain sets on the default scenario and the default formulation's identified set — the
default tuned PI and the max-Kp design (robust-pi-maxkp-v1, both designed in process), the
scenario's traditional SIMC PI, the best robust pair of the brute-force search
(benchmarks/README.md "outcome: brute-force", 35.34 / 16.13) and a timid PI (half the tuned
gains) — prints (robust_pi.tuning.conservatism):

* μ_RS: the grid upper bound of robust-stability μ (uncertainty blocks only), 1/μ_RS the margin in
  set size, and g_μ the loop-gain margin it proves (the largest multiplier on Kp and Ki with μ_RS < 1);
* the exact loop-gain margin of the box's corner plants and nominal (linear, Δ_c = 0);
* the loop-gain margin on the nonlinear slip plant by bisection (scale Kp and Ki together), over the
  identification's parameter sets (nominal + 16 seeded draws) on the outcome manoeuvres at the
  scenario's latency, and at the heavy / slow-wheel corner;
* the ratios nonlinear / g_μ and nonlinear / (1/μ_RS) (bracket midpoints).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

BRUTE_FORCE_BEST = (35.34, 16.13)


def designed(scenario, scenario_path, formulation_path, seed):
    from robust_pi.formulation import load_formulation
    from robust_pi.io.digest import sha256_file
    from robust_pi.tuning.pipeline import build_problem, design_problem

    problem = build_problem(scenario, load_formulation(formulation_path), seed=seed,
                            scenario_sha256=sha256_file(scenario_path))
    _, d, _ = design_problem(problem, seed=seed)
    return problem, (d.kp, d.ki)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--steps", type=int, default=7)
    parser.add_argument("--hi", type=float, default=32.0)
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args()

    from robust_pi.formulation import default_formulation_path
    from robust_pi.scenario import default_scenario_path, load_scenario
    from robust_pi.tuning.conservatism import conservatism
    from robust_pi.io.threads import single_threaded_blas
    from robust_pi.validation.outcome import outcome_manoeuvres

    single_threaded_blas()
    say = lambda text: print(text, flush=True)  # noqa: E731
    scenario_path = default_scenario_path()
    scenario = load_scenario(scenario_path)
    t0 = time.perf_counter()
    problem, tuned = designed(scenario, scenario_path, default_formulation_path(), args.seed)
    maxkp_path = Path(default_formulation_path()).with_name("robust-pi-maxkp-v1.toml")
    maxkp_problem, maxkp = designed(scenario, scenario_path, maxkp_path, args.seed)
    if maxkp_problem.loop.description != problem.loop.description:
        raise SystemExit("the two formulations identify different sets; this benchmark compares on one set")
    gains = {"tuned (robust-pi-v1)": tuned, "max-Kp (robust-pi-maxkp-v1)": maxkp,
             "traditional SIMC": (float(scenario.baseline.kp.value), float(scenario.baseline.ki.value)),
             "brute-force robust best": BRUTE_FORCE_BEST, "timid (tuned / 2)": (tuned[0] / 2, tuned[1] / 2)}
    t1 = time.perf_counter()
    say(f"designs: {t1 - t0:.1f} s; set {problem.loop.description['parameters']}")
    manoeuvres = outcome_manoeuvres(scenario)
    rows = conservatism(problem, gains, seed=args.seed, manoeuvres=manoeuvres, hi=args.hi, steps=args.steps, log=say)
    t2 = time.perf_counter()
    say(f"margins: {t2 - t1:.1f} s ({args.steps} bisection steps in [1, {args.hi:g}], manoeuvres {', '.join(manoeuvres)})")
    say("| gains | Kp | Ki | μ_RS (grid) | 1/μ_RS | g_μ proven (μ_RS < 1) | linear corners | nonlinear, set's "
        "parameter sets | nonlinear, heavy corner | nonlinear / g_μ | nonlinear / (1/μ_RS) |")
    say("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        say(f"| {r.name} | {r.kp:.4g} | {r.ki:.4g} | {r.mu_rs:.3f} | {r.set_margin:.3f} | {r.proven.words()} | "
            f"{r.linear.words()} | {r.nonlinear.words()} | {r.corner.words() if r.corner else '—'} | "
            f"{'—' if r.ratio is None else f'{r.ratio:.3g}'} | {r.nonlinear.margin / r.set_margin:.3g} |")
    if args.json:
        args.json.write_text(json.dumps([{
            "name": r.name, "kp": r.kp, "ki": r.ki, "mu_rs": r.mu_rs, "proven": [r.proven.passes, r.proven.fails],
            "linear": [r.linear.passes, r.linear.fails], "nonlinear": [r.nonlinear.passes, r.nonlinear.fails],
            "corner": None if r.corner is None else [r.corner.passes, r.corner.fails]} for r in rows], indent=1,
            default=str))


if __name__ == "__main__":
    main()
