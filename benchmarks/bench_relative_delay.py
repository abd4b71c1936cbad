"""Verified robust-stability μ of the covering set with the delay's error carried relative too.

Run: ``python benchmarks/bench_relative_delay.py [--gains KP KI ...] [--forms relative relative-delay] [--json FILE]``,
or ``python benchmarks/bench_relative_delay.py --outcome GAINS.json [--runs 100] [--seeds 2 3]``,
or ``python benchmarks/bench_relative_delay.py --membership``.

On the default scenario's covering set (robust-pi-covering-maxkp-v1 / -v2: 16 draws + the box's corners, the
rational pole map) prints the proven weight pair of ``misfit = "relative-delay"`` (robust_pi/tuning/relative_delay.py:
|W_r| and |W_d| at a few frequencies, the joint proof's boxes, raises and time, or "cached"), then for each
misfit form and gain pair the upper bound of μ over the uncertainty blocks on bench_pole_map.py's 36-point grid
(10^-3, 0.1, 1 rad/s, 30 points on 2–60 rad/s, 100, 300, 600 rad/s), its peak and frequency, and the verified
lower bound at the peak (robust_pi.mu.mixed_lower: a destabilising perturbation, re-checked), after refining the
peak on REFINE points within a factor 1.5 of its grid frequency (on this set the peak is sharp at high Kp).

``--outcome``: the nonlinear outcome (robust_pi.validation.outcome.run_outcome, N draws per seed) of a tuned
robust-pi/gains@1 file beside the brute-force robust best (20.5, 16.13) of benchmarks/README.md "outcome on the
plant with the gyro low-pass and the ranged latency" (8.80° at 100 draws, seed 2), with the launch-peak ratios.

``--membership``: the covering identification's plants (its measured frequency responses, outliers left out) in
each misfit form's set: rho per plant (robust_pi.tuning.split_misfit.membership_ratios; rho <= 1: a member at
the measured frequencies), the largest rho and the plant it belongs to.
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
GAINS = [(15.06, 19.03), (17.0, 10.0), (17.3, 15.0), (20.5, 10.0), (20.5, 16.13), (22.64, 10.0)]
FORMULATIONS = {"relative": "robust-pi-covering-maxkp-v1.toml", "relative-delay": "robust-pi-covering-maxkp-v2.toml"}
OMEGA = np.concatenate([[1e-3, 0.1, 1.0], np.geomspace(2.0, 60.0, 30), [100.0, 300.0, 600.0]])
REFINE = 41


def problem_of(form: str):
    from robust_pi.formulation import load_formulation
    from robust_pi.io.digest import sha256_file
    from robust_pi.scenario.loader import load_scenario
    from robust_pi.tuning.pipeline import build_problem

    sp = REPO / "scenarios" / "mecanum-heading-v1.toml"
    formulation = load_formulation(REPO / "formulations" / FORMULATIONS[form])
    return build_problem(load_scenario(sp), formulation, seed=0, scenario_sha256=sha256_file(sp))


def measure(problem, kp: float, ki: float) -> dict:
    from robust_pi.mu.mixed_lower import mixed_lower_bound
    from robust_pi.tuning.freqdata import closed_loop_response, frequency_data
    from robust_pi.tuning.pipeline import grid_mu

    gp = problem.gp
    upper = grid_mu(replace(problem, omega=OMEGA), kp, ki, performance=False)
    j = int(np.argmax(upper))
    fine = np.geomspace(OMEGA[j] / 1.5, OMEGA[j] * 1.5, REFINE)       # the peak is sharp: refine around it
    fine_upper = grid_mu(replace(problem, omega=fine), kp, ki, performance=False)
    k = int(np.argmax(fine_upper))
    Ms = gp.uncertainty_part(closed_loop_response(frequency_data(gp.system, fine[k:k + 1], gp.period), kp, ki))
    low = mixed_lower_bound(Ms[0], gp.blocks(False), starts=3)
    return {"grid_peak": float(upper[j]), "grid_at": float(OMEGA[j]), "peak": float(max(fine_upper[k], upper[j])),
            "at": float(fine[k]), "lower": float(low.lower)}


def describe_pair(problem) -> dict:
    plant = problem.loop.description
    rel, w_d = plant["relative"]["weight"], plant["weight"]
    from robust_pi.uncertain.weighting.weights import DiscreteWeight

    W_r = DiscreteWeight(num=tuple(rel["num"]), den=tuple(rel["den"]), dt=rel["dt"])
    W_d = DiscreteWeight(num=tuple(w_d["num"]), den=tuple(w_d["den"]), dt=w_d["dt"])
    at = np.array([1.0, 10.0, 15.0, 30.0, 100.0, 300.0, np.pi / W_r.dt])
    return {"omega": at.tolist(), "W_r": np.abs(W_r.response(at)).tolist(), "W_d": np.abs(W_d.response(at)).tolist(),
            "cover": plant["cover"]["pieces"][0]["condition"]}


BRUTE_FORCE_BEST, BRUTE_FORCE_PEAK = (20.5, 16.13), 8.80


def outcome(gains_path: Path, runs: int, seeds) -> None:
    from robust_pi.scenario import default_scenario_path, load_scenario
    from robust_pi.validation.outcome import OutcomeOptions, run_outcome
    from robust_pi.validation.outcome_report import failure_text

    g = json.loads(gains_path.read_text())
    kp, ki = float(g["kp"]), float(g["ki"])
    scenario = load_scenario(default_scenario_path())
    for seed in seeds:
        start = time.perf_counter()
        o = run_outcome(scenario, {"tuned": (kp, ki), "brute-force best": BRUTE_FORCE_BEST},
                        OutcomeOptions(runs=runs, seed=seed))
        print(f"seed {seed}, {runs} draws ({time.perf_counter() - start:.0f} s wall)")
        for c in o.controllers:
            print(f"  {c.name:18s} launch {c.launch_peak_deg:.2f} deg, heading-step IAE {c.heading_step_iae_deg_s:.1f} "
                  f"deg s, robust {'yes' if c.robust else 'NO: ' + failure_text(c)[:120]}")
        tuned, best = o.controller("tuned"), o.controller("brute-force best")
        print(f"  launch ratio tuned / {BRUTE_FORCE_PEAK} = {tuned.launch_peak_deg / BRUTE_FORCE_PEAK:.3f}, "
              f"tuned / brute-force best on these draws = {tuned.launch_peak_deg / best.launch_peak_deg:.3f}", flush=True)


def membership(forms) -> None:
    from robust_pi.scenario.loader import load_scenario
    from robust_pi.tuning.split_misfit import membership_ratios
    from robust_pi.uncertain.identification.identify import identify_heading_ranges, inlier_rows

    start = time.perf_counter()
    ranges = identify_heading_ranges(load_scenario(REPO / "scenarios" / "mecanum-heading-v1.toml"), runs=16, seed=0,
                                     corners=True)
    rows = inlier_rows(ranges)
    labels = ranges.data.labels or [str(i) for i in range(len(ranges.fits))]
    print(f"identification: {len(rows)} plants in the set ({time.perf_counter() - start:.0f} s wall)")
    measured = (ranges.frequency.omega, ranges.frequency.G[rows])
    for form in forms:
        split = _split_of(form, measured if form == "relative-delay" else None)
        rho = membership_ratios(split, ranges.frequency.omega, ranges.frequency.G[rows])
        worst = int(np.argmax(rho))
        print(f"  {form}: class misfit c = {split.misfit}, max rho {rho.max():.4f} ({labels[rows[worst]]}), "
              f"members {int(np.sum(rho <= 1.0))} of {rho.size}")


def _split_of(form: str, measured=None):
    from robust_pi.io.digest import sha256_file
    from robust_pi.scenario.loader import load_scenario
    from robust_pi.tuning.split_misfit import SplitMisfitPlant
    from robust_pi.uncertain.cache import identified_discrete_plant

    sp = REPO / "scenarios" / "mecanum-heading-v1.toml"
    disc, _, _ = identified_discrete_plant(load_scenario(sp), scenario_sha256=sha256_file(sp), runs=16, seed=0,
                                           corners=True)
    return SplitMisfitPlant.of(disc, rational=True, form=form, measured=measured)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gains", type=float, nargs="+", help="KP KI pairs (default: six designs)")
    ap.add_argument("--forms", nargs="+", default=list(FORMULATIONS), choices=list(FORMULATIONS))
    ap.add_argument("--json", type=Path)
    ap.add_argument("--outcome", type=Path, help="a robust-pi/gains@1 file: run the nonlinear outcome instead")
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--seeds", type=int, nargs="+", default=[2, 3])
    ap.add_argument("--membership", action="store_true", help="the identified plants' membership in each form's set")
    args = ap.parse_args()
    if args.membership:
        membership(args.forms)
        return
    if args.outcome:
        outcome(args.outcome, args.runs, args.seeds)
        return
    gains = GAINS if not args.gains else list(zip(args.gains[::2], args.gains[1::2]))
    rows = []
    for form in args.forms:
        start, cpu = time.perf_counter(), time.process_time()
        problem = problem_of(form)
        print(f"{form}: problem built in {time.perf_counter() - start:.1f} s wall, "
              f"{time.process_time() - cpu:.1f} s CPU (this process)", flush=True)
        if form == "relative-delay":
            pair = describe_pair(problem)
            for w, r, d in zip(pair["omega"], pair["W_r"], pair["W_d"]):
                print(f"  w {w:8.2f} rad/s: |W_r| {r:.4g}, |W_d| {d:.3g}")
            print(f"  cover: {pair['cover']}")
        for kp, ki in gains:
            r = measure(problem, kp, ki)
            rows.append({"form": form, "kp": kp, "ki": ki, **r})
            print(f"  ({kp:6.2f}, {ki:6.2f}): mu_RS {r['grid_peak']:.4f} at {r['grid_at']:6.3g} rad/s on the grid, "
                  f"{r['peak']:.4f} at {r['at']:6.3g} rad/s refined, verified lower {r['lower']:.4f} there", flush=True)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
