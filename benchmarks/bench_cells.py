"""Robust stability over a tau partition of the covering set: per-cell mu_RS, a max-Kp design, a certificate.

Run: ``python benchmarks/bench_cells.py [--cuts 0.02,0.045,0.0687,0.118] [--points 10] [--certify FILE]
[--outcome N]``.

On the default scenario with the covering identification (formulations/robust-pi-covering-v1.toml:
16 draws + corners, seed 0) the identified set is cut along tau (robust_pi.uncertain.weighting.cells: every cell
its own k / delay range through the cloud, own calibrated class misfit, own proven weight; lag-shaped
for the slow cells, robust_pi.uncertain.weighting.shaped). Printed: each cell's ranges, weight status and
membership; the union membership ratio of every identified plant; each cell's grid mu_RS upper bound
(the formulation's 30-point grid and a 200-point grid) at a few gains; the max-Kp design of
robust_pi.tuning.migo over the union (mu_RS <= 1/1.06 on every cell, every corner loop stable).
``--certify FILE``: the stacked robust-stability certificate of the design (robust_pi.tuning.cell_union),
re-checked by the exact checker and written to FILE. ``--outcome N``: the design's worst
split-friction-launch peak on the nonlinear plant (N draws, seed 2) and its robustness verdict.
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
GAINS = ((20.0, 8.0), (26.9, 8.0), (30.0, 8.0), (32.0, 8.0), (35.34, 16.13))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cuts", default="0.02,0.045,0.0687,0.118")
    ap.add_argument("--points", type=int, default=10)
    ap.add_argument("--certify", type=Path, default=None)
    ap.add_argument("--outcome", type=int, default=0)
    args = ap.parse_args()
    from robust_pi.formulation.loader import load_formulation
    from robust_pi.scenario.loader import load_scenario
    from robust_pi.tuning.cell_union import cell_problems, certify_union, union_rs_peak
    from robust_pi.tuning.freqdata import design_grid
    from robust_pi.tuning.migo import RS_HEADROOM, max_gain_design
    from robust_pi.tuning.pipeline import build_problem
    from robust_pi.uncertain.weighting.cells import partition, union_ratios
    from robust_pi.uncertain.identification.identify import identify_heading_ranges, inlier_rows

    scenario = load_scenario(ROOT / "scenarios" / "mecanum-heading-v1.toml")
    formulation = load_formulation(ROOT / "formulations" / "robust-pi-covering-v1.toml")
    t0 = time.perf_counter()
    ranges = identify_heading_ranges(scenario, runs=16, seed=0, corners=True)
    problem = build_problem(scenario, formulation, seed=0)
    t1 = time.perf_counter()
    cells = partition(ranges, tuple(float(x) for x in args.cuts.split(",")))
    t2 = time.perf_counter()
    print(f"identification + covering problem {t1 - t0:.1f} s; cells (calibration + proofs) {t2 - t1:.1f} s")
    for i, c in enumerate(cells):
        d = c.discrete
        print(f"cell {i}: tau [{c.tau[0]*1e3:.1f}, {c.tau[1]*1e3:.1f}] ms, k [{c.k[0]:.3f}, {c.k[1]:.3f}], "
              f"T [{c.delay[0]*1e3:.2f}, {c.delay[1]*1e3:.2f}] ms, {len(c.members)} members, c = {c.creep}, "
              f"tau_x = {c.lag}, weight {d.cover.method}: {d.cover.status.value} (fully proven {d.cover.fully_proven}), "
              f"max rho {c.ratios.max():.3f}")
    F = ranges.frequency
    rows = inlier_rows(ranges)
    rho = union_ratios(cells, F.omega, F.G[rows])
    print(f"union membership: {int(np.sum(rho <= 1.0))}/{len(rows)} identified plants, max rho {rho.max():.3f}")
    problems = cell_problems(problem, cells)
    dense = [dataclasses.replace(p, omega=design_grid(0.001, 628.0, 200, p.gp.period)) for p in problems]
    for kp, ki in GAINS:
        print(f"  ({kp}, {ki}) mu_RS per cell, 30 pts: {np.round(union_rs_peak(problems, kp, ki), 3)}; "
              f"200 pts: {np.round(union_rs_peak(dense, kp, ki), 3)}")
    t3 = time.perf_counter()
    m = max_gain_design(problems[0], bound=1.0 / RS_HEADROOM, kp_slack=0.15, points=args.points, cells=dense)
    print(f"max-Kp design over the union (200-pt grid): Kp {m.kp:.4g}, Ki {m.ki:.4g}, mu_RS {m.mu_rs:.4f} "
          f"(bound {m.bound:.4f}, feasible {m.feasible}, {m.evaluated} pairs, {time.perf_counter() - t3:.1f} s)")
    if args.certify is not None:
        from robust_pi.certificate import certificate_to_json, check_certificate
        from robust_pi.io.atomic import dumps_json

        t4 = time.perf_counter()
        source = {"scenario": scenario.name, "formulation": formulation.name,
                  "uncertain_plant": {"cells": [{"tau": list(c.tau), "k": list(c.k), "delay": list(c.delay),
                                                 "creep": c.creep, "neglected_lag": c.lag,
                                                 "members": list(c.members)} for c in cells]}}
        cert = certify_union(problems, m.kp, m.ki, 1.03 * m.mu_rs, source=source)
        doc = certificate_to_json(cert)
        report = check_certificate(doc)
        args.certify.write_text(dumps_json(doc))
        print(f"stacked certificate: beta {1.03 * m.mu_rs:.4f}, exact check valid {report.valid}, "
              f"{time.perf_counter() - t4:.1f} s -> {args.certify}")
    if args.outcome:
        from robust_pi.validation.outcome import OutcomeOptions, run_outcome

        res = run_outcome(scenario, {"union design": (m.kp, m.ki)}, OutcomeOptions(runs=args.outcome, seed=2))
        c = res.controller("union design")
        best = 5.82   # brute-force robust best on 100 draws, seed 2 (benchmarks/README.md "outcome: brute-force")
        print(f"nonlinear plant ({args.outcome} draws, seed 2): launch peak {c.launch_peak_deg:.2f} deg, heading-step "
              f"IAE {c.heading_step_iae_deg_s:.1f} deg s, robust {c.robust} ({len(c.failures)} failures); "
              f"ratio to the brute-force robust best 5.82 deg (100 draws): {c.launch_peak_deg / best:.3f}")


if __name__ == "__main__":
    main()
