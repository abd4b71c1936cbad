"""A chunked `simulate` job gives every run the result it has in one batch of all runs, whatever the
chunk size; its checkpoint is only trusted when it is this job's and reads back whole; stale
temporaries a killed write left beside the outputs are removed by the next run."""

import os
from pathlib import Path

import numpy as np
import pytest

from robust_pi.cli.main import run
from robust_pi.model.noise_streams import run_noise
from robust_pi.scenario import default_scenario_path, load_scenario
from robust_pi.validation.checkpoint import FOLDER, Checkpoint
from robust_pi.validation.chunks import Job, typed_metrics
from robust_pi.validation.job import run_job
from robust_pi.validation.runner import run_validation

SCENARIO = load_scenario(default_scenario_path())
KP, KI = SCENARIO.baseline.kp.value, SCENARIO.baseline.ki.value
NAMES = ("heading-step", "wheel-unloaded")
RUNS, SEED = 7, 11


def test_a_run_s_noise_does_not_depend_on_its_batch():
    whole = run_noise(5, 0, 6, 40)
    for first, batch in ((0, 1), (2, 3), (5, 1)):
        np.testing.assert_array_equal(run_noise(5, first, batch, 40), whole[first:first + batch])
    assert not np.array_equal(whole[0], whole[1]) and not np.array_equal(run_noise(6, 0, 1, 40)[0], whole[0])


@pytest.fixture(scope="module")
def batch():
    """The job as one engine batch per manoeuvre (robust_pi.validation.runner)."""
    return run_validation(SCENARIO, kp=KP, ki=KI, manoeuvres=NAMES, runs=RUNS, seed=SEED)


@pytest.mark.parametrize("chunk_runs", [1, 3, RUNS])
def test_chunked_job_equals_one_batch_bit_for_bit(batch, chunk_runs):
    job = Job(scenario=SCENARIO, kp=KP, ki=KI, manoeuvres=NAMES, runs=RUNS, seed=SEED, chunk_runs=chunk_runs)
    chunked = run_job(job)
    for whole, parts in zip(batch.manoeuvres, chunked.manoeuvres):
        assert parts.per_run == tuple(typed_metrics(r) for r in whole.per_run)
        j = parts.shown
        for name in ("psi_true", "psi_measured", "heading_output", "X", "Y", "duty"):
            np.testing.assert_array_equal(getattr(parts.trajectory, name)[0], getattr(whole.trajectory, name)[j])
        deviation = whole.trajectory.psi_true - whole.trajectory.heading_setpoint
        np.testing.assert_array_equal(parts.band, [np.min(deviation, axis=0), np.max(deviation, axis=0)])


def _job(**changes) -> Job:
    return Job(**{**dict(scenario=SCENARIO, kp=KP, ki=KI, manoeuvres=("heading-step",), runs=4, seed=SEED,
                         chunk_runs=2), **changes})


def test_checkpoint_of_another_job_is_discarded_and_a_damaged_chunk_recomputed(tmp_path):
    digest = "0" * 64
    other = Checkpoint(tmp_path, _job(seed=SEED + 1), digest)
    run_job(_job(seed=SEED + 1), checkpoint=other)
    assert sorted(p.name for p in (tmp_path / FOLDER).iterdir()) == ["job.json", "m0-r0.npz", "m0-r2.npz"]
    reference = run_job(_job())

    notes = []
    mine = Checkpoint(tmp_path, _job(), digest)
    first = run_job(_job(), checkpoint=mine, note=notes.append)
    assert any("another job (different seed)" in line for line in notes), notes
    assert first.manoeuvres[0].per_run == reference.manoeuvres[0].per_run

    (tmp_path / FOLDER / "m0-r2.npz").write_bytes(b"PK\x03\x04 not a whole archive")
    notes.clear()
    again = run_job(_job(), checkpoint=Checkpoint(tmp_path, _job(), digest), note=notes.append)
    assert any("m0-r2.npz: not a complete chunk" in line for line in notes), notes
    assert any("1 of 2 chunks" in line for line in notes), notes
    assert again.manoeuvres[0].per_run == reference.manoeuvres[0].per_run
    np.testing.assert_array_equal(again.manoeuvres[0].band, reference.manoeuvres[0].band)


def test_stale_temporaries_of_own_outputs_are_removed(tmp_path, capsys):
    out = tmp_path / "out"
    (out / "plots").mkdir(parents=True)
    stale = [out / ".metrics.json.999999999-0123456789ab.tmp",      # writer's pid no longer runs
             out / "plots" / ".heading.png.0123456789ab.tmp"]       # no pid: left by a killed write
    live = out / f".traces.csv.{os.getpid()}-0123456789ab.tmp"       # a writer that still runs
    foreign = out / ".notes.txt.999999999-0123456789ab.tmp"          # not an output of simulate
    for path in (*stale, live, foreign):
        path.write_bytes(b"partial")
    assert run(["simulate", "--manoeuvre", "strafe-step", "--quiet", "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert not any(p.exists() for p in stale) and live.exists() and foreign.exists()
    assert "removed 2 temporary file(s)" in err and all(str(p) in err for p in stale)
    assert (out / "metrics.json").read_text().startswith("{")


def test_single_run_writes_no_checkpoint(tmp_path):
    out = tmp_path / "out"
    assert run(["simulate", "--manoeuvre", "strafe-step", "--quiet", "--out", str(out)]) == 0
    assert not (out / FOLDER).exists() and sorted(p.name for p in Path(out).iterdir()) == [
        "metrics.json", "plots", "traces.csv"]
