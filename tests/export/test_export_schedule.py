"""Gain schedules: the gains@1 table, the run-time controller (heading_law), and export-c of a schedule.

The compiled C (gcc -std=c99 -Wall -Wextra -Werror) runs recorded sequences that cross every cell
boundary, sit exactly on the nodes, leave the grid and cross the ±180° seam. Float: bit-identical to a
float32 transcription and within the stated bound of the Python controller. Q16.16: bit-identical to
the Python integer model (robust_pi.export.q16_model) and within the stated bound."""

from __future__ import annotations

import json

import numpy as np
import pytest

from helpers_export import FIXED_HARNESS, FLOAT_HARNESS, HALF_LSB, U32, U64, build_harness, compiler, run_harness
from helpers_schedule import (DE_BP, E_BP, KI, KP, emulate_schedule_float, reference, schedule_doc,
                              schedule_sequence, write_doc)
from robust_pi.cli.main import run
from robust_pi.export.c_fixed import TWO_PI_Q
from robust_pi.export.c_fixed import wrap_error as fixed_wrap_error
from robust_pi.export.c_float import wrap_error as float_wrap_error
from robust_pi.export.c_inputs import read_export_spec
from robust_pi.export.c_schedule import fixed_table, float_table, gain_error_bounds, table_stats
from robust_pi.export.gains import gains_csv
from robust_pi.export.q16_model import Q16Schedule
from robust_pi.export.schedule import read_schedule, schedule_from_document
from robust_pi.model.engine import layout as L
from robust_pi.model.firmware import heading_pi, heading_scheduled
from robust_pi.model.heading_law import scheduled_step, wrap_angle

LIMIT, TC = 3.0, 0.005


def _table(**changes):
    return schedule_from_document(schedule_doc(**changes), source="s.json", control_period=TC)


# ------------------------------------------------------------------ format


def test_schedule_document_reads_back_and_csv_has_one_row_per_node(tmp_path):
    path = write_doc(tmp_path, schedule_doc(mu_peak=[[0.9] * 3] * 4))
    table = read_schedule(path, control_period=TC)
    assert table.shape == (4, 3) and table.kp.tolist() == KP and table.ki.tolist() == KI
    assert table.e_breakpoints.tolist() == E_BP and table.de_breakpoints.tolist() == DE_BP
    rows = gains_csv(json.loads(path.read_text())).splitlines()
    assert rows[0] == "cell,e_y,de_y,kp,ki,control_period,mu_peak" and len(rows) == 1 + 12   # no margin: no column
    assert rows[1 + 2 * 3 + 1] == "7,0.2,0.002,10.0,30.0,0.005,0.9"
    fixed = gains_csv({"kind": "fixed", "kp": 1.5, "ki": 2.0, "control_period": 0.005, "mu_peak": 0.8})
    assert fixed == "kp,ki,control_period,mu_peak\n1.5,2.0,0.005,0.8\n"
    certified = gains_csv({"kind": "fixed", "kp": 1.5, "ki": 2.0, "control_period": 0.005, "mu_peak": 0.8,
                           "margin": 1.02})
    assert certified == "kp,ki,control_period,mu_peak,margin\n1.5,2.0,0.005,0.8,1.02\n"
    for text in (fixed, certified, "\n".join(rows)):      # no empty cell anywhere
        assert all(cell != "" for line in text.strip().splitlines() for cell in line.split(","))


BAD = [
    ({"axes": {"e_y": [0.0, 0.2, 0.2, 0.6], "de_y": DE_BP}}, "axes.e_y[2]"),
    ({"axes": {"e_y": [0.0, 0.3, 0.2, 0.6], "de_y": DE_BP}}, "axes.e_y[2]"),
    ({"axes": {"e_y": E_BP, "de_y": []}}, "axes.de_y"),
    ({"axes": {"e_y": [-0.1, 0.05, 0.2, 0.6], "de_y": DE_BP}}, "axes.e_y[0]"),
    ({"axes": {"e_y": E_BP}}, "axes.de_y"),
    ({"kp": [row[:] for row in KP[:3]]}, "kp"),
    ({"ki": [KI[0], KI[1], [1.0, 2.0], KI[3]]}, "ki[2]"),
    ({"kp": [KP[0], [22.0, float("nan"), 14.0], KP[2], KP[3]]}, "kp[1][1]"),
    ({"kp": [KP[0], KP[1], [12.0, 0.0, 8.0], KP[3]]}, "kp[2][1]"),
    ({"ki": [KI[0], KI[1], KI[2], [10.0, -8.0, 6.0]]}, "ki[3][1]"),
    ({"schema": "robust-pi/gains@2"}, "schema"),
    ({"interpolation": "nearest"}, "interpolation"),
    ({"control_period": 0.01}, "control_period"),
    ({"units": {"kp": "1/s", "ki": "1/s^2", "e_y": "deg", "de_y": "rad"}}, "units"),
    ({"cells": []}, "cells"),
]


@pytest.mark.parametrize("changes, key", BAD)
def test_export_bad_schedule_exit_2_names_file_and_key_writes_nothing(tmp_path, capsys, changes, key):
    doc = schedule_doc()
    doc.update(changes)
    if "axes" in changes and "de_y" not in changes["axes"]:
        doc["axes"] = dict(changes["axes"])
    path = tmp_path / "s.json"
    path.write_text(json.dumps(doc))
    for fixed in ((), ("--fixed-point",)):
        assert run(["export-c", str(path), "--out", str(tmp_path / "fw"), *fixed]) == 2
        assert f"{path}: {key}:" in capsys.readouterr().err
        assert not (tmp_path / "fw").exists()


def test_export_missing_gain_table_is_named(tmp_path, capsys):
    doc = schedule_doc()
    del doc["ki"]
    path = write_doc(tmp_path, doc)
    assert run(["export-c", str(path), "--out", str(tmp_path / "fw")]) == 2
    assert f"{path}: ki: missing required key" in capsys.readouterr().err and not (tmp_path / "fw").exists()


def test_export_fixed_point_refuses_breakpoints_that_merge_in_q16(tmp_path, capsys):
    path = write_doc(tmp_path, schedule_doc(e_bp=[0.0, 0.05, 0.05 + 2.0 ** -19, 0.6]))
    assert run(["export-c", str(path), "--out", str(tmp_path / "f"), "--quiet"]) == 0
    assert run(["export-c", str(path), "--out", str(tmp_path / "fw"), "--fixed-point"]) == 2
    assert f"{path}: axes.e_y[2]:" in capsys.readouterr().err and not (tmp_path / "fw").exists()


# ------------------------------------------------------------------ run-time controller


def test_gains_are_bilinear_exact_at_nodes_and_clamped_outside():
    table = _table()
    for i, e in enumerate(E_BP):
        for j, de in enumerate(DE_BP):
            assert table.gains(e, de) == (KP[i][j], KI[i][j])
    rng = np.random.default_rng(3)
    for e, de in zip(rng.uniform(-0.1, 0.8, 300), rng.uniform(-0.002, 0.015, 300)):
        # independent: interpolate along de within each row (np.interp holds the ends), then along e
        for got, grid in zip(table.gains(abs(e), abs(de)), (KP, KI)):
            rows = [np.interp(abs(de), DE_BP, row) for row in grid]
            assert got == pytest.approx(np.interp(abs(e), E_BP, rows), rel=1e-12, abs=1e-12)
    assert table.gains(5.0, 1.0) == (KP[-1][-1], KI[-1][-1])


def test_fixed_pi_is_the_one_node_table_of_the_same_law():
    """heading_pi (the simulation's fixed PI) and scheduled_step on a 1 x 1 table: bit-identical outputs."""
    table = _table(e_bp=[0.0], de_bp=[0.0], kp=[[15.5]], ki=[[19.1]])
    par, fw = np.zeros(L.NPAR), np.zeros(L.NFW)
    par[L.HKP], par[L.HKI], par[L.TC], par[L.HCLAMP] = 15.5, 19.1, TC, LIMIT
    yaw, sp = schedule_sequence(5, n=600, around_pi=True)
    ref, _ = reference(yaw, sp, table, limit=LIMIT)
    sim = [heading_pi(fw, float(y), float(s), par)[0] for y, s in zip(yaw, sp)]
    assert np.array_equal(ref, np.array(sim))
    full, fw = _table(), np.zeros(L.NFW)          # the firmware model's scheduled entry point, same law
    ref, _ = reference(yaw, sp, full, limit=LIMIT)
    sim = [heading_scheduled(fw, float(y), float(s), par, full.e_breakpoints, full.de_breakpoints, full.kp,
                             full.ki)[0] for y, s in zip(yaw, sp)]
    assert np.array_equal(ref, np.array(sim))


def test_first_call_has_no_proportional_kick_and_the_error_is_wrapped():
    table = _table()
    kp, ki = table.gains(0.5, 0.0)
    v, e, _ = scheduled_step(0.0, 0.0, False, 0.5, 0.0, table.e_breakpoints, table.de_breakpoints, table.kp,
                             table.ki, TC, LIMIT)
    assert e == 0.5 and v == pytest.approx(ki * TC * 0.5, rel=1e-15)        # no Kp * 0.5
    for yaw, sp in ((3.1, -3.1), (-3.1, 3.1), (np.pi - 0.01, -np.pi + 0.01), (10 * np.pi + 0.1, 0.0)):
        _, e, _ = scheduled_step(0.0, 0.0, False, yaw, sp, table.e_breakpoints, table.de_breakpoints, table.kp,
                                 table.ki, TC, LIMIT)
        assert -np.pi < e <= np.pi and abs(np.exp(1j * e) - np.exp(1j * (yaw - sp))) < 1e-12
    assert wrap_angle(np.pi) == np.pi and wrap_angle(-np.pi) == np.pi


def test_gain_changes_are_bumpless():
    """Across a breakpoint where Kp halves, the incremental form moves value by Kp_k Δe_k + Ki_k T e_k only
    (here < 2e-3 rad/s per step); the positional form Kp(e) e + Σ Ki T e would jump by ΔKp e (> 0.1 rad/s)."""
    table = _table(e_bp=[0.0, 0.2, 0.2001], de_bp=[0.0], kp=[[20.0], [20.0], [10.0]], ki=[[5.0], [5.0], [5.0]])
    e_seq = np.linspace(0.15, 0.25, 1001)          # Δe = 1e-4 rad per period, crosses the switch
    value, e_prev, started, steps, positional = 0.0, 0.0, False, [], []
    integral = 0.0
    for e in e_seq:
        new, e_prev, _ = scheduled_step(value, e_prev, started, float(e), 0.0, table.e_breakpoints,
                                        table.de_breakpoints, table.kp, table.ki, TC, 100.0)
        steps.append(new - value)
        value, started = new, True
        kp, ki = table.gains(e, 0.0)
        integral += ki * TC * e
        positional.append(kp * e + integral)
    assert max(abs(x) for x in steps) <= 20.0 * 1e-4 + 5.0 * TC * 0.25 + 1e-12
    assert max(abs(np.diff(positional))) > 0.9
    assert max(abs(np.diff(positional))) > 100 * max(abs(x) for x in steps)


# ------------------------------------------------------------------ compiled C


def _export(tmp_path, doc, *fixed):
    path = write_doc(tmp_path, doc)
    out = tmp_path / "fw"
    assert run(["export-c", str(path), "--out", str(out), "--quiet", *fixed]) == 0
    return read_export_spec(path), out


def _coverage(yaw, sp):
    """Every (e cell, de cell) interval, on-node points and beyond-grid points are visited."""
    e = np.array([wrap_angle(float(y - s)) for y, s in zip(yaw, sp)])
    de = np.abs(np.diff(e))
    ei = np.searchsorted(E_BP, np.abs(e[1:]), side="right")
    dj = np.searchsorted(DE_BP, de, side="right")
    return {(int(a), int(b)) for a, b in zip(ei, dj)}


@pytest.mark.parametrize("seed, around_pi", [(21, False), (22, True)])
def test_export_schedule_float_matches_the_python_controller(tmp_path, seed, around_pi):
    spec, out = _export(tmp_path, schedule_doc())
    binary = build_harness(out, FLOAT_HARNESS)
    yaw, sp = (np.array([np.float32(x) for x in seq], dtype=float) for seq in schedule_sequence(seed, around_pi=around_pi))
    assert _coverage(yaw, sp) >= {(a, b) for a in range(1, 5) for b in range(1, 4)}
    got = np.array([float.fromhex(t) for t in run_harness(binary, [f"{a.hex()} {b.hex()}" for a, b in zip(yaw, sp)])])
    assert np.array_equal(got, emulate_schedule_float(yaw, sp, float_table(spec)))
    table = spec.schedule
    ref, clipped = reference(yaw, sp, table, limit=LIMIT)
    assert 0.02 < clipped.mean() < 0.95
    kp_max, kit_max = float(np.max(table.kp)), float(np.max(table.ki)) * TC
    raw = yaw - sp
    e = np.array([wrap_angle(float(x)) for x in raw])
    w = np.array([float_wrap_error(x) for x in raw])
    de_err = U32 * np.abs(raw) + w                                  # error of the float e_k
    dl = abs(float_table(spec).limit - LIMIT)
    bound, b, e_prev = [], 0.0, e[0]
    for k in range(len(e)):
        d = abs(e[k] - e_prev) if k else 0.0
        dde = U32 * d + de_err[k] + (de_err[k - 1] if k else 0.0)
        g = gain_error_bounds(spec, fixed_point=False, de=de_err[k], dde=dde)
        v = abs(ref[k - 1]) + b if k else 0.0
        a, c = abs(e[k]), abs(e_prev)
        b += ((1 + 1e-6) * U32 * (kp_max * (a + c + 5 * d) + 5 * kit_max * a + 2 * v) + dl
              + (1 + 1e-6) * (g["kp"] * d + g["ki_t"] * a) + kp_max * (w[k] + (w[k - 1] if k else 0.0))
              + kit_max * w[k] + 16 * U64 * (v + kp_max * (a + c + d) + kit_max * a))
        bound.append(b)
        e_prev = e[k]
    err = np.abs(got - ref)
    print(f"max err {err.max():.3g}, final bound {bound[-1]:.3g}, clipped {clipped.mean():.0%}")
    assert np.all(err <= np.array(bound)) and bound[-1] < 0.05 * LIMIT


@pytest.mark.parametrize("seed, around_pi", [(31, False), (32, True)])
def test_export_schedule_fixed_point_is_the_q16_model_bit_for_bit(tmp_path, seed, around_pi):
    spec, out = _export(tmp_path, schedule_doc(), "--fixed-point")
    binary = build_harness(out, FIXED_HARNESS)
    yaw_f, sp_f = schedule_sequence(seed, around_pi=around_pi)
    yaw_q, sp_q = (np.round(x * 65536).astype(np.int64) for x in (yaw_f, sp_f))
    got = [int(t) for t in run_harness(binary, [f"{a} {b}" for a, b in zip(yaw_q, sp_q)])]
    model = Q16Schedule(fixed_table(spec))
    assert got == [model.update(a, b) for a, b in zip(yaw_q, sp_q)]
    yaw, sp = yaw_q / 65536.0, sp_q / 65536.0
    assert _coverage(yaw, sp) >= {(a, b) for a in range(1, 5) for b in range(1, 4)}
    table = spec.schedule
    ref, clipped = reference(yaw, sp, table, limit=LIMIT)
    assert 0.02 < clipped.mean() < 0.95
    g = gain_error_bounds(spec, fixed_point=True)
    s_kp = table_stats(table.kp, table.e_breakpoints, table.de_breakpoints)
    s_ki = table_stats(table.ki * TC, table.e_breakpoints, table.de_breakpoints)
    kp_max, kit_max = float(np.max(table.kp)), float(np.max(table.ki)) * TC
    raw = yaw - sp
    e = np.array([wrap_angle(float(x)) for x in raw])
    # the Q16.16 wrap removes n multiples of TWO_PI_Q / 2^16 instead of 2 pi: a known signed offset
    # (c_fixed.wrap_error bounds it), so its increment, not its size, enters Kp Δe
    turns = np.round((raw - e) / (2 * np.pi))
    w = turns * (TWO_PI_Q / 65536.0 - 2 * np.pi)
    assert np.all(np.abs(w) <= np.array([fixed_wrap_error(x) for x in raw]))
    dl = abs(fixed_table(spec).limit / 65536 - LIMIT)
    bound, b, e_prev = [], 0.0, e[0]
    for k in range(len(e)):
        wk = abs(w[k])
        dw = abs(w[k] - w[k - 1]) if k else 0.0
        d = (abs(e[k] - e_prev) if k else 0.0) + dw
        shift_kp = s_kp.s_e * wk + s_kp.s_de * dw    # gains looked up at a wrap-shifted (|e|, |Δe|)
        shift_ki = s_ki.s_e * wk + s_ki.s_de * dw
        v = abs(ref[k - 1]) + b if k else 0.0
        b += ((g["kp"] + shift_kp) * d + (g["ki_t"] + shift_ki) * (abs(e[k]) + wk) + HALF_LSB + dl
              + kp_max * dw + kit_max * wk + 16 * U64 * (v + kp_max * d + kit_max * abs(e[k])))
        bound.append(b)
        e_prev = e[k]
    err = np.abs(np.array(got) / 65536.0 - ref)
    print(f"max err {err.max():.3g}, final bound {bound[-1]:.3g}, gain bounds {g}")
    # a worst-case sum over 2400 updates (12 s): still a tenth of the clamp
    assert np.all(err <= np.array(bound)) and bound[-1] < 0.1 * LIMIT


@pytest.mark.parametrize("shape", [(1, 1), (1, 3), (4, 1)])
def test_export_schedule_degenerate_axes_compile_and_match(tmp_path, shape):
    m, n = shape
    doc = schedule_doc(e_bp=E_BP[:m], de_bp=DE_BP[:n], kp=[row[:n] for row in KP[:m]],
                       ki=[row[:n] for row in KI[:m]])
    yaw, sp = schedule_sequence(41, n=400, around_pi=True)
    yaw32, sp32 = (np.array([np.float32(x) for x in seq], dtype=float) for seq in (yaw, sp))
    (tmp_path / "f").mkdir()
    spec, out = _export(tmp_path / "f", doc)
    got = [float.fromhex(t) for t in run_harness(build_harness(out, FLOAT_HARNESS),
                                                 [f"{a.hex()} {b.hex()}" for a, b in zip(yaw32, sp32)])]
    assert np.array_equal(got, emulate_schedule_float(yaw32, sp32, float_table(spec)))
    (tmp_path / "q").mkdir()
    spec, out = _export(tmp_path / "q", doc, "--fixed-point")
    yaw_q, sp_q = (np.round(x * 65536).astype(np.int64) for x in (yaw, sp))
    got_q = [int(t) for t in run_harness(build_harness(out, FIXED_HARNESS), [f"{a} {b}" for a, b in zip(yaw_q, sp_q)])]
    model = Q16Schedule(fixed_table(spec))
    assert got_q == [model.update(a, b) for a, b in zip(yaw_q, sp_q)]


def test_export_schedule_objects_need_no_library(tmp_path):
    """Strict warnings, freestanding, no undefined symbol; the Q16.16 one with general registers only."""
    import subprocess

    cc = compiler()
    for fixed, extra in (((), []), (("--fixed-point",), ["-mgeneral-regs-only"])):
        where = tmp_path / ("q" if fixed else "f")
        where.mkdir()
        _, out = _export(where, schedule_doc(), *fixed)
        obj = out / "o.o"
        subprocess.run([cc, "-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror", "-Wconversion", "-Wdouble-promotion",
                        "-Wshadow", "-Wstrict-prototypes", "-Wmissing-prototypes", "-O2", "-ffreestanding", *extra,
                        "-c", str(out / "robust_pi_heading.c"), "-o", str(obj)], check=True, capture_output=True,
                       text=True, timeout=60)
        assert subprocess.run(["nm", "-u", str(obj)], check=True, capture_output=True, text=True).stdout.strip() == ""


def test_export_schedule_header_states_bounds_and_example(tmp_path):
    _, out = _export(tmp_path, schedule_doc(margin=[[1.1] * 3, [1.2] * 3, [1.05] * 3, [1.3] * 3]), "--fixed-point")
    header = (out / "robust_pi_heading.h").read_text()
    assert "schedule 4 x 3 nodes" in header and "margin 1.05 (claim.margin, 1/beta), smallest over the nodes" in header
    assert "|Kp| error <=" in header and "w_FL = (v_x - v_y - 0.18 * w_z) / 0.0485" in header
    assert "1140.0 * (e_w - e_w_prev) + 5640.0 * Tc * e_w" in header
