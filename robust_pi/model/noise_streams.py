r"""Per-run gyro-noise streams of closed-loop runs: run j of a job seeded s has its own stream.

The draws of run j are the standard normals of ``numpy.random.default_rng(SeedSequence(s,
spawn_key=(j,)))`` (PCG64): first its ``steps`` white rate-noise draws n_k, then its ``steps``
bias-walk increments m_k (the two inputs of ``robust_pi.model.sensors``). ``SeedSequence(s,
spawn_key=(j,))`` is the j-th child of ``SeedSequence(s).spawn(...)``: the children's streams are
statistically independent (NumPy's SeedSequence hashes the entropy and the spawn key into the
generator's state, O'Neill's seed-sequence design), and a run's draws depend only on (s, j) — not
on the batch size, not on which other runs share its batch — so a Monte Carlo job split into
chunks of runs gives every run the same noise as one batch of all runs.

Used by ``simulate`` and ``compare`` (robust_pi.validation.runner, .chunks). The open-loop
identification experiments keep the batch stream of ``robust_pi.model.sensors.gyro_noise`` (the
identified plant, and the gains tuned on it, are defined by that realisation), and so do the
tune report's short validation (robust_pi.validation.outcome: one unchunked batch of cases whose
figures the benchmarks record) and the log replay.
"""

from __future__ import annotations

import numpy as np

#: Noise inputs per run-step: the white rate noise and the bias-walk increment.
CHANNELS = 2


def run_stream(seed: int, run: int) -> np.random.Generator:
    """The generator of run ``run`` of a job seeded ``seed`` (both non-negative integers)."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(run,)))


def run_noise(seed: int, first_run: int, batch: int, steps: int) -> np.ndarray:
    """Draws (batch, steps, 2) of runs first_run .. first_run + batch - 1: row i is run
    ``first_run + i``'s stream, [..., 0] its white noise, [..., 1] its bias-walk increments."""
    noise = np.empty((batch, steps, CHANNELS))
    for i in range(batch):
        rng = run_stream(seed, first_run + i)
        noise[i, :, 0] = rng.standard_normal(steps)
        noise[i, :, 1] = rng.standard_normal(steps)
    return noise
