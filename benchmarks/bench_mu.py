"""mu bounds benchmark: ratios against slycot ab13md and against a naive per-frequency cvxpy build.

    PYTHONPATH=. python benchmarks/bench_mu.py [--matrices 5] [--repeats 3] [--naive-frequencies 10] [--json]

1. Per matrix (4x4, 8x8, 16x16; 1x1 real, 1x1 complex and full square blocks, which ab13md
   supports): our certified mixed upper bound / ab13md's bound, and our time / ab13md's time
   (default path: solver-free D-G quasi-Newton, robust_pi.mu.fast_dg with the BFGS of
   robust_pi.optim.batched_bfgs; the cvxpy LMI path ``MuOptions(mixed="lmi")`` is timed next to it).
   Each time is the best of ``--repeats`` runs (same for ab13md). "upper" is ``mu_bounds`` given
   a zero lower bound (so it always optimises the upper bound, which is all ab13md computes);
   "+cheap lower" also computes the cheap verified lower bound that ``mu_bounds`` uses to stop
   early; "batch" is ``mixed_bounds_batch`` per matrix. The first (JIT-compile or cache-load)
   call is timed separately and excluded.
   Also a structure ab13md cannot take (repeated real scalars), time only.
2. Median relative gap (upper - lower)/upper over the random matrices, complex and mixed.
3. A 500-frequency sweep of the heading-like closed loop (robust_pi.mu.examples.heading_loop:
   2 real + 1 complex block) with interval coverage, vs a naive sweep that builds a fresh cvxpy
   problem at every frequency and bisects (run on ``--naive-frequencies`` points, time scaled to
   500; the scaling is printed).
CPU seconds of this process are reported next to wall seconds (the machine is shared).
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
import slycot

from robust_pi.mu.bounds import mixed_bounds_batch
from robust_pi.mu.blocks import BlockStructure
from robust_pi.mu.bounds import MuOptions, mu_bounds
from robust_pi.mu.examples import heading_loop
from robust_pi.mu.lmi import DGProblem
from robust_pi.mu.lower import LowerBound
from robust_pi.mu.mixed_lower import cheap_lower_bound
from robust_pi.mu.scalings import certified_upper
from robust_pi.mu.sweep import mu_sweep

SIZES = {
    4: [[-1, 0], [-1, 0], [1, 0], [1, 1]],
    8: [[-1, 0], [-1, 0], [-1, 0], [1, 0], [1, 0], [1, 1], [2, 2]],
    16: [[-1, 0]] * 4 + [[1, 0]] * 4 + [[2, 2], [2, 2], [4, 4]],
}
COMPLEX = {4: [[1, 0]] * 4, 8: [[1, 0]] * 4 + [[2, 2], [2, 2]], 16: [[1, 0]] * 8 + [[4, 4], [4, 4]]}


def _ab13md_args(structure: BlockStructure) -> tuple[np.ndarray, np.ndarray]:
    sizes = np.array([b.rows for b in structure.blocks])
    kinds = np.array([1 if b.kind == "real" else 2 for b in structure.blocks])
    return sizes, kinds


NO_LOWER = LowerBound(lower=0.0, perturbation=None, residual=0.0)


def _timed(fn):
    wall, cpu = time.perf_counter(), time.process_time()
    value = fn()
    return value, time.perf_counter() - wall, time.process_time() - cpu


def _best(fn, repeats: int):
    """(value, best wall seconds, best CPU seconds) over ``repeats`` runs."""
    runs = [_timed(fn) for _ in range(max(1, repeats))]
    return runs[0][0], min(r[1] for r in runs), min(r[2] for r in runs)


def warm_up(rng: np.random.Generator) -> dict[str, float]:
    """First call of each compiled path in this process (numba compile, or load from its cache)."""
    out = {}
    for label, blk in (("mixed", SIZES[4]), ("complex", COMPLEX[4])):
        structure = BlockStructure.from_blk(blk)
        m = rng.standard_normal((4, 4)) + 1j * rng.standard_normal((4, 4))
        out[f"{label}_single_seconds"] = _timed(lambda: mu_bounds(m, structure, lower=NO_LOWER))[1]
        out[f"{label}_batch_seconds"] = _timed(lambda: mixed_bounds_batch(m[None], structure))[1]
    return out


def matrix_rows(count: int, repeats: int, rng: np.random.Generator) -> tuple[list[dict], dict[str, list[float]]]:
    rows, gaps = [], {"complex": [], "mixed": []}
    for n, blk in SIZES.items():
        for label, blocks in (("mixed", blk), ("complex", COMPLEX[n])):
            structure = BlockStructure.from_blk(blocks)
            sizes, kinds = _ab13md_args(structure)
            for _ in range(count):
                m = rng.standard_normal((n, n)) + 1j * rng.standard_normal((n, n))
                upper, t_ours, c_ours = _best(lambda: mu_bounds(m, structure, lower=NO_LOWER), repeats)
                cheap, t_cheap, _ = _best(lambda: mu_bounds(m, structure, lower=cheap_lower_bound(m, structure)), repeats)
                batch, t_batch, _ = _best(lambda: mixed_bounds_batch(m[None], structure), repeats)
                ours, t_full, _ = _timed(lambda: mu_bounds(m, structure))
                lmi, t_lmi, _ = _timed(lambda: mu_bounds(m, structure, MuOptions(mixed="lmi"),
                                                         lower=cheap_lower_bound(m, structure)))
                ref, t_ref, c_ref = _best(lambda: slycot.ab13md(m, sizes, kinds)[0], repeats)
                gaps[label].append(ours.gap)
                rows.append({"n": n, "structure": label, "ours": upper.upper, "ab13md": ref, "value_ratio": upper.upper / ref,
                             "time_ratio_wall": t_ours / t_ref, "time_ratio_cpu": c_ours / max(c_ref, 1e-6),
                             "time_ratio_with_cheap_lower": t_cheap / t_ref, "time_ratio_batch": t_batch / t_ref,
                             "batch_over_single_value": batch[0][0] / upper.upper, "cheap_over_single_value": cheap.upper / upper.upper,
                             "lmi_seconds": t_lmi, "lmi_over_fast": lmi.upper / upper.upper,
                             "seconds": t_ours, "seconds_with_cheap_lower": t_cheap, "batch_seconds": t_batch,
                             "seconds_with_lower": t_full, "ab13md_seconds": t_ref,
                             "gap": ours.gap, "method": upper.upper_method})
    return rows, gaps


def repeated_real_rows(count: int, rng: np.random.Generator) -> list[dict]:
    structure = BlockStructure.from_blk([[-2, 0], [-2, 0], [1, 0], [2, 2]])
    out = []
    for _ in range(count):
        m = rng.standard_normal((7, 7)) + 1j * rng.standard_normal((7, 7))
        ours, t, _ = _timed(lambda: mu_bounds(m, structure))
        upper, t_upper, _ = _best(lambda: mu_bounds(m, structure, lower=NO_LOWER), 3)
        out.append({"seconds": t, "gap": ours.gap, "upper_seconds": t_upper, "upper": upper.upper})
    return out


def naive_point(m: np.ndarray, structure: BlockStructure, low: float, high: float, rtol: float = 2e-5) -> float:
    """The baseline being replaced: a fresh cvxpy problem, built and canonicalised again for
    every bisection step (same formulation, solver settings and fallbacks, no reuse)."""
    scale = high
    while high - low > rtol * high:
        level = 0.5 * (low + high)
        trial = DGProblem(structure).solve(m / scale, level / scale)
        if trial.t < 0:
            high = level
        else:
            low = level
    return high


def sweep_rows(naive_count: int) -> dict:
    system, structure = heading_loop()
    grid = np.logspace(-2, 3, 500)
    result, wall, cpu = _timed(lambda: mu_sweep(system, structure, grid))
    methods = [p.upper_method for p in result.points]
    sample = grid[np.linspace(0, len(grid) - 1, naive_count).astype(int)]
    responses = system.response(sample)

    def naive():
        return [naive_point(m, structure, 0.0, np.linalg.norm(m, 2)) for m in responses]

    naive_values, naive_wall, naive_cpu = _timed(naive)
    return {"sweep_seconds_wall": wall, "sweep_seconds_cpu": cpu, "points": len(result.points),
            "lmi_points": methods.count("mixed-DG"), "borrowed_points": methods.count("mixed-DG (neighbour's scalings)"),
            "peak_upper": result.peak.upper, "peak_upper_all_frequencies": result.peak_upper,
            "peak_lower": float(max(result.lower)), "peak_frequency": result.peak.frequency,
            "coverage": result.coverage_json()["kind"], "level": result.level,
            "naive_frequencies": naive_count, "naive_seconds_for_500": naive_wall * 500 / naive_count,
            "naive_cpu_seconds_for_500": naive_cpu * 500 / naive_count,
            "speedup_vs_naive": naive_wall * 500 / naive_count / wall}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--matrices", type=int, default=5)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--naive-frequencies", type=int, default=10)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    rng = np.random.default_rng(2026)
    first_calls = warm_up(np.random.default_rng(1))
    rows, gaps = matrix_rows(args.matrices, args.repeats, rng)
    repeated = repeated_real_rows(args.matrices, rng)
    sweep = sweep_rows(args.naive_frequencies)
    report = {"first_calls": first_calls, "matrices": rows, "repeated_real": repeated, "sweep": sweep,
              "median_gap": {k: float(np.median(v)) for k, v in gaps.items()}}
    if args.json:
        print(json.dumps(report, indent=2))
        return
    print("first calls (JIT compile or cache load, excluded below):",
          ", ".join(f"{k} {v:.2f} s" for k, v in first_calls.items()))
    print("per-matrix upper bound vs slycot ab13md (medians over", args.matrices, "matrices, best of",
          args.repeats, "runs each)")
    print("('upper': the upper bound alone, as ab13md computes only an upper bound; '+cheap': with the cheap")
    print(" verified lower bound mu_bounds uses to stop early; 'batch': mixed_bounds_batch per matrix;")
    print(" 'with lower' adds the full lower-bound search with its verified perturbation)")
    print(f"{'n':>3} {'structure':>8} {'ours/ab13md value':>18} {'ratio upper':>12} {'ratio +cheap':>13} "
          f"{'ratio batch':>12} {'ours s':>8} {'ab13md s':>9} {'with lower s':>13} {'LMI path s':>11} {'LMI/fast value':>15}")
    for n in SIZES:
        for label in ("mixed", "complex"):
            sel = [r for r in rows if r["n"] == n and r["structure"] == label]
            med = {k: np.median([r[k] for r in sel]) for k in (
                "value_ratio", "time_ratio_wall", "time_ratio_with_cheap_lower", "time_ratio_batch", "seconds",
                "ab13md_seconds", "seconds_with_lower", "lmi_seconds", "lmi_over_fast")}
            print(f"{n:>3} {label:>8} {med['value_ratio']:>18.9f} {med['time_ratio_wall']:>12.2f} "
                  f"{med['time_ratio_with_cheap_lower']:>13.2f} {med['time_ratio_batch']:>12.2f} {med['seconds']:>8.4f} "
                  f"{med['ab13md_seconds']:>9.4f} {med['seconds_with_lower']:>13.3f} {med['lmi_seconds']:>11.3f} "
                  f"{med['lmi_over_fast']:>15.6f}")
    worst = max(rows, key=lambda r: r["value_ratio"])
    print(f"worst ours/ab13md value {worst['value_ratio']:.9f} ({worst['n']}x{worst['n']} {worst['structure']}); "
          f"max time ratio (upper) {max(r['time_ratio_wall'] for r in rows if r['n'] <= 8):.2f} at n <= 8")
    print(f"repeated real scalars [[-2,0],[-2,0],[1,0],[2,2]] (ab13md: unsupported): upper bound alone median "
          f"{np.median([r['upper_seconds'] for r in repeated]):.4f} s; with the full lower bound "
          f"{np.median([r['seconds'] for r in repeated]):.3f} s, median gap {np.median([r['gap'] for r in repeated]):.2e}")
    print(f"median gap (upper-lower)/upper: complex {report['median_gap']['complex']:.2e}, mixed {report['median_gap']['mixed']:.2e}")
    print(f"500-frequency sweep of the heading-like loop with coverage: {sweep['sweep_seconds_wall']:.2f} s wall "
          f"({sweep['sweep_seconds_cpu']:.2f} s CPU), {sweep['points']} points, {sweep['lmi_points']} D-G points, "
          f"{sweep['borrowed_points']} borrowed; peak {sweep['peak_upper']:.6f} (lower {sweep['peak_lower']:.6f}) at "
          f"{sweep['peak_frequency']:.3f} rad/s; coverage {sweep['coverage']} at level {sweep['level']:.6f} "
          f"(all-frequency peak upper bound: {sweep['peak_upper_all_frequencies']})")
    print(f"naive per-frequency cvxpy rebuild + bisection: {sweep['naive_seconds_for_500']:.1f} s for 500 "
          f"(measured on {sweep['naive_frequencies']} points, scaled); speed-up {sweep['speedup_vs_naive']:.1f}x")


if __name__ == "__main__":
    main()
