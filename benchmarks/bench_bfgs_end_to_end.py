"""End to end: what routing the callers of the numba D-G driver onto ``batched_bfgs`` would cost.

    PYTHONPATH=. python benchmarks/bench_bfgs_end_to_end.py [--repeats 2] [--json]

The numba driver (robust_pi.mu.jit.bfgs) minimises the smoothed D and D-G bounds of one matrix in
``mu_bounds``, ``mu_sweep`` and ``mixed_bounds_batch``; the numpy driver (robust_pi.mu.batched_bfgs,
a batch axis) does it in the grid D/G step of D-K (robust_pi.mu.grid_dstep). Each case below runs,
in one process, first as the package does, then with every call into the numba driver replaced by
``batched_bfgs`` on the numpy objective (robust_pi.mu.smoothed_dg): ``fast_dg_scalings`` with
``compiled=False`` and the compiled path's temperatures (1e-2, 1e-4, 1e-6), the complex D bound on
its numpy path (``compiled=False``), and for a whole stack of matrices one batched call
(``grid_dstep.fast_dg_step``, every matrix a row) instead of ``mixed_bounds_batch``'s compiled loop.
The replacement is made by rebinding those names for the duration of the run (a measurement of a
layout the package does not have, not a second code path of it).

Cases: the ``mu`` verb in-process on the default tune's closed loop (the shipped identified plant of
the default scenario and formulation, Kp = 15.058583774769337, Ki = 19.034005141311454; a system with
interval coverage) and on the matrix example of docs/formats.md §mu-problem; ``mu_sweep`` of the same
loop on the worst-case replay's grid (80 points, no coverage, robust_pi.validation.replay); the
heading-like loop of robust_pi.mu.examples on its default grid and on bench_mu.py's 500 points; the
certified bounds of those 500 responses in one call. Printed: best-of-``--repeats`` wall seconds
of each, their ratio (numpy / numba) and the bound each found (peak upper, or the largest upper).
The first run of each case (compile or cache load) is excluded.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import tempfile
import time
from pathlib import Path

import numpy as np

from robust_pi.mu import bounds, complex_bound, fast_dg
from robust_pi.mu.examples import heading_loop
from robust_pi.mu.grid_dstep import fast_dg_step
from robust_pi.mu.jit.bound import MIXED_TEMPERATURES
from robust_pi.mu.scalings import Scalings, certified_upper
from robust_pi.mu.sweep import SweepOptions, mu_sweep
from robust_pi.mu.sweep_response import response_with_error
from robust_pi.mu.system import StateSpace

KP, KI = 15.058583774769337, 19.034005141311454
MATRIX_PROBLEM = {"schema": "robust-pi/mu-problem@1", "blocks": [[-1, 0], [1, 0], [1, 1]],
                  "matrix": {"re": [[0.5, 0.2, 0.1], [0.3, -0.4, 0.2], [0.1, 0.1, 0.6]],
                             "im": [[0.0, 0.1, 0.0], [-0.1, 0.0, 0.3], [0.2, 0.0, 0.0]]}}
_PACKAGE = {"fd_layout": fast_dg.diagonal_layout, "fd_scalings": fast_dg.fast_dg_scalings,
            "cb_layout": complex_bound.diagonal_layout, "cb_general": complex_bound._compiled_general}


def _numpy_scalings(m_tilde, structure, *, max_iter=100, temperatures=None, compiled=True):
    return _PACKAGE["fd_scalings"](m_tilde, structure, max_iter=max_iter,
                                   temperatures=temperatures or MIXED_TEMPERATURES, compiled=False)


def _route(numpy: bool) -> None:
    """Rebind the names through which the package reaches the numba driver (module docstring)."""
    fast_dg.diagonal_layout = (lambda s: None) if numpy else _PACKAGE["fd_layout"]
    fast_dg.fast_dg_scalings = _numpy_scalings if numpy else _PACKAGE["fd_scalings"]
    complex_bound.diagonal_layout = (lambda s: None) if numpy else _PACKAGE["cb_layout"]
    complex_bound._compiled_general = (lambda *a, **k: None) if numpy else _PACKAGE["cb_general"]


def _batched_bounds(ms: np.ndarray, structure) -> list[tuple[float, Scalings]]:
    """Certified upper bounds of a stack of matrices from one batched_bfgs call per temperature."""
    s = fast_dg_step(ms, structure, temperatures=MIXED_TEMPERATURES, max_iter=100)
    out = []
    for m, dl, dr, g in zip(ms, s.d_left, s.d_right, s.g):
        scalings = Scalings(d_left=dl, d_right=dr, g=g)
        out.append((certified_upper(m, scalings), scalings))
    return out


def _default_loop() -> tuple[StateSpace, object]:
    from robust_pi.formulation.loader import default_formulation_path, load_formulation
    from robust_pi.io.digest import sha256_file
    from robust_pi.scenario.loader import load_scenario
    from robust_pi.scenario.registry import default_scenario_path
    from robust_pi.tuning.genplant import lower_lft, pi_controller
    from robust_pi.tuning.pipeline import build_problem

    path = default_scenario_path()
    problem = build_problem(load_scenario(path), load_formulation(default_formulation_path()), seed=0,
                            scenario_sha256=sha256_file(path))
    period = problem.loop.period
    m = lower_lft(problem.loop.lft, pi_controller(KP, KI, period), n_meas=1, n_ctrl=1)
    system = StateSpace(a=np.asarray(m.A, float), b=np.asarray(m.B, float), c=np.asarray(m.C, float),
                        d=np.asarray(m.D, float), dt=period)
    return system, problem.loop.blocks


def _verb(folder: Path, name: str, document: dict, key: str):
    from robust_pi.cli.main import run

    (folder / name).write_text(json.dumps(document))

    def call() -> float:
        with contextlib.redirect_stdout(io.StringIO()):
            run(["mu", str(folder / name), "--out", str(folder / f"result-{name}")])
        result = json.loads((folder / f"result-{name}").read_text())
        return result["peak"]["upper"] if key == "peak" else result["upper"]
    return call


def cases(folder: Path) -> dict:
    loop, blocks = _default_loop()
    system = {"A": loop.a.tolist(), "B": loop.b.tolist(), "C": loop.c.tolist(), "D": loop.d.tolist(), "dt": loop.dt}
    replay_grid = np.logspace(-1, np.log10(0.999 * np.pi / loop.dt), 80)
    example, structure = heading_loop()
    grid = np.logspace(-2, 3, 500)
    responses, _ = response_with_error(example.balanced(), grid)
    return {
        "mu verb, default tuned loop (system, coverage)":
            (_verb(folder, "loop.json", {"schema": "robust-pi/mu-problem@1", "blocks": blocks.to_blk(),
                                         "system": system}, "peak"),) * 2,
        "mu verb, matrix example of docs/formats.md": (_verb(folder, "matrix.json", MATRIX_PROBLEM, "upper"),) * 2,
        "mu_sweep, default tuned loop, replay grid (80, no coverage)":
            (lambda: mu_sweep(loop, blocks, replay_grid, SweepOptions(coverage=False)).peak.upper,) * 2,
        "mu_sweep, examples.heading_loop, default grid":
            (lambda: mu_sweep(example, structure).peak.upper,) * 2,
        "mu_sweep, examples.heading_loop, 500 points (bench_mu)":
            (lambda: mu_sweep(example, structure, grid).peak.upper,) * 2,
        "bounds of the 500 responses in one call":
            (lambda: max(u for u, _ in bounds.mixed_bounds_batch(responses, structure)),
             lambda: max(u for u, _ in _batched_bounds(responses, structure))),
    }


def _best(fn, repeats: int) -> tuple[float, float]:
    fn()                                   # compile / load kernels, warm caches
    best, value = np.inf, None
    for _ in range(repeats):
        start = time.perf_counter()
        value = fn()
        best = min(best, time.perf_counter() - start)
    return best, value


def run(repeats: int) -> dict:
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, (package, batched) in cases(Path(tmp)).items():
            _route(False)
            t_numba, v_numba = _best(package, repeats)
            _route(True)
            try:
                t_numpy, v_numpy = _best(batched, repeats)
            finally:
                _route(False)
            results[name] = {"numba_s": t_numba, "batched_bfgs_s": t_numpy, "ratio": t_numpy / t_numba,
                             "bound_numba": v_numba, "bound_batched_bfgs": v_numpy}
    return results


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    results = run(args.repeats)
    if args.json:
        print(json.dumps(results, indent=2))
        return
    print(f"{'case':60s} {'numba s':>8s} {'batched s':>10s} {'ratio':>6s} {'bound (numba / batched)':>32s}")
    for name, r in results.items():
        print(f"{name:60s} {r['numba_s']:8.3f} {r['batched_bfgs_s']:10.3f} {r['ratio']:6.2f} "
              f"{r['bound_numba']:15.10g} / {r['bound_batched_bfgs']:.10g}")


if __name__ == "__main__":
    main()
