"""A 50 x 50 gain schedule through export-c: generated (float and Q16 fixed point), compiled with
the C compiler, and run: the float C agrees bit for bit with its float32 transcription and the
fixed-point C with the Q16 model over a sequence that visits cells across the whole table."""

from __future__ import annotations

import time

import numpy as np

from helpers_export import FIXED_HARNESS, FLOAT_HARNESS, build_harness, run_harness
from helpers_schedule import emulate_schedule_float, schedule_doc, write_doc
from robust_pi.cli.main import run
from robust_pi.export.c_inputs import read_export_spec
from robust_pi.export.c_schedule import fixed_table, float_table
from robust_pi.export.q16_model import Q16Schedule

N = 50
E_BP = np.linspace(0.0, 0.6, N)
DE_BP = np.linspace(0.0, 0.01, N)
KP = 28.0 - 20.0 * E_BP[:, None] / 0.6 - 4.0 * DE_BP[None, :] / 0.01
KI = 200.0 - 180.0 * E_BP[:, None] / 0.6 - 10.0 * DE_BP[None, :] / 0.01


def _sequence(n: int = 3000, seed: int = 5):
    """Heading errors sweeping |e| over [0, 0.7] with increments over [0, 0.012] rad per step."""
    rng = np.random.default_rng(seed)
    e = 0.35 * (1.0 - np.cos(np.cumsum(rng.uniform(0.0, 0.034, n))))
    return e.astype(np.float32).astype(float), np.zeros(n)


def _export(tmp_path, *flags):
    doc = schedule_doc(e_bp=E_BP.tolist(), de_bp=DE_BP.tolist(), kp=KP.tolist(), ki=KI.tolist())
    path = write_doc(tmp_path, doc)
    out = tmp_path / ("fw" + "".join(flags))
    began = time.perf_counter()
    assert run(["export-c", str(path), "--out", str(out), "--quiet", *flags]) == 0
    print(f"export-c {N}x{N} {' '.join(flags)}: {time.perf_counter() - began:.2f} s")
    return read_export_spec(path), out


def test_50x50_schedule_float_c_compiles_and_matches(tmp_path):
    spec, out = _export(tmp_path)
    assert spec.schedule.kp.shape == (N, N)
    binary = build_harness(out, FLOAT_HARNESS)
    yaw, sp = _sequence()
    got = np.array([float.fromhex(t) for t in run_harness(binary, [f"{a.hex()} {b.hex()}" for a, b in zip(yaw, sp)])])
    assert np.array_equal(got, emulate_schedule_float(yaw, sp, float_table(spec)))
    e_cells = np.searchsorted(E_BP, np.abs(yaw[1:]), side="right")
    de_cells = np.searchsorted(DE_BP, np.abs(np.diff(yaw)), side="right")
    assert len(set(e_cells.tolist())) > 0.8 * N and len(set(de_cells.tolist())) > 0.8 * N  # most breakpoints crossed


def test_50x50_schedule_fixed_point_c_is_the_q16_model(tmp_path):
    spec, out = _export(tmp_path, "--fixed-point")
    binary = build_harness(out, FIXED_HARNESS)
    yaw_f, sp_f = _sequence(seed=6)
    yaw_q, sp_q = (np.round(x * 65536).astype(np.int64) for x in (yaw_f, sp_f))
    got = [int(t) for t in run_harness(binary, [f"{a} {b}" for a, b in zip(yaw_q, sp_q)])]
    model = Q16Schedule(fixed_table(spec))
    assert got == [model.update(int(a), int(b)) for a, b in zip(yaw_q, sp_q)]
