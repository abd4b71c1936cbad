"""Estimated cost of a ``simulate`` job, from per-run-step costs of the slip-plant kernel.

A job of R runs over manoeuvres of durations d_m at control period T simulates
S = R · Σ_m ceil(d_m / T) run-steps. The batch kernel keeps every step of every run
(robust_pi.model.experiments: 16 float64 outputs, 2 flags, the gyro noise and the external input
per run-step, 146 bytes) until the metrics are taken, so

    memory ≈ BASE_BYTES + BYTES_PER_RUN_STEP · S,     time ≈ BASE_SECONDS + SECONDS_PER_RUN_STEP · S.

Measured with ``/usr/bin/time`` on ``robust-pi simulate --runs R --quiet`` of the packaged scenario
(3000 run-steps per run): R = 1 / 1000 / 3000 took 4.2 / 42 / 173 s and 225 / 792 / 1935 MB peak
resident, i.e. 190 bytes and 13–19 µs per run-step; the constants round these up.
"""

from __future__ import annotations

import math

from robust_pi.io.limits import Estimate

BYTES_PER_RUN_STEP = 200.0
SECONDS_PER_RUN_STEP = 20e-6
BASE_BYTES = 250e6
BASE_SECONDS = 5.0


def run_steps(scenario, names: tuple[str, ...], runs: int) -> int:
    """S = runs · Σ ceil(duration / control period) over the chosen manoeuvres."""
    period = scenario.firmware.control_period.value
    return runs * sum(math.ceil(scenario.manoeuvre(name).duration / period) for name in names)


def simulate_estimate(scenario, names: tuple[str, ...], runs: int) -> Estimate:
    """Estimated time and memory of ``simulate --runs runs`` over ``names``."""
    steps = run_steps(scenario, names, runs)
    return Estimate(seconds=BASE_SECONDS + SECONDS_PER_RUN_STEP * steps,
                    memory_bytes=BASE_BYTES + BYTES_PER_RUN_STEP * steps,
                    what=f"{runs} runs x {len(names)} manoeuvre(s) = {steps} run-steps")
