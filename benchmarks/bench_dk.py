"""Benchmark: structured PI vs the full-order D-K baseline (issue 5 items 3 and 5).

Run: ``python benchmarks/bench_dk.py [--out DIR] [--dense N]``. On the default scenario and formulation (seed 0)
it runs the tune's design step (structured μ-synthesis of the PI), then the full-order classical
D-K (robust_pi.fullorder.iteration) twice — from the unscaled problem (D = I) and with its first D step
taken on the tuned PI's loop — and prints, for each, the verified grid μ peak (mixed μ, real blocks
real, ``dg_step`` 3 passes on the formulation's design grid: the same evaluation as the PI's),
controller orders, iterations, times, and the ratio μ(tuned PI)/μ(full order) against the target
≤ 1.10; then all three controllers re-checked with the independent μ engine (robust_pi.mu.mu_bounds:
upper and lower bounds) on the design grid and on a denser N-point grid (default 60; 0 skips) to
show whether either exploits the design grid. With ``--out`` the better full-order controller is
written as DIR/controller.json
(robust-pi/controller@1). Progress of the D-K goes to stderr. Numbers are recorded by hand in
benchmarks/README.md ("## full-order D-K baseline").
"""

from __future__ import annotations

import hashlib
import os
import sys
import time

import numpy as np


def main(argv: list[str]) -> None:
    from robust_pi.scenario import default_scenario_path, load_scenario
    from robust_pi.fullorder.iteration import DkOptions, full_order_controller
    from robust_pi.formulation.loader import default_formulation_path, load_formulation
    from robust_pi.tuning.pipeline import build_problem, design_problem, grid_mu

    scenario_path = default_scenario_path()
    sha = hashlib.sha256(open(scenario_path, "rb").read()).hexdigest()
    t0 = time.perf_counter()
    problem = build_problem(load_scenario(scenario_path), load_formulation(default_formulation_path()), seed=0,
                            scenario_sha256=sha)
    t1 = time.perf_counter()
    _line(f"load average {os.getloadavg()[0]:.2f}; plant ({problem.plant_cache or 'no'} cache) {t1 - t0:.1f} s; "
          f"generalised plant order {problem.gp.system.nstates}, blocks {problem.gp.blk_robust_performance}, "
          f"grid {problem.omega.size} points")
    problem, d, _ = design_problem(problem, seed=0)   # as robust-pi tune: honours a level search
    t2 = time.perf_counter()
    mu_pi = float(np.max(grid_mu(problem, d.kp, d.ki)))
    _line(f"structured PI (tune design step)  {t2 - t1:7.1f} s   Kp = {d.kp:.4g}, Ki = {d.ki:.4g}, "
          f"grid mu {d.value:.4g} (fresh 3-pass D-G step: {mu_pi:.4g})")
    runs = {}
    for name, opts in (("from D = I", DkOptions(iterations=8, patience=2, progress=True)),
                       ("first D from the tuned PI", DkOptions(iterations=8, patience=2, progress=True,
                                                               initial_pi=(d.kp, d.ki)))):
        ta = time.perf_counter()
        r, A, B, C, D = full_order_controller(problem, options=opts)
        runs[name] = (r, (A, B, C, D))
        _line(f"full-order D-K, {name:26s} {time.perf_counter() - ta:7.1f} s   mu {r.mu_peak:.4g}, order {r.order} "
              f"(best D-K iterate order {r.full_order}; balanced truncation {r.reduced}), {r.iterations} iterations "
              f"{[round(h, 4) for h in r.history]}, gammas {[round(g, 4) for g in r.gammas]}, "
              f"fit orders {list(r.fit_orders)}, {r.status.value}; ratio PI / full = {mu_pi / r.mu_peak:.3f} "
              f"(target <= 1.10)")
    best_name = min(runs, key=lambda k: runs[k][0].mu_peak)
    _line(f"  note: {runs[best_name][0].note}")
    dense = int(argv[argv.index("--dense") + 1]) if "--dense" in argv else 60
    if dense:
        _dense_check(problem, d, runs, dense)
    if "--out" in argv:
        from robust_pi.export.controller import controller_document, write_controller

        r, (A, B, C, D) = runs[best_name]
        out = argv[argv.index("--out") + 1]
        os.makedirs(out, exist_ok=True)
        doc = controller_document(A, B, C, D, dt=problem.gp.period, mu_peak=r.mu_peak,
                                  provenance={"method": f"full-order D-K ({best_name})", "scenario": scenario_path.name
                                              if hasattr(scenario_path, "name") else str(scenario_path),
                                              "scenario_sha256": sha, "seed": 0, "note": r.note})
        _line(f"  wrote {write_controller(os.path.join(out, 'controller.json'), doc)}")


def _dense_check(problem, d, runs, points: int) -> None:
    """Independent re-check with robust_pi.mu.mu_bounds (MU's engine: mixed upper bound and a lower
    bound with a witness) on the design grid and on a denser log grid over the formulation's range.
    ``dg_step`` falls back to a loose complex bound where Clarabel does not report "optimal" (seen:
    1.06 at 17.3 rad/s where mu_bounds gives upper = lower = 0.752), so its peaks can be high."""
    import control

    from robust_pi.mu import mu_bounds
    from robust_pi.tuning.freqdata import design_grid
    from robust_pi.tuning.genplant import lower_lft, pi_controller

    f, T, gp = problem.formulation.frequency, problem.gp.period, problem.gp
    structure = gp.blocks(performance=True)
    loops = {"PI": pi_controller(d.kp, d.ki, T)}
    loops.update({f"full ({name})": control.ss(A, B, -C, -D, T) for name, (r, (A, B, C, D)) in runs.items()})
    grids = (("design grid", problem.omega), (f"dense {points}-point grid", design_grid(f.lo, f.hi, points, T)))
    for label, omega in grids:
        ta = time.perf_counter()
        peaks = {}
        for name, K in loops.items():
            cl = lower_lft(gp.system, K, n_meas=1, n_ctrl=1)
            b = [mu_bounds(cl(np.exp(1j * w * T)), structure) for w in omega]
            peaks[name] = (max(x.upper for x in b), max(x.lower for x in b))
        pi_up = peaks["PI"][0]
        text = "; ".join(f"{n} upper {u:.4g} lower {lo:.4g}" + ("" if n == "PI" else f" (ratio {pi_up / u:.3f})")
                         for n, (u, lo) in peaks.items())
        _line(f"robust_pi.mu on the {label} ({time.perf_counter() - ta:.0f} s): {text}")


def _line(text: str) -> None:
    print(text, flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
