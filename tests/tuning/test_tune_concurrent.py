"""The tune's steps on two processes (robust_pi.tuning.run, concurrent=True) give the numbers and bytes of
the serial run: D-K runs split between processes equal the lockstep runs, controller outcomes computed one
at a time assemble to run_outcome's, and (slow) every output file of a concurrent tune equals the serial one's."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from robust_pi.io.digest import sha256_file
from robust_pi.formulation.loader import default_formulation_path, load_formulation
from robust_pi.scenario import default_scenario_path, load_scenario
from robust_pi.tuning import musyn
from robust_pi.tuning.freqdata import frequency_data
from robust_pi.tuning.k_gradient import LoopGradient
from robust_pi.tuning.pipeline import build_problem
from robust_pi.validation.outcome import OutcomeOptions, named_outcome, outcome_of, run_outcome

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def problem():
    scenario = load_scenario(default_scenario_path())
    return build_problem(scenario, load_formulation(default_formulation_path()), seed=0,
                         scenario_sha256=sha256_file(default_scenario_path()))


def test_dk_runs_made_apart_equal_the_lockstep_runs(problem):
    """The last start's run made alone (as the helper makes it) and the others together: every number of
    every run is the lockstep one's, to the bit."""
    c, s = problem.formulation.controller, problem.formulation.solver
    options = musyn.MusynOptions(restarts=s.restarts, seed=0, tolerance=s.tolerance, dk_iterations=s.dk_iterations)
    fd = frequency_data(problem.gp.system, np.asarray(problem.omega, dtype=float), problem.gp.period)
    structure = problem.gp.blocks(performance=True)
    points = musyn._starts([problem.baseline], c.kp_range, c.ki_range, problem.stable, options)
    assert len(points) >= 2
    args = (c.kp_range, c.ki_range, problem.stable, options)
    together = musyn._dk_runs(fd, structure, None, LoopGradient(fd), points, *args)
    apart = musyn._dk_runs(fd, structure, None, LoopGradient(fd), points[:-1], *args) + \
        musyn.dk_runs(fd, structure, points[-1:], *args)
    for a, b in zip(together, apart, strict=True):
        assert (a.kp, a.ki, a.mu_grid, a.history, a.status, a.k_steps) == (b.kp, b.ki, b.mu_grid, b.history,
                                                                         b.status, b.k_steps)
        assert np.array_equal(a.upper, b.upper)
        for name in ("d_left", "d_right", "g", "upper"):
            assert np.array_equal(getattr(a.first, name), getattr(b.first, name))


def test_controller_outcomes_one_at_a_time_assemble_to_run_outcome():
    scenario = load_scenario(default_scenario_path())
    options = OutcomeOptions(runs=2, seed=3)
    gains = {"a": (15.0, 19.0), "b": (28.57, 204.1)}
    whole = run_outcome(scenario, gains, options)
    parts = outcome_of(scenario, tuple(named_outcome(scenario, name, value, options) for name, value in gains.items()),
                       options)
    assert parts == whole


_BOTH_WAYS = """
import sys
from robust_pi.formulation.loader import default_formulation_path, load_formulation
from robust_pi.scenario import default_scenario_path, load_scenario
import robust_pi.tuning.run as run

forked = []
class Recording(run.ForkWorker):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        forked.append(self.forked)
run.ForkWorker = Recording

def files(concurrent):
    return run.run_tune(load_scenario(default_scenario_path()), load_formulation(default_formulation_path()),
                        scenario_path=default_scenario_path(), formulation_path=default_formulation_path(), seed=0,
                        concurrent=concurrent).files

two, one = files(True), files(False)
assert forked == [True, False], forked
assert sorted(two) == sorted(one), (sorted(two), sorted(one))
different = [name for name in one if one[name] != two[name]]
assert not different, different
print(len(one))
"""


@pytest.mark.slow
@pytest.mark.skipif(sys.platform != "linux", reason="the helper forks on Linux only")
def test_concurrent_tune_writes_the_serial_bytes(tmp_path):
    """Default scenario and formulation, in a fresh single-threaded interpreter (so the helper forks)."""
    done = subprocess.run([sys.executable, "-c", _BOTH_WAYS], capture_output=True, text=True, cwd=str(tmp_path),
                          env={**os.environ, "PYTHONPATH": str(REPO)}, timeout=900)
    assert done.returncode == 0, done.stderr[-4000:]
    assert int(done.stdout.strip()) >= 8     # gains.json, gains.csv, certificate.json, report.md, 5 plots
