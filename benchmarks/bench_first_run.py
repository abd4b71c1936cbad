"""First run of README command 1: ``robust-pi tune --out DIR`` with cold caches, then warm.

Run: ``python benchmarks/bench_first_run.py [--root CHECKOUT] [--repeat N] [--reference-gains FILE]``.

Each repetition makes a temporary directory with an empty numba cache (``NUMBA_CACHE_DIR``, so
every compiled kernel is compiled again, as on a fresh installation) and an empty plant cache
(``ROBUST_PI_CACHE``, so only the package's shipped identified plant can skip identification),
runs the default tune there (cold), then once more with the caches it filled (warm). For each run
it prints the wall time and the CPU time (user + sys) of the whole process tree (the command and
any process it started and waited for: resource.RUSAGE_CHILDREN), the wall time at which each
progress line appeared, and whether the two gains.json are byte-identical (and equal to
``--reference-gains``, e.g. the gains.json of another checkout's run). ``--root`` runs another
checkout's package (put first on PYTHONPATH), to compare two versions on the same machine; run
them alternately, as the machine's other work moves both numbers. Numbers: benchmarks/README.md
"First run of the main job".
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPOSITORY = Path(__file__).resolve().parents[1]


def children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def timed_tune(root: Path, work: Path, out: Path) -> dict:
    """One ``robust-pi tune --out out`` in ``work`` with the caches under ``work``: wall, CPU, progress lines."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(work / "numba"), "ROBUST_PI_CACHE": str(work / "plants"),
           "PYTHONPATH": os.pathsep.join(p for p in (str(root), os.environ.get("PYTHONPATH")) if p)}
    t0, c0 = time.perf_counter(), children_cpu()
    proc = subprocess.Popen([sys.executable, "-m", "robust_pi.cli.main", "tune", "--out", str(out)], cwd=work,
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    lines = [(time.perf_counter() - t0, line.rstrip()) for line in proc.stderr]
    code = proc.wait()
    return {"wall": time.perf_counter() - t0, "cpu": children_cpu() - c0, "exit": code, "lines": lines,
            "gains": (out / "gains.json").read_bytes() if (out / "gains.json").exists() else None}


def show(name: str, run: dict) -> None:
    print(f"{name}: {run['wall']:7.2f} s wall, {run['cpu']:7.2f} s CPU (user + sys, process tree), exit {run['exit']}")
    for at, line in run["lines"]:
        print(f"   {at:7.2f} s  {line[:110]}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", type=Path, default=REPOSITORY, help="checkout whose robust_pi is run")
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--reference-gains", type=Path, default=None)
    args = parser.parse_args()
    root = args.root.resolve()
    print(f"package: {root / 'robust_pi'}; load average at start {os.getloadavg()[0]:.2f}")
    for k in range(args.repeat):
        with tempfile.TemporaryDirectory(prefix="robust-pi-first-run-") as tmp:
            work = Path(tmp)
            cold = timed_tune(root, work, work / "cold")
            warm = timed_tune(root, work, work / "warm")
        show(f"[{k + 1}] cold (empty numba and plant caches)", cold)
        show(f"[{k + 1}] warm (caches of the cold run)", warm)
        same = cold["gains"] is not None and cold["gains"] == warm["gains"]
        line = f"[{k + 1}] cold − warm: {cold['wall'] - warm['wall']:.2f} s wall, {cold['cpu'] - warm['cpu']:.2f} s CPU; " \
               f"gains.json cold == warm: {same}"
        if args.reference_gains is not None:
            line += f"; == {args.reference_gains}: {cold['gains'] == args.reference_gains.read_bytes()}"
        print(line)
    print(f"load average at end {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
