"""A schedule tune's nonlinear measurements and hull LMI as jobs (robust_pi.schedule_design.side_jobs): on spawned
worker processes (arguments and results pickled, the problem shipped) they give what this process computes, to
the bit, and so they do on a local Dask cluster; the result that holds read-only mapping views goes through
``jobs.ship``."""

from __future__ import annotations

import pickle
from pathlib import Path
from types import MappingProxyType

import numpy as np
import pytest

from robust_pi.export.schedule import ScheduleTable
from robust_pi.formulation.loader import load_formulation
from robust_pi.scenario import default_scenario_path, load_scenario
from robust_pi.schedule_design.jobs import ship
from robust_pi.schedule_design.side_jobs import NAMES, SideJobs
from robust_pi.validation.executors import job_executor
from dev_heading import dev_problem

REPO = Path(__file__).resolve().parents[2]
FORMULATION = load_formulation(REPO / "formulations" / "scheduled-pi-v1.toml")


def _table(period: float) -> ScheduleTable:
    return ScheduleTable(e_breakpoints=np.array([0.0, 0.3]), de_breakpoints=np.array([0.0, 0.015]),
                         kp=np.array([[22.64, 22.64], [20.0, 20.0]]), ki=np.array([[10.0, 10.0], [250.0, 250.0]]),
                         control_period=period, source="test")


def test_ship_keeps_mapping_views_as_views_of_the_same_items():
    view = MappingProxyType({"a": np.arange(3.0)})
    back = pickle.loads(ship({"draw": view}))["draw"]
    assert isinstance(back, MappingProxyType) and np.array_equal(back["a"], view["a"])


@pytest.fixture(scope="module")
def case():
    """The side jobs' arguments on the default scenario and the development loop, and what this process computes."""
    scenario = load_scenario(default_scenario_path())
    problem = dev_problem(FORMULATION)
    args = dict(scenario=scenario, table=_table(float(scenario.firmware.control_period.value)),
                baseline=problem.baseline, omega=15.0, seed=0)
    here = SideJobs(None, **args, shipped=None, loop=problem.loop)
    return problem, args, here.nonlinear(), here.hull()


def _same(far_nonlinear, far_hull, near_nonlinear, near_hull) -> None:
    assert far_hull == near_hull and len(near_hull["attempts"]) == 2
    (far_sectors, far_validation), (sectors, validation) = far_nonlinear, near_nonlinear
    for key in ("amplitude", "lo", "hi"):
        assert np.array_equal(getattr(far_sectors, key), getattr(sectors, key))
    assert far_sectors.plants == sectors.plants and far_sectors.frequency == sectors.frequency
    assert [c.name for c in far_validation.controllers] == list(NAMES)
    for far, near in zip(far_validation.controllers, validation.controllers):
        assert (far.launch_peak_deg, far.heading_step_iae_deg_s, far.failures) == \
               (near.launch_peak_deg, near.heading_step_iae_deg_s, near.failures)
    assert far_validation.corner_values == validation.corner_values


def test_side_jobs_on_worker_processes_give_this_process_results(case):
    problem, args, nonlinear, hull = case
    with job_executor(workers=2, scheduler=None) as executor:   # spawned: arguments and results are pickled
        there = SideJobs(executor, **args, shipped=ship(problem))
        _same(there.nonlinear(), there.hull(), nonlinear, hull)


@pytest.mark.slow        # the process pool above is the stricter path (everything pickled); this is the wiring
def test_side_jobs_on_a_dask_cluster_give_this_process_results(case):
    distributed = pytest.importorskip("distributed")
    problem, args, nonlinear, hull = case
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None) as cluster:
        with job_executor(workers=1, scheduler=cluster.scheduler_address) as executor:
            there = SideJobs(executor, **args, shipped=ship(problem))
            _same(there.nonlinear(), there.hull(), nonlinear, hull)
