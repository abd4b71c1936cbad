"""The engine runs a gain schedule with the run-time law of robust_pi.model.heading_law.

* a table whose every node holds the same (Kp, Ki) gives the fixed PI's runs bit for bit (the
  bilinear interpolant of equal nodes is that value exactly: k + s·0 = k);
* a real schedule's recorded correction is the Python law (heading_law.scheduled_step, the function
  the export tests compare the C against) replayed on the engine's own measured yaw and set heading,
  bit for bit, over runs that visit several cells;
* the generated C (float and Q16.16) on the engine's recorded sequence equals its float32
  transcription / the integer model bit for bit (tests/export/test_export_schedule.py bounds those
  against the Python law);
* a malformed table is refused before the kernel runs.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest

from robust_pi.errors import BadInputError
from robust_pi.export.schedule import ScheduleTable
from robust_pi.model.experiments import simulate
from robust_pi.scenario import default_scenario_path, load_scenario, sample
from robust_pi.scenario.mapping import engine_inputs, manoeuvre_spec

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "export"))
from helpers_schedule import reference  # noqa: E402

SCENARIO = load_scenario(default_scenario_path())
TC = float(SCENARIO.firmware.control_period.value)
LIMIT = float(SCENARIO.firmware.heading_limit.value)
E_BP = np.array([0.0, 0.02, 0.1, 0.5])
DE_BP = np.array([0.0, 0.002, 0.01])
KP = np.array([[35.0, 30.0, 25.0], [40.0, 35.0, 30.0], [30.0, 25.0, 20.0], [10.0, 8.0, 6.0]])
KI = np.array([[16.0, 14.0, 12.0], [30.0, 25.0, 20.0], [80.0, 60.0, 40.0], [200.0, 150.0, 100.0]])


def _table(kp=KP, ki=KI, e_bp=E_BP, de_bp=DE_BP) -> ScheduleTable:
    return ScheduleTable(e_breakpoints=np.asarray(e_bp, float), de_breakpoints=np.asarray(de_bp, float),
                         kp=np.asarray(kp, float), ki=np.asarray(ki, float), control_period=TC)


def _run(manoeuvre: str, schedule, *, kp=20.0, ki=40.0, runs=3, seed=2):
    draw = sample(SCENARIO, np.random.default_rng(seed), runs)
    inputs = engine_inputs(SCENARIO, kp=kp, ki=ki, draw=draw)
    firmware = dataclasses.replace(inputs.firmware, heading_schedule=schedule)
    spec = manoeuvre_spec(SCENARIO.manoeuvre(manoeuvre))
    return simulate(inputs.plant, firmware, inputs.sensors, inputs.floor, spec, seed=seed, batch=inputs.batch)


CHANNELS = ("psi_true", "psi_measured", "heading_output", "wheel_speed", "duty", "X", "Y")


@pytest.mark.parametrize("runs", [1, 3])        # the single-run and the parallel kernel paths
def test_equal_nodes_are_the_fixed_pi_bit_for_bit(runs):
    kp, ki = 28.0, 90.0
    flat = _table(kp=np.full(KP.shape, kp), ki=np.full(KI.shape, ki))
    for manoeuvre in ("split-friction-launch", "heading-step"):
        fixed = _run(manoeuvre, None, kp=kp, ki=ki, runs=runs)
        scheduled = _run(manoeuvre, flat, kp=1.0, ki=1.0, runs=runs)   # the PI's own gains unused
        for ch in CHANNELS:
            assert np.array_equal(getattr(fixed, ch), getattr(scheduled, ch), equal_nan=True), (manoeuvre, ch)
        assert np.array_equal(fixed.heading_saturated, scheduled.heading_saturated)


def _cells(e: np.ndarray) -> set[tuple[int, int]]:
    de = np.abs(np.diff(e))
    return {(int(a), int(b)) for a, b in zip(np.searchsorted(E_BP, np.abs(e[1:]), side="right"),
                                             np.searchsorted(DE_BP, de, side="right"))}


def test_engine_correction_is_the_python_law_on_the_recorded_sequence():
    table = _table()
    visited = set()
    for manoeuvre in ("heading-step", "split-friction-launch"):
        traj = _run(manoeuvre, table)
        assert np.all(traj.status == 0)
        for r in range(traj.batch):
            yaw, sp = traj.psi_measured[r], traj.heading_setpoint
            ref, clipped = reference(yaw, sp, table, limit=LIMIT)
            assert np.array_equal(traj.heading_output[r], ref), (manoeuvre, r)
            assert np.array_equal(traj.heading_saturated[r], clipped)
            visited |= _cells(yaw - sp)
        differs = _run(manoeuvre, None, kp=float(KP[0, 0]), ki=float(KI[0, 0]))
        assert not np.array_equal(differs.heading_output, traj.heading_output)   # the table is in use
    # every interval of both axes, the beyond-grid ones included, was visited
    assert {a for a, _ in visited} >= {1, 2, 3, 4} and {b for _, b in visited} >= {1, 2, 3}, sorted(visited)


def _recorded_sequence():
    traj = _run("heading-step", _table(), runs=1)
    return traj.psi_measured[0], traj.heading_setpoint


@pytest.mark.parametrize("fixed_point", [False, True], ids=["float", "q16"])
def test_generated_c_on_the_engine_recorded_sequence(tmp_path, fixed_point):
    from helpers_export import FIXED_HARNESS, FLOAT_HARNESS, build_harness, compiler, run_harness
    from helpers_schedule import emulate_schedule_float, schedule_doc, write_doc

    from robust_pi.cli.main import run
    from robust_pi.export.c_inputs import read_export_spec
    from robust_pi.export.c_schedule import fixed_table, float_table
    from robust_pi.export.q16_model import Q16Schedule

    if compiler() is None:
        pytest.skip("no C compiler (gcc or cc) on PATH")
    doc = schedule_doc(e_bp=E_BP.tolist(), de_bp=DE_BP.tolist(), kp=KP.tolist(), ki=KI.tolist(), period=TC)
    path = write_doc(tmp_path, doc)
    out = tmp_path / "fw"
    assert run(["export-c", str(path), "--out", str(out), "--quiet", *(["--fixed-point"] if fixed_point else [])]) == 0
    spec = read_export_spec(path)
    yaw, sp = _recorded_sequence()
    if fixed_point:
        yq, sq = (np.round(x * 65536).astype(np.int64) for x in (yaw, sp))
        got = [int(t) for t in run_harness(build_harness(out, FIXED_HARNESS), [f"{a} {b}" for a, b in zip(yq, sq)])]
        model = Q16Schedule(fixed_table(spec))
        assert got == [model.update(a, b) for a, b in zip(yq, sq)]
    else:
        y32, s32 = (np.array([np.float32(x) for x in seq], dtype=float) for seq in (yaw, sp))
        got = np.array([float.fromhex(t) for t in run_harness(build_harness(out, FLOAT_HARNESS),
                                                              [f"{a.hex()} {b.hex()}" for a, b in zip(y32, s32)])])
        assert np.array_equal(got, emulate_schedule_float(y32, s32, float_table(spec)))
        engine, _ = reference(yaw, sp, spec.schedule, limit=LIMIT)
        # float32 against float64 on the same run: a float32 rounding drift, far below the clamp
        assert np.max(np.abs(got - engine)) < 1e-3 * LIMIT


@pytest.mark.parametrize("change, key", [
    (dict(e_bp=[0.0, 0.1, 0.1, 0.5]), "e_breakpoints"),
    (dict(de_bp=[]), "de_breakpoints"),
    (dict(kp=np.where(np.eye(4, 3) > 0, np.nan, KP)), "kp"),
    (dict(ki=KI[:3]), "ki"),
])
def test_malformed_schedule_is_refused_naming_the_key(change, key):
    with pytest.raises(BadInputError, match=f"heading_schedule.{key}"):
        _run("heading-step", _table(**change), runs=1)
