"""Estimated cost of a ``simulate`` job, from per-run-step costs of the slip-plant kernel.

A job of R runs over manoeuvres of durations d_m at control period T simulates
S = R · Σ_m ceil(d_m / T) run-steps, in chunks of at most C runs of one manoeuvre
(robust_pi.validation.chunks), W at a time (``--workers``). The batch kernel keeps every step of
every run of a chunk (robust_pi.model.experiments: 16 float64 outputs, 2 flags, the gyro noise
and the external input per run-step, 146 bytes) until its metrics are taken; of a finished chunk
only every run's metrics stay (and, written at the end, one runs.csv row per run and manoeuvre), so

    memory ≈ BASE_BYTES + BYTES_PER_RUN_STEP · W · min(C, R) · max_m ceil(d_m / T)
             + BYTES_PER_RUN_RESULT · R · M,
    time ≈ BASE_SECONDS + SECONDS_PER_RUN_STEP · S        (M manoeuvres; serial time).

Measured with ``/usr/bin/time`` on ``robust-pi simulate --runs R --quiet`` of the packaged scenario
(3000 run-steps per run) as one batch per manoeuvre: R = 1 / 1000 / 3000 took 4.2 / 42 / 173 s and
225 / 792 / 1935 MB peak resident, i.e. 190 bytes and 13–19 µs per run-step; the constants round
these up. BYTES_PER_RUN_RESULT bounds what each (run, manoeuvre) holds until the end: measured with
``tracemalloc`` on 20000 runs, its metrics dictionary takes 400 bytes and the peak while runs.csv
is formatted (the rows, their cells as text, the 400-character line, its bytes) 4.1 kB.
"""

from __future__ import annotations

import math

from robust_pi.io.limits import Estimate

BYTES_PER_RUN_STEP = 200.0
SECONDS_PER_RUN_STEP = 20e-6
BYTES_PER_RUN_RESULT = 5000.0
BASE_BYTES = 250e6
BASE_SECONDS = 5.0


def run_steps(scenario, names: tuple[str, ...], runs: int) -> int:
    """S = runs · Σ ceil(duration / control period) over the chosen manoeuvres."""
    return runs * sum(_steps(scenario, name) for name in names)


def _steps(scenario, name: str) -> int:
    return math.ceil(scenario.manoeuvre(name).duration / scenario.firmware.control_period.value)


def simulate_estimate(scenario, names: tuple[str, ...], runs: int, *, chunk_runs: int, workers: int = 1) -> Estimate:
    """Estimated time and memory of ``simulate --runs runs --chunk-runs chunk_runs --workers workers``."""
    steps = run_steps(scenario, names, runs)
    batch = max(1, workers) * min(chunk_runs, runs) * max(_steps(scenario, name) for name in names)
    return Estimate(seconds=BASE_SECONDS + SECONDS_PER_RUN_STEP * steps,
                    memory_bytes=BASE_BYTES + BYTES_PER_RUN_STEP * batch + BYTES_PER_RUN_RESULT * runs * len(names),
                    what=f"{runs} runs x {len(names)} manoeuvre(s) = {steps} run-steps")
