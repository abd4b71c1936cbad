"""Robust-stability μ of the covering set: where it peaks, whether it is verified, and what the pole map changes.

Run: ``python benchmarks/bench_pole_map.py [--scales 1 0.5 0.25 0] [--gains KP KI ...] [--json FILE]``.

On the default scenario's covering set (robust-pi-covering-v1: 16 draws + the box's corners) prints, for
each gain pair, each scale of the unmodelled-dynamics weight W_d (``uncertainty_scale``; 1 is the proven
weight, anything below is *not* a cover — it asks what a tighter weight would buy) and each pole map
(``linear``: robust_pi.uncertain.plant.discrete; ``rational``: robust_pi.uncertain.plant.pole_map, the same set):

* the upper bound of μ over the uncertainty blocks on a 36-point grid (10^-3, 0.1, 1 rad/s, 30 points on
  2–60 rad/s, 100, 300, 600 rad/s), its peak and frequency;
* the verified lower bound at that frequency (robust_pi.mu.mixed_lower: a destabilising perturbation,
  re-checked; lower = upper means the set is not robustly stable at 1/μ of its size — for μ > 1 a member
  of the set destabilises the loop, whatever the parameterisation), and the witness's real deltas;
* the value at DC, where the linear map has the controller-independent floor s/(1 − a0).
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
GAINS = [(15.06, 19.03), (22.64, 10.0), (8.0, 5.0), (2.2, 0.89)]


def problem_and_loops(seed: int):
    from robust_pi.formulation import load_formulation
    from robust_pi.io.digest import sha256_file
    from robust_pi.scenario.loader import load_scenario
    from robust_pi.tuning.loop import uncertain_loop
    from robust_pi.tuning.pipeline import build_problem
    from robust_pi.uncertain.cache import identified_discrete_plant
    from robust_pi.uncertain.plant.pole_map import FloorFreeHeadingPlant

    sp = REPO / "scenarios" / "mecanum-heading-v1.toml"
    scenario = load_scenario(sp)
    formulation = load_formulation(REPO / "formulations" / "robust-pi-covering-v1.toml")
    problem = build_problem(scenario, replace(formulation, identification=replace(formulation.identification,
                                                                                  pole_map="linear")),
                            seed=seed, scenario_sha256=sha256_file(sp))
    spec = formulation.identification
    disc, _, evidence = identified_discrete_plant(scenario, scenario_sha256=sha256_file(sp), runs=spec.runs,
                                                  seed=seed, corners=spec.corners)
    return problem, {"linear": uncertain_loop(disc, evidence=evidence),
                     "rational": uncertain_loop(FloorFreeHeadingPlant.of(disc), evidence=evidence)}


def measure(problem, loop, scale: float, kp: float, ki: float, omega: np.ndarray) -> dict:
    from robust_pi.mu.mixed_lower import mixed_lower_bound
    from robust_pi.tuning.freqdata import closed_loop_response, frequency_data
    from robust_pi.tuning.genplant import build_generalised_plant
    from robust_pi.tuning.pipeline import grid_mu

    w = problem.formulation.weights
    gp = build_generalised_plant(loop, w.performance, w.effort, max(scale, 1e-9))
    upper = grid_mu(replace(problem, gp=gp, loop=loop, omega=omega), kp, ki, performance=False)
    j = int(np.argmax(upper))
    Ms = gp.uncertainty_part(closed_loop_response(frequency_data(gp.system, omega[j:j + 1], gp.period), kp, ki))
    low = mixed_lower_bound(Ms[0], gp.blocks(False), starts=3)
    witness = None if low.perturbation is None else [float(v.real) for v in np.diag(low.perturbation)[:2]]
    return {"peak": float(upper[j]), "at": float(omega[j]), "lower": float(low.lower), "witness": witness,
            "dc": float(upper[0])}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scales", type=float, nargs="+", default=[1.0, 0.5, 0.25, 0.0])
    ap.add_argument("--gains", type=float, nargs="+", help="KP KI pairs (default: four designs)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    gains = GAINS if not args.gains else list(zip(args.gains[::2], args.gains[1::2]))
    start = time.process_time()
    problem, loops = problem_and_loops(args.seed)
    pole = loops["linear"].description["parameters"][1]["range"]
    a0, s = 0.5 * (pole[0] + pole[1]), 0.5 * (pole[1] - pole[0])
    print(f"covering set: pole a in [{pole[0]:.4f}, {pole[1]:.4f}], linear DC floor s/(1 - a0) = {s / (1 - a0):.4f}")
    omega = np.concatenate([[1e-3, 0.1, 1.0], np.geomspace(2.0, 60.0, 30), [100.0, 300.0, 600.0]])
    rows = []
    for scale in args.scales:
        for name, loop in loops.items():
            for kp, ki in gains:
                r = measure(problem, loop, scale, kp, ki, omega)
                rows.append({"scale": scale, "map": name, "kp": kp, "ki": ki, **r})
                wit = "-" if r["witness"] is None else f"({r['witness'][0]:+.3f}, {r['witness'][1]:+.3f})"
                print(f"W_d x {scale:<5g} {name:8s} ({kp:6.2f}, {ki:6.2f}): peak {r['peak']:.4f} at "
                      f"{r['at']:6.3g} rad/s, verified lower {r['lower']:.4f}, witness (d_k, d_pole) {wit}, "
                      f"DC {r['dc']:.4f}", flush=True)
    print(f"{time.process_time() - start:.1f} s CPU")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
