"""The engine's background compile (robust_pi.model.engine.precompile, warmup) and the threaded batch."""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from robust_pi.model.engine import precompile
from robust_pi.model.experiments import simulate
from robust_pi.model.params import FirmwareParams, FloorMap, ManoeuvreSpec, PlantParams, Profile, SensorParams

ROOT = Path(__file__).resolve().parents[2]
FW = FirmwareParams.nominal()
TURN = ManoeuvreSpec(name="turn", duration=0.5, vx=Profile.constant(0.3), heading=Profile.ramp(0.05, 0.05, 0.0, 0.3))


def test_a_compiled_engine_starts_no_process_and_wait_is_a_no_op():
    simulate(PlantParams.nominal(), FW, SensorParams.nominal(), FloorMap(), TURN, seed=0)   # compiled or loaded
    assert precompile.engine_cached()
    assert not precompile.start()
    precompile.wait()


def test_a_batch_on_threads_is_its_runs_one_at_a_time():
    """Runs of a batch go to threads in any order; each must equal the same run alone, bit for bit."""
    mass = np.array([3.0, 4.5, 6.0, 5.0])
    plant = PlantParams.nominal()
    batch = simulate(dataclasses.replace(plant, mass=mass), FW, SensorParams.nominal(), FloorMap(), TURN,
                     seed=1, first_run=0)
    for j, m in enumerate(mass):
        one = simulate(dataclasses.replace(plant, mass=float(m)), FW, SensorParams.nominal(), FloorMap(), TURN,
                       seed=1, first_run=j)
        for name in ("psi_true", "psi_measured", "heading_output", "wheel_speed", "duty"):
            np.testing.assert_array_equal(getattr(batch, name)[j], getattr(one, name)[0], err_msg=name)


def _python(code: str, cache: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache), "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=900)


@pytest.mark.slow
def test_an_empty_cache_is_filled_by_the_background_process(tmp_path):
    """Cold numba cache: start() launches the compile, wait() returns when it is done, and then the
    engine loads from the cache (no compile in the parent)."""
    code = ("from robust_pi.model.engine import precompile as p, kernel, warmup\n"
            "assert not p.engine_cached()\n"
            "said = []\n"
            "assert p.start(said.append)\n"
            "p.wait()\n"
            "assert p.engine_cached() and not kernel.run_one.overloads\n"
            "warmup.compile_engine()\n"
            "assert sum(kernel.run_one._cache_hits.values()) == 1 and not kernel.run_one._cache_misses\n"
            "print('ok', said)")
    done = _python(code, tmp_path)
    assert done.returncode == 0 and done.stdout.startswith("ok"), done.stderr
