"""Identification with the box's corners: the fits and proof on the machine's cores against one process.

Run: ``python benchmarks/bench_identify_speed.py [--formulation FILE] [--repeat N] [--cold-numba] [--root CHECKOUT]``.

What is timed is the identification step of ``robust-pi tune`` on an empty plant cache for the
formulation's ``[identification]`` (default formulations/robust-pi-covering-v1.toml: 16 draws, the
box's corners, each also on the low-mu patch) on the default scenario: identify_heading_ranges,
calibrate (the chosen weight's rigorous sampled-data cover included) and the plant document.
Two variants in this process, alternating, every in-process cache emptied before each:

* ``one process``: ``robust_pi.io.fork_map.limit_workers(1)``, every step fit, frequency fit and
  theta-band of the sampled-data proof in this process, one after the other (the code path before
  the fork pool);
* ``cores``: the default, those maps on a fork pool of one worker per core.

For each it prints wall time and CPU time (user + sys of this process and of the pool workers it
reaped: resource.RUSAGE_CHILDREN), split into the simulations, the fits, the sampled-data proof and
the rest, and whether the two plant documents are byte-identical. The ratio printed is one process
/ cores, of wall and of CPU. Both variants include calibrate's reuse of the chosen candidate's grid
design (identify.with_sampled_proof); ``--root CHECKOUT`` measures the whole change instead: that
checkout's identification (e.g. a ``git archive`` of the commit before) and this one's, each in a
fresh child process, alternating, with their documents compared. ``--cold-numba`` first runs the
identification once in a child process with an empty ``NUMBA_CACHE_DIR`` (the engine compiled as
on a fresh installation). Numbers: benchmarks/README.md "identification with the corners".
"""

from __future__ import annotations

import argparse
import functools
import os
import resource
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

REPOSITORY = Path(__file__).resolve().parents[1]
DEFAULT_FORMULATION = REPOSITORY / "formulations" / "robust-pi-covering-v1.toml"


def cpu_now() -> float:
    """User + sys CPU seconds of this process and its reaped children."""
    own, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


class StageClock:
    """Wall and CPU seconds spent inside wrapped functions, by stage (outermost call only)."""

    def __init__(self):
        self.spent = defaultdict(lambda: [0.0, 0.0])
        self._depth = 0

    def wrap(self, module, name: str, stage: str, *, generator: bool = False) -> None:
        """Time ``module.name`` as ``stage``; ``generator``: it returns an iterator, consumed inside the timing."""
        inner = getattr(module, name)
        if generator:
            lazy = inner

            def inner(*args, **kwargs):
                return iter(list(lazy(*args, **kwargs)))

        @functools.wraps(inner)
        def timed(*args, **kwargs):
            if self._depth:
                return inner(*args, **kwargs)
            self._depth += 1
            t, c = time.perf_counter(), cpu_now()
            try:
                return inner(*args, **kwargs)
            finally:
                self._depth -= 1
                self.spent[stage][0] += time.perf_counter() - t
                self.spent[stage][1] += cpu_now() - c

        setattr(module, name, timed)


def instrument() -> StageClock:
    """Wrap the simulations, the fits and the sampled-data proof where identify.py calls them."""
    import robust_pi.uncertain.identification.experiments as experiments
    import robust_pi.uncertain.identification.identify as identify
    import robust_pi.uncertain.proofs.sampled_claim as claim

    clock = StageClock()
    for name in ("run_step_experiments", "run_sine_experiments"):
        clock.wrap(identify, name, "simulations")
    clock.wrap(experiments, "open_loop_yaw_experiment", "simulations")   # the sine runs' own engine calls
    clock.wrap(identify, "step_fits", "fits")
    clock.wrap(identify, "ordered_map", "fits", generator=True)   # the frequency fits (step fits: inside step_fits)
    clock.wrap(claim, "prove_sampled_cover", "sampled-data proof")
    return clock


def clear_caches() -> None:
    """Empty every in-process cache of identification and the proofs (so each variant computes all)."""
    import robust_pi.uncertain.weighting.design as design
    import robust_pi.uncertain.identification.identify as identify
    import robust_pi.uncertain.proofs.sampled_claim as claim

    for cached in (identify._identify, identify._identified_plant, identify._identified_discrete):
        cached.cache_clear()
    claim._CACHE.clear()
    design._SAMPLED_CACHE.clear()


def identification(scenario, spec, seed: int) -> bytes:
    """The cold identification step of tune: the plant-cache document's bytes."""
    from robust_pi.io.atomic import dumps_json
    from robust_pi.uncertain.identification.identify import calibrate, identify_heading_ranges
    from robust_pi.uncertain.summary import identification_document

    ranges = identify_heading_ranges(scenario, runs=spec.runs, seed=seed, corners=spec.corners)
    return dumps_json(identification_document(ranges, calibrate(ranges))).encode()


def timed_variant(name: str, scenario, spec, seed: int, clock: StageClock, workers: int | None) -> dict:
    from robust_pi.io.fork_map import limit_workers

    clear_caches()
    clock.spent.clear()
    t, c = time.perf_counter(), cpu_now()
    if workers is None:
        document = identification(scenario, spec, seed)
    else:
        with limit_workers(workers):
            document = identification(scenario, spec, seed)
    wall, cpu = time.perf_counter() - t, cpu_now() - c
    stages = dict(clock.spent)
    rest = [wall - sum(v[0] for v in stages.values()), cpu - sum(v[1] for v in stages.values())]
    stages["rest"] = rest
    return {"name": name, "wall": wall, "cpu": cpu, "stages": stages, "document": document}


def show(run: dict) -> None:
    parts = ", ".join(f"{stage} {w:.1f}/{c:.1f}" for stage, (w, c) in run["stages"].items())
    print(f"  {run['name']:12s} {run['wall']:6.1f} s wall {run['cpu']:6.1f} s CPU   (wall/CPU s: {parts})")


def child_run(formulation: Path, root: Path, numba_cache: str | None = None) -> tuple[float, float, bytes]:
    """The identification once in a child process running ``root``'s package (``numba_cache``: its
    NUMBA_CACHE_DIR): wall and CPU of the child (its pool workers included) and the document's bytes."""
    with tempfile.TemporaryDirectory(prefix="robust-pi-identify-") as tmp:
        env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in (str(root), os.environ.get("PYTHONPATH")) if p)}
        if numba_cache is not None:
            env["NUMBA_CACHE_DIR"] = numba_cache
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t = time.perf_counter()
        subprocess.run([sys.executable, __file__, "--formulation", str(formulation), "--once", str(Path(tmp) / "doc")],
                       env=env, check=True, cwd=tmp)
        wall = time.perf_counter() - t
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        document = (Path(tmp) / "doc").read_bytes()
    return wall, (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime), document


def compare_checkouts(formulation: Path, root: Path, repeat: int) -> None:
    """``root``'s identification against this checkout's, each in a fresh child process, alternating."""
    totals = {"root": [0.0, 0.0], "this": [0.0, 0.0]}
    same = True
    for k in range(repeat):
        documents = {}
        for name, package in (("root", root), ("this", REPOSITORY)):
            wall, cpu, documents[name] = child_run(formulation, package)
            totals[name][0] += wall
            totals[name][1] += cpu
            print(f"  [{k + 1}] {name:4s} ({package}): {wall:6.1f} s wall {cpu:6.1f} s CPU (child process, imports included)")
        same &= documents["root"] == documents["this"]
    print(f"{root} / this checkout: wall {totals['root'][0] / totals['this'][0]:.2f}x, "
          f"CPU {totals['root'][1] / totals['this'][1]:.2f}x; plant documents byte-identical: {same}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--formulation", type=Path, default=DEFAULT_FORMULATION)
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--cold-numba", action="store_true", help="also one run with an empty numba cache")
    parser.add_argument("--root", type=Path, default=None,
                        help="also run another checkout's identification in child processes (alternating with this one's)")
    parser.add_argument("--once", type=Path, default=None, help=argparse.SUPPRESS)   # a child: write the document there
    args = parser.parse_args()

    from robust_pi.formulation.loader import load_formulation
    from robust_pi.scenario import load_scenario
    from robust_pi.scenario.registry import default_scenario_path

    scenario = load_scenario(default_scenario_path())
    formulation = load_formulation(args.formulation)
    spec, seed = formulation.identification, formulation.solver.seed
    if args.once is not None:
        args.once.write_bytes(identification(scenario, spec, seed))
        return
    from robust_pi.io.fork_map import available_workers

    print(f"{args.formulation.name}: runs {spec.runs}, corners {spec.corners}, seed {seed}; "
          f"{available_workers()} cores; load average at start {os.getloadavg()[0]:.2f}")
    if args.cold_numba:
        with tempfile.TemporaryDirectory(prefix="robust-pi-numba-") as cache:
            wall, cpu, _ = child_run(args.formulation, REPOSITORY, cache)
        print(f"cold numba cache (a child process; imports and engine compile included): {wall:.1f} s wall, {cpu:.1f} s CPU")
    if args.root is not None:
        compare_checkouts(args.formulation, args.root.resolve(), args.repeat)
    identification(scenario, spec, seed)   # loads the numba kernels (and fills nothing the variants reuse)
    clock = instrument()
    serial_wall, serial_cpu, cores_wall, cores_cpu, same = [], [], [], [], True
    for k in range(args.repeat):
        print(f"[{k + 1}] load average {os.getloadavg()[0]:.2f}")
        one = timed_variant("one process", scenario, spec, seed, clock, workers=1)
        show(one)
        many = timed_variant("cores", scenario, spec, seed, clock, workers=None)
        show(many)
        same &= one["document"] == many["document"]
        serial_wall.append(one["wall"]), serial_cpu.append(one["cpu"])
        cores_wall.append(many["wall"]), cores_cpu.append(many["cpu"])
    print(f"one process / cores: wall {sum(serial_wall) / sum(cores_wall):.2f}x, CPU "
          f"{sum(serial_cpu) / sum(cores_cpu):.2f}x; plant documents byte-identical: {same}")
    print(f"load average at end {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
