"""Benchmark of ``robust-pi tune`` on the default scenario (run: python benchmarks/bench_tune.py).

Prints the wall time of each stage (the uncertain plant: from the validated disk cache when an
entry exists, else identified on the slip plant and stored; structured μ-synthesis, the
multi-model H∞ tune, certification, the baseline's grid μ, the plots, the full-order D-K baseline
unless ``--no-full-order``) and
the robust-performance μ upper bound (design grid) of the tuned PI against the scenario's
traditional (SIMC) PI and the full-order D-K controller, with the ratios. The numbers are recorded by hand in benchmarks/README.md ("## tune").

``python benchmarks/bench_tune.py --cli`` instead times the whole ``robust-pi tune`` command as
the user runs it (fresh processes, imports included), first with an empty plant cache (cold:
identification, calibration and the sampled-data cover proof) and then again with it (warm),
the cache in a temporary directory (ROBUST_PI_CACHE), and checks that both gains.json are equal.
It prints wall and CPU (user + sys) time of each run: on the shared machine the CPU time is the
less load-dependent number.

``python benchmarks/bench_tune.py --stages`` runs ``robust-pi tune --quiet`` (the default scenario, plant
cache and numba cache as they are) in this process with a timer around each step of
robust_pi.tuning.run, in whichever process runs it (the tune's helper process too): wall interval and
CPU seconds (process_time) of every step, then the two chains of the critical path in CPU seconds: this
process's whole CPU (its simulation threads counted), and its CPU until the design ends plus the
helper's CPU after it. On two idle cores the wall time is about the longer chain; on a shared machine
the wall times are inflated (and, with the kernel's autogroup scheduling, the two processes of one
command share one group's CPU time), so the CPU chains are the better estimate.

``python benchmarks/bench_tune.py --cli --root CHECKOUT [--repeat N]`` compares another checkout's
package (e.g. a copy of main) with this one: after one run of each to fill their caches, N warm runs
of each, alternating (``root`` first), every output file of each run compared byte for byte with
the first run of ``root``; it prints every run and the means.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def main(full_order: bool = True) -> None:
    from robust_pi.io.digest import sha256_file
    from robust_pi.scenario import default_scenario_path, load_scenario
    from robust_pi.tuning.certify_gains import certify_gains
    from robust_pi.fullorder.iteration import full_order_dk
    from robust_pi.formulation.loader import default_formulation_path, load_formulation
    from robust_pi.tuning.multimodel import multimodel_hinf
    from robust_pi.tuning.pipeline import build_problem, design_problem, grid_mu
    from robust_pi.report.tune_plots import plots

    scenario = load_scenario(default_scenario_path())
    formulation = load_formulation(default_formulation_path())
    t0 = time.perf_counter()
    problem = build_problem(scenario, formulation, seed=0, scenario_sha256=sha256_file(default_scenario_path()))
    t1 = time.perf_counter()
    _line(f"uncertain plant (disk cache: {problem.plant_cache})  {t1 - t0:8.2f} s")
    problem, d, _ = design_problem(problem, seed=0)   # as robust-pi tune: honours a level search
    t2 = time.perf_counter()
    _line(f"structured mu-synthesis (D-K)      {t2 - t1:8.2f} s   Kp = {d.kp:.4g}, Ki = {d.ki:.4g}, "
          f"grid mu {d.value:.4g}, history {[round(h, 4) for h in d.musyn.history]}, "
          f"K steps {[m.value for m in d.musyn.k_steps]}")
    mm = multimodel_hinf(problem, seed=0)
    t3 = time.perf_counter()
    _line(f"multi-model H-inf tune             {t3 - t2:8.2f} s   Kp = {mm.kp:.4g}, Ki = {mm.ki:.4g}, gamma = {mm.gamma:.4g}")
    outcome = certify_gains(problem, d.kp, d.ki, mu_grid=d.value, source={})
    t4 = time.perf_counter()
    _line(f"certification (GKYP cover)         {t4 - t3:8.2f} s   certified beta = {outcome.beta}")
    reuse = d.musyn.starts[0] == problem.baseline
    mu_base = float(np.max(grid_mu(problem, *problem.baseline, after=d.musyn.first if reuse else None)))
    t5 = time.perf_counter()
    _line(f"baseline mu (grid)                 {t5 - t4:8.2f} s")
    plots(problem, d.kp, d.ki, problem.omega, d.musyn.upper, d.musyn.upper)
    t6 = time.perf_counter()
    _line(f"plots                              {t6 - t5:8.2f} s")
    _line(f"tune + certify (D-K, certificate, baseline mu, plots; excl. plant and multi-model) "
          f"{t2 - t1 + t4 - t3 + t6 - t4:8.2f} s   (target < 10 s)")
    mu_mm = float(np.max(grid_mu(problem, mm.kp, mm.ki)))
    _line(f"mu peak (grid): tuned {d.value:.4g}, multi-model {mu_mm:.4g}, traditional {mu_base:.4g}; "
          f"ratio tuned/traditional = {d.value / mu_base:.3f}")
    if not full_order:
        return
    t5 = time.perf_counter()
    full = full_order_dk(problem.gp, problem.omega, iterations=1)
    t6 = time.perf_counter()
    _line(f"full-order D-K (hinfsyn)           {t6 - t5:8.2f} s   mu peak {full.mu_peak:.4g}, order {full.order}, "
          f"history {[round(h, 4) for h in full.history]}; ratio tuned PI / full-order = {d.value / full.mu_peak:.3f} "
          f"(target <= 1.10)")
    _line(f"  ({full.note})")


def cli() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "ROBUST_PI_CACHE": str(Path(tmp) / "cache")}
        gains = []
        for name in ("cold", "warm"):
            out = Path(tmp) / name
            t0, c0 = time.perf_counter(), _children_cpu()
            proc = subprocess.run([sys.executable, "-m", "robust_pi.cli.main", "tune", "--quiet", "--out", str(out)],
                                  env=env, check=False)
            wall, cpu = time.perf_counter() - t0, _children_cpu() - c0
            gains.append((out / "gains.json").read_bytes())
            cache = [line for line in (out / "report.md").read_text().splitlines() if line.startswith("Identified")]
            _line(f"robust-pi tune, {name} cache: {wall:8.2f} s wall, {cpu:8.2f} s CPU (user + sys), "
                  f"exit {proc.returncode}; {cache[0]}")
        _line(f"gains.json identical cold/warm: {gains[0] == gains[1]}; target tune + certify < 10 s")


REPOSITORY = Path(__file__).resolve().parents[1]


def _tune_once(root: Path, out: Path, env: dict) -> tuple[float, float, int]:
    """One ``robust-pi tune --quiet --out out`` of ``root``'s package in a child process: (wall, CPU, exit)."""
    env = {**env, "PYTHONPATH": os.pathsep.join(p for p in (str(root), os.environ.get("PYTHONPATH")) if p)}
    t0, c0 = time.perf_counter(), _children_cpu()
    proc = subprocess.run([sys.executable, "-m", "robust_pi.cli.main", "tune", "--quiet", "--out", str(out)],
                          env=env, cwd=str(root), check=False)
    return time.perf_counter() - t0, _children_cpu() - c0, proc.returncode


def _files(folder: Path) -> dict[str, bytes]:
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def compare_cli(root: Path, repeat: int) -> None:
    """Warm ``robust-pi tune`` of ``root`` against this checkout, alternating (module docstring)."""
    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "ROBUST_PI_CACHE": str(Path(tmp) / "cache")}
        runs = {"root": [], "this": []}
        reference = None
        for i in range(repeat + 1):
            for name, package in (("root", root), ("this", REPOSITORY)):
                out = Path(tmp) / f"{name}-{i}"
                wall, cpu, code = _tune_once(package, out, env)
                files = _files(out)
                reference = reference or files
                same = files == reference
                load = os.getloadavg()[0]
                _line(f"{'fill' if i == 0 else f'run {i}'} {name:4s} ({package}): {wall:7.2f} s wall, {cpu:7.2f} s CPU, "
                      f"exit {code}, load {load:.1f}; {len(files)} files byte-identical to root's first run: {same}")
                if i:
                    runs[name].append((wall, cpu))
        for name, values in runs.items():
            walls, cpus = zip(*values)
            _line(f"{name}: mean {np.mean(walls):.2f} s wall, {np.mean(cpus):.2f} s CPU over {len(values)} warm runs")


def _children_cpu() -> float:
    import resource

    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _line(text: str) -> None:
    print(text, flush=True)


#: (module, attribute) of every step timed by ``stages`` (a function submitted to the helper is timed in
#: the helper: the wrapper replaces it under its own name, so it pickles by reference as before)
STEPS = (("robust_pi.tuning.run", "build_problem"), ("robust_pi.tuning.run", "compile_engine"),
         ("robust_pi.tuning.run", "design_problem"), ("robust_pi.tuning.musyn", "dk_runs"),
         ("robust_pi.tuning.run", "grid_mu"), ("robust_pi.tuning.run", "front_pool"),
         ("robust_pi.validation.outcome", "named_outcome"), ("robust_pi.tuning.run", "margin_front"),
         ("robust_pi.tuning.margins", "corner_margins"), ("robust_pi.tuning.run", "front_plot"),
         ("robust_pi.tuning.run_jobs", "warm_certificate"), ("robust_pi.tuning.run_jobs", "certificate_file"),
         ("robust_pi.report.tune_plots", "plots"), ("robust_pi.tuning.run", "report_markdown"))


def stages() -> None:
    """``robust-pi tune --quiet`` in this process with every step of ``STEPS`` timed (module docstring)."""
    import functools
    import importlib

    t0 = time.perf_counter()
    run_module = importlib.import_module("robust_pi.tuning.run")
    main_pid, records = os.getpid(), []
    read, write = os.pipe()

    def timed(fn, name):
        @functools.wraps(fn)
        def inner(*args, **kwargs):
            start, cpu = time.perf_counter() - t0, time.process_time()
            try:
                return fn(*args, **kwargs)
            finally:
                now = time.process_time()
                line = f"{os.getpid()} {name} {start:.3f} {time.perf_counter() - t0:.3f} {now - cpu:.3f} {now:.3f}\n"
                os.write(write, line.encode())   # one short write: whole lines from both processes
        return inner

    for module_name, name in STEPS:
        module = importlib.import_module(module_name)
        original = getattr(module, name)
        wrapped = timed(original, name)
        for holder in (module, run_module, importlib.import_module("robust_pi.tuning.pipeline")):
            if getattr(holder, name, None) is original:   # every name the step is called by
                setattr(holder, name, wrapped)
    imports_cpu = time.process_time()
    _line(f"imports of robust_pi.tuning.run: {time.perf_counter() - t0:.2f} s wall, {imports_cpu:.2f} s CPU "
          "(interpreter start included)")
    from robust_pi.cli.main import run

    argv, sys.argv = sys.argv, ["robust-pi", "tune", "--quiet", "--out", tempfile.mkdtemp(prefix="bench-tune-")]
    try:
        run()
    except SystemExit:
        pass
    finally:
        sys.argv = argv
    total_cpu = time.process_time()
    os.close(write)
    with os.fdopen(read) as stream:
        records = [line.split() for line in stream.read().splitlines()]
    design_end = main_until_design = None
    for pid, name, start, end, cpu, cpu_now in records:
        who = "main  " if int(pid) == main_pid else "helper"
        _line(f"  {who} {name:18s} {float(start):7.2f} - {float(end):7.2f} s   CPU {float(cpu):6.2f} s")
        if name == "design_problem":
            design_end, main_until_design = float(end), float(cpu_now)
    helper_after = sum(float(c) for p, n, s_, e, c, _ in records if int(p) != main_pid and float(s_) >= design_end)
    _line(f"chains (CPU s): this process {total_cpu:.2f}; this process until the design ends "
          f"{main_until_design:.2f} + the helper after it {helper_after:.2f} = {main_until_design + helper_after:.2f}")


def _option(name: str, default=None):
    args = sys.argv[1:]
    return args[args.index(name) + 1] if name in args else default


if __name__ == "__main__":
    if "--stages" in sys.argv[1:]:
        stages()
    elif "--cli" in sys.argv[1:] and _option("--root"):
        compare_cli(Path(_option("--root")).resolve(), int(_option("--repeat", 3)))
    elif "--cli" in sys.argv[1:]:
        cli()
    else:
        main(full_order="--no-full-order" not in sys.argv[1:])
