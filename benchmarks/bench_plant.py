"""Benchmark: simulated seconds per wall second of the nonlinear slip plant, vs a scipy baseline.

Manoeuvre: the split-friction launch (docs/scenarios.md §manoeuvres T1: FL wheel on a mu = 0.05 patch, 0 -> 0.8 m/s
in 0.25 s, then cruise), heading PI on, nominal MPU6050 noise, 10 s. Measured in one process:

* engine, one run: ``simulate`` of 10 s (numba ROS2 kernel, single-run path);
* engine, batch: ``simulate`` of N runs (default 1000) with mass in [3, 6] kg and floor mu in
  [0.3, 0.9] drawn from a seeded generator, parallel over the batch (numba prange);
* baseline: the same model and firmware integrated by scipy ``solve_ivp`` one control period at a
  time (engine/reference.py; LSODA and Radau, rtol 1e-6, atol 1e-9), on a shorter simulated
  span (default 1 s) and scaled; a batch of runs is a loop of such runs, so its rate per run is
  the same.

Prints rates (simulated s per wall s, and per CPU s of this process, which is fairer on a shared
machine) and the ratios engine / baseline. JIT compilation is timed separately (numba cache=True
makes it a one-off per machine). Usage: python benchmarks/bench_plant.py [--runs N] [--json]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
import time

import numba
import numpy as np

from robust_pi.model.engine.pack import pack
from robust_pi.model.engine.reference import run_reference
from robust_pi.model.experiments import simulate
from robust_pi.model.params import (FirmwareParams, FloorMap, FloorPatch, ManoeuvreSpec,
                                    PlantParams, Profile, SensorParams)
from robust_pi.model.sensors import gyro_noise


def manoeuvre(duration: float) -> ManoeuvreSpec:
    return ManoeuvreSpec(name="split-friction-launch", duration=duration,
                         vx=Profile.ramp(0.0, 0.25, 0.0, 0.8),
                         patches=(FloorPatch(x0=-0.2, x1=0.5, y0=-1.0, y1=1.0, mu=0.05,
                                             wheels=(0,)),))


def timed(fn):
    """(result, wall seconds, process CPU seconds) of fn()."""
    w0, c0 = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - w0, time.process_time() - c0


def engine_rates(duration: float, runs: int, seed: int) -> dict:
    plant, fw, sensors, spec = PlantParams.nominal(), FirmwareParams(), SensorParams.nominal(), \
        manoeuvre(duration)
    _, compile_s, _ = timed(lambda: simulate(plant, fw, sensors, FloorMap(), spec, seed=seed,
                                             batch=2))
    timed(lambda: simulate(plant, fw, sensors, FloorMap(), spec, seed=seed))
    _, w1, c1 = timed(lambda: simulate(plant, fw, sensors, FloorMap(), spec, seed=seed))
    rng = np.random.default_rng(seed)
    batch_plant = dataclasses.replace(plant, mass=rng.uniform(3.0, 6.0, runs),
                                      mu_nominal=rng.uniform(0.3, 0.9, runs))
    traj, wb, cb = timed(lambda: simulate(batch_plant, fw, sensors, FloorMap(), spec, seed=seed))
    return {"compile_s": compile_s, "one_run_per_wall_s": duration / w1,
            "one_run_per_cpu_s": duration / c1, "batch_runs": runs,
            "batch_per_wall_s": runs * duration / wb, "batch_per_cpu_s": runs * duration / cb,
            "batch_completed": int(np.sum(traj.status == 0))}


def baseline_rates(duration: float, seed: int) -> dict:
    spec = manoeuvre(duration)
    packed = pack(PlantParams.nominal(), FirmwareParams(), SensorParams.nominal(), FloorMap(),
                  spec, None)
    steps = packed.t.size
    noise, u = gyro_noise(seed, 1, steps)[0], np.zeros(steps)
    out = {}
    for method in ("LSODA", "Radau"):
        _, w, c = timed(lambda: run_reference(packed, 0, noise, u, True, method=method,
                                              rtol=1e-6, atol=1e-9))
        out[method] = {"per_wall_s": duration / w, "per_cpu_s": duration / c}
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--baseline-duration", type=float, default=1.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    eng = engine_rates(args.duration, args.runs, args.seed)
    base = baseline_rates(args.baseline_duration, args.seed)
    best = max(base.values(), key=lambda r: r["per_wall_s"])
    result = {"engine": eng, "baseline": base, "threads": numba.get_num_threads(),
              "cpus": os.cpu_count(), "load_average_1min": os.getloadavg()[0],
              "ratio_one_run_wall": eng["one_run_per_wall_s"] / best["per_wall_s"],
              "ratio_batch_wall": eng["batch_per_wall_s"] / best["per_wall_s"],
              "ratio_batch_cpu": eng["batch_per_cpu_s"] / best["per_cpu_s"]}
    if args.json:
        json.dump(result, sys.stdout, indent=2, sort_keys=True)
        print()
        return 0
    print(f"threads {result['threads']}, cpus {result['cpus']}, load avg "
          f"{result['load_average_1min']:.2f}; JIT compile/load {eng['compile_s']:.1f} s")
    print(f"engine one run:   {eng['one_run_per_wall_s']:9.1f} sim-s/wall-s "
          f"({eng['one_run_per_cpu_s']:.1f} per CPU-s)")
    print(f"engine batch {args.runs}: {eng['batch_per_wall_s']:9.1f} run-s/wall-s "
          f"({eng['batch_per_cpu_s']:.1f} per CPU-s), {eng['batch_completed']} completed")
    for name, r in base.items():
        print(f"scipy {name:6s}:    {r['per_wall_s']:9.2f} sim-s/wall-s "
              f"({r['per_cpu_s']:.2f} per CPU-s)")
    print(f"ratio vs best scipy: one run {result['ratio_one_run_wall']:.0f}x, batch "
          f"{result['ratio_batch_wall']:.0f}x (wall), {result['ratio_batch_cpu']:.0f}x (CPU)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
