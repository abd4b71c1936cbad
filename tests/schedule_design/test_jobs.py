"""A schedule's node pairs as independent jobs (robust_pi.schedule_design.jobs): the same verdicts, byte for byte,
serially, on a local Dask distributed cluster and in spawned worker processes; a checkpoint that is resumed
without recomputing, refused when its key (scenario, formulation, seed, code) differs, and whose damaged
records are recomputed."""

from __future__ import annotations

import json
import math
import shutil
from concurrent.futures import Executor, Future
from pathlib import Path

import numpy as np
import pytest

from robust_pi.certificate import certificate_to_json
from robust_pi.certificate.check import check_certificate
from robust_pi.formulation.loader import load_formulation
from robust_pi.io.atomic import dumps_json
from robust_pi.schedule_design.cells import NodeVerdict
from robust_pi.schedule_design.jobs import (FOLDER, CellCheckpoint, record_name, run_cells, ship, verdict_from_record,
                                            verdict_record, shipped_problem)
from robust_pi.tuning.pipeline import grid_mu
from robust_pi.validation.executors import job_executor
from dev_heading import dev_problem

REPO = Path(__file__).resolve().parents[2]
FORMULATION = load_formulation(REPO / "formulations" / "scheduled-pi-v1.toml")
#: pairs (200, 3000) nominally unstable and (80, 500) grid mu 4.1 (both decided without a solve), and (2, 1),
#: which the development loop proves (one certificate, about 10 s)
KP = np.array([[200.0, 80.0], [2.0, 200.0]])
KI = np.array([[3000.0, 500.0], [1.0, 3000.0]])
FAST = (KP[:1], KI[:1])                 # the two pairs decided without a solve
SOURCE = {"scenario": "dev"}
NAMES = ["job.json", "pair-0-0.json", "pair-0-1.json", "pair-1-0.json"]


def _texts(verdicts) -> list[str]:
    return [dumps_json(verdict_record(v)) for v in verdicts]


def _checkpoint(out: Path, **change) -> CellCheckpoint:
    key = dict(scenario_sha256="a" * 64, formulation_sha256="b" * 64, seed=0) | change
    return CellCheckpoint(out, **key)


class Refusing(Executor):
    """An executor that must not be asked for anything (every pair is in the checkpoint)."""

    def submit(self, fn, /, *args, **kwargs):
        raise AssertionError("a finished pair was computed again")


class Recorded(Executor):
    """Answers each job with the serial run's record of its pair and notes which pairs were asked for
    (the checkpoint's logic is under test here, not the certificate)."""

    def __init__(self, serial):
        self.records = {(v.kp, v.ki): verdict_record(v) for v in serial}
        self.asked = []

    def submit(self, fn, /, *args, **kwargs):
        self.asked.append(args[1])
        future = Future()
        future.set_result(self.records[args[1]])
        return future


@pytest.fixture(scope="module")
def problem():
    return dev_problem(FORMULATION)


@pytest.fixture(scope="module")
def written(problem, tmp_path_factory):
    """The serial run's verdicts and the folder that holds its checkpoint."""
    out = tmp_path_factory.mktemp("serial")
    return run_cells(problem, KP, KI, source=SOURCE, checkpoint=_checkpoint(out)), out


@pytest.fixture
def serial(written):
    return written[0]


@pytest.fixture
def folder(written, tmp_path):
    """A copy of the serial run's checkpoint folder in tmp_path."""
    shutil.copytree(written[1] / FOLDER, tmp_path / FOLDER)
    return tmp_path / FOLDER


def test_serial_verdicts_are_in_table_order_and_the_proven_one_rechecks(serial, problem):
    assert [v.nodes for v in serial] == [((0, 0), (1, 1)), ((0, 1),), ((1, 0),)]
    assert [v.proven for v in serial] == [False, False, True]
    assert "unstable" in serial[0].reason and "not provable" in serial[1].reason
    assert check_certificate(certificate_to_json(serial[2].certificate)).valid
    assert float(np.max(grid_mu(problem, 2.0, 1.0))) == serial[2].mu_grid


def test_shipped_problem_rebuilds_the_same_matrices(problem):
    loaded = shipped_problem(ship(problem))
    for a, b in ((problem.loop.lft, loaded.loop.lft), (problem.loop.nominal, loaded.loop.nominal)):
        for m in "ABCD":
            assert np.array_equal(getattr(a, m), getattr(b, m))
        assert a.dt == b.dt and a.input_labels == b.input_labels and a.output_labels == b.output_labels
    assert np.array_equal(grid_mu(loaded, 3.0, 1.0), grid_mu(problem, 3.0, 1.0))


def test_dask_local_cluster_gives_the_serial_bytes(problem, serial):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None) as cluster:
        with job_executor(workers=1, scheduler=cluster.scheduler_address) as executor:
            on_dask = run_cells(problem, KP, KI, source=SOURCE, executor=executor)
    assert _texts(on_dask) == _texts(serial)


def test_local_worker_processes_give_the_serial_bytes(problem, serial):
    with job_executor(workers=2, scheduler=None) as executor:   # spawned processes: the problem is shipped
        pooled = run_cells(problem, *FAST, source=SOURCE, executor=executor)
    assert _texts(pooled) == _texts(run_cells(problem, *FAST, source=SOURCE))


def test_checkpoint_resumes_without_recomputing(problem, serial, folder):
    assert sorted(p.name for p in folder.iterdir()) == NAMES
    lines = []
    again = run_cells(problem, KP, KI, source=SOURCE, checkpoint=_checkpoint(folder.parent), executor=Refusing(),
                      log=lines.append)
    assert _texts(again) == _texts(serial)
    assert any("3 of 3 gain pairs already certified" in line for line in lines)


def test_damaged_record_is_recomputed_and_the_rest_kept(problem, serial, folder):
    damaged = folder / record_name(((0, 1),))
    damaged.write_text(damaged.read_text()[:100])            # as a torn file would be
    (folder / record_name(((0, 0), (1, 1)))).unlink()        # never written
    lines, executor = [], Recorded(serial)
    resumed = run_cells(problem, KP, KI, source=SOURCE, checkpoint=_checkpoint(folder.parent), executor=executor,
                        log=lines.append)
    assert sorted(executor.asked) == [(80.0, 500.0), (200.0, 3000.0)]
    assert _texts(resumed) == _texts(serial)
    assert any("not a complete verdict of this pair" in line for line in lines)
    assert json.loads(damaged.read_text()) == verdict_record(serial[1])


@pytest.mark.parametrize("change", [{"scenario_sha256": "c" * 64}, {"formulation_sha256": "d" * 64}, {"seed": 1},
                                    {"code_sha256": "0" * 64}])
def test_checkpoint_of_another_input_or_code_is_discarded(problem, serial, folder, change):
    if "code_sha256" in change:                              # as if written by another version of the code
        key = json.loads((folder / "job.json").read_text()) | change
        (folder / "job.json").write_text(json.dumps(key))
        checkpoint = _checkpoint(folder.parent)
    else:
        checkpoint = _checkpoint(folder.parent, **change)
    lines, executor = [], Recorded(serial)
    assert _texts(run_cells(problem, KP, KI, source=SOURCE, checkpoint=checkpoint, executor=executor,
                            log=lines.append)) == _texts(serial)
    assert len(executor.asked) == 3
    assert any("discarded the checkpoint" in line and next(iter(change)) in line for line in lines)


def test_record_of_a_non_finite_grid_bound_round_trips():
    v = NodeVerdict(kp=1.0, ki=2.0, nodes=((0, 0),), mu_grid=math.inf, beta=None, reason="x", certificate=None)
    record = verdict_record(v)
    assert record["mu_grid"] == "inf" and json.loads(dumps_json(record)) == record
    assert verdict_from_record(record, "test") == v
