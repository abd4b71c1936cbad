"""The scheduled loop's hull certificate (robust_pi.schedule_design.hull) on the identified plant of the default
scenario, for the node tables of the shipped schedule formulations: what is proven, why not, and how long it takes.

Run: ``python benchmarks/bench_hull.py [--formulations scheduled-pi-v1 scheduled-pi-joint-v1]``.

For each formulation (its [schedule] kp, ki as recorded), the identified uncertain plant is built as ``tune``
builds it (shipped/cached), then ``hull_certificate``: the nominal attempt, then the real-parameter box (lifted
vertex cover). Printed per attempt: proven (and the exact re-check from the entry's own data), the number of
vertex matrices, the wall time, the reason, and for the box its diagnosis (lifted vertices with no Lyapunov matrix
alone, unstable switching at the physical corners). As a baseline the same nominal vertices are given to the plain
LMI of robust_pi.certificate.solve.quadratic before conditioning (min t, A_vᵀPA_v − P ⪯ tI, P ⪰ I), whose solver
status is printed.
"""

from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]


def plain_status(vertices) -> str:
    """Clarabel's status on the unconditioned slack LMI (the formulation used before quadratic_discrete)."""
    import cvxpy as cp

    n = vertices[0].shape[0]
    P, t = cp.Variable((n, n), symmetric=True), cp.Variable()
    cons = [P >> np.eye(n), t >= -1]
    for A in vertices:
        L = A.T @ P @ A - P
        cons.append(cp.symmetric_wrap((L + L.T) / 2) << t * np.eye(n))
    problem = cp.Problem(cp.Minimize(t), cons)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            problem.solve(solver=cp.CLARABEL)
        except cp.error.SolverError as exc:
            return f"solver error ({exc})"
    return f"{problem.status}, t = {float(t.value):.3g}" if t.value is not None else problem.status


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--formulations", nargs="+", default=["scheduled-pi-v1", "scheduled-pi-joint-v1"])
    args = parser.parse_args()
    from robust_pi.formulation.loader import load_formulation
    from robust_pi.io.digest import sha256_file
    from robust_pi.scenario import default_scenario_path, load_scenario
    from robust_pi.schedule_design.hull import (extreme_pairs, hull_certificate, hull_words, incremental_loop_matrix,
                                                recheck)
    from robust_pi.tuning.pipeline import build_problem

    path = default_scenario_path()
    for name in args.formulations:
        form = load_formulation(REPO / "formulations" / f"{name}.toml")
        loop = build_problem(load_scenario(path), form, seed=0, scenario_sha256=sha256_file(path)).loop
        kp, ki = np.array(form.schedule.kp), np.array(form.schedule.ki)
        pairs = extreme_pairs(sorted(set(zip(kp.ravel().tolist(), ki.ravel().tolist()))))
        nominal = [incremental_loop_matrix(loop.nominal, a, b, loop.period) for a, b in pairs]
        print(f"== {name}: {len(set(zip(kp.ravel(), ki.ravel())))} distinct node pairs, {len(pairs)} hull vertices")
        print(f"   plain LMI on the nominal vertices: {plain_status(nominal)}")
        start = time.perf_counter()
        hull = hull_certificate(loop, kp, ki)
        wall = time.perf_counter() - start
        for a in hull["attempts"]:
            count = len(a.get("vertex_matrices") or []) or "-"
            print(f"   {a['plants']}: proven={a['proven']} (exact re-check {recheck(a)}), vertex matrices {count}")
            print(f"      reason: {a['reason']}")
            diag = a.get("diagnosis")
            if diag:
                for v in diag["vertices_without_lyapunov_alone"]:
                    print(f"      alone, lifted vertex {v['lifted_vertex']}: {v['reason'][:110]}")
                for c in diag["unstable_switching_at_corners"]:
                    print(f"      unstable switching at δ = {c['delta']}: {c['pairs']} dwell {c['dwell']}, "
                          f"spectral radius {c['spectral_radius']:.5g}")
        print(f"   hull_certificate wall time {wall:.2f} s")
        print(f"   words: {hull_words(hull)}")


if __name__ == "__main__":
    main()
