"""The generated C, compiled with a harness, against the firmware model's heading PI (numba heading_pi).

Float variant: bit-identical to a numpy float32 transcription (same order, -ffp-contract=off), and
within the float32 rounding bound stated in the header of the float64 reference. Fixed-point variant:
bit-identical to a Python-integer transcription, and within the stated quantisation bound. Both on
seeded sequences that saturate the clamp part of the time."""

from __future__ import annotations

import re
import subprocess

import numpy as np
import pytest

from helpers_export import (FIXED_HARNESS, FLOAT_HARNESS, HALF_LSB, U32, U64, accumulated_bound, build_harness,
                            compiler, emulate_fixed, emulate_float, heading_sequence, reference, run_harness,
                            wrap_sequence, write_gains)
from robust_pi.cli.main import run
from robust_pi.export.c_fixed import fixed_constants
from robust_pi.export.c_fixed import wrap_error as fixed_wrap_error
from robust_pi.export.c_float import float_constants
from robust_pi.export.c_float import wrap_error as float_wrap_error
from robust_pi.export.c_inputs import read_export_spec

CASES = [({"kp": 28.57, "ki": 204.1}, 11, heading_sequence), ({"kp": 6.0, "ki": 4.0}, 12, heading_sequence),
         ({"kp": 1.9, "ki": 0.7}, 13, heading_sequence), ({"kp": 28.57, "ki": 204.1}, 14, wrap_sequence),
         ({"kp": 6.0, "ki": 4.0}, 15, wrap_sequence)]


def _export(tmp_path, gains: dict, *fixed):
    gains_path = write_gains(tmp_path, gains)
    out = tmp_path / "fw"
    assert run(["export-c", str(gains_path), "--out", str(out), "--quiet", *fixed]) == 0
    return read_export_spec(gains_path), out


def _clipped_fraction_ok(clipped):
    assert 0.05 < clipped.mean() < 0.95, f"sequence saturates {clipped.mean():.0%} of the time"


@pytest.mark.parametrize("gains, seed, sequence", CASES)
def test_export_float_matches_reference(tmp_path, gains, seed, sequence):
    spec, out = _export(tmp_path, gains)
    binary = build_harness(out, FLOAT_HARNESS)
    c = float_constants(spec)
    yaw, sp = (np.array([np.float32(x) for x in seq], dtype=float) for seq in sequence(seed, scale=28.57 / gains["kp"]))
    got = np.array([float.fromhex(t) for t in run_harness(binary, [f"{a.hex()} {b.hex()}" for a, b in zip(yaw, sp)])])
    assert got.shape == yaw.shape
    emulated = emulate_float(yaw, sp, kp32=c["KP"], kit32=c["KI_T"], limit32=c["LIMIT"])
    assert np.array_equal(got, emulated), "C float output differs from the float32 transcription"
    ref, clipped = reference(yaw, sp, kp=spec.kp, ki=spec.ki, tc=spec.control_period, limit=spec.heading_limit)
    _clipped_fraction_ok(clipped)
    kp, kit, dl = spec.kp, spec.ki_t, abs(c["LIMIT"] - spec.heading_limit)

    w = [float_wrap_error(y - s) for y, s in zip(yaw, sp)]

    def local(a, b, d, v, k):   # c_float docstring; (1 + 1e-6) covers the O(u^2) terms, 4 U64 the float64 reference
        return ((1 + 1e-6) * U32 * (kp * (a + b + 5 * d) + 5 * kit * a + 2 * v) + dl
                + 4 * U64 * (v + kp * (a + b + d) + kit * a) + kp * (w[k] + w[k - 1]) + kit * w[k])
    bound = accumulated_bound(yaw, sp, ref, local)
    err = np.abs(got - ref)
    print(f"max err {np.max(err):.3g}, final bound {bound[-1]:.3g}, clipped {clipped.mean():.0%}")
    assert np.all(err <= bound), f"max excess {np.max(err - bound):.3g}"
    # the bound says something at this length (around the seam, fl(2 pi) != 2 pi enters every wrapped step)
    assert bound[-1] < (5e-2 if sequence is wrap_sequence else 2e-2) * spec.heading_limit


@pytest.mark.parametrize("gains, seed, sequence", CASES)
def test_export_fixed_point_matches_reference(tmp_path, gains, seed, sequence):
    spec, out = _export(tmp_path, gains, "--fixed-point")
    binary = build_harness(out, FIXED_HARNESS)
    c = fixed_constants(spec)
    yaw_f, sp_f = sequence(seed, scale=28.57 / gains["kp"])
    yaw_q, sp_q = (np.round(x * 65536).astype(np.int64) for x in (yaw_f, sp_f))
    got_q = [int(t) for t in run_harness(binary, [f"{a} {b}" for a, b in zip(yaw_q, sp_q)])]
    assert got_q == emulate_fixed(yaw_q, sp_q, kp_q=c["KP"].q, kit_q=c["KI_T"].q, limit_q=c["LIMIT"].q)
    yaw, sp = yaw_q / 65536.0, sp_q / 65536.0            # exact: the reference sees the same inputs
    ref, clipped = reference(yaw, sp, kp=spec.kp, ki=spec.ki, tc=spec.control_period, limit=spec.heading_limit)
    _clipped_fraction_ok(clipped)
    dkp, dki, dl = c["KP"].error, c["KI_T"].error, c["LIMIT"].error
    assert max(dkp, dki, dl) <= HALF_LSB
    kp, kit = spec.kp, spec.ki_t

    w = [fixed_wrap_error(y - s) for y, s in zip(yaw, sp)]

    def local(a, b, d, v, k):   # c_fixed docstring, plus 4 U64 for the float64 reference's own rounding
        return (dkp * d + dki * a + HALF_LSB + dl + 4 * U64 * (v + kp * d + kit * a)
                + kp * (w[k] + w[k - 1]) + kit * w[k])
    bound = accumulated_bound(yaw, sp, ref, local)
    err = np.abs(np.array(got_q) / 65536.0 - ref)
    print(f"max err {np.max(err):.3g}, final bound {bound[-1]:.3g}, clipped {clipped.mean():.0%}")
    assert np.all(err <= bound), f"max excess {np.max(err - bound):.3g}"


def test_export_c_objects_need_no_library(tmp_path):
    """Both variants compile freestanding, warning-free, with no undefined symbol (no libc, no helpers);
    the fixed-point one also with general registers only (no floating point at all)."""
    cc = compiler()
    for fixed, extra in (((), []), (("--fixed-point",), ["-mgeneral-regs-only"])):
        where = tmp_path / ("fixed" if fixed else "float")
        where.mkdir()
        _, out = _export(where, {}, *fixed)
        obj = out / "o.o"
        subprocess.run([cc, *["-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror", "-Wconversion", "-Wdouble-promotion", "-Wshadow", "-Wstrict-prototypes", "-Wmissing-prototypes", "-O2"],
                        "-ffreestanding", *extra, "-c", str(out / "robust_pi_heading.c"), "-o", str(obj)],
                       check=True, capture_output=True, text=True, timeout=60)
        undefined = subprocess.run(["nm", "-u", str(obj)], check=True, capture_output=True, text=True).stdout
        assert undefined.strip() == ""
        if fixed:
            code = "".join(re.sub(r"/\*.*?\*/", "", (out / n).read_text(), flags=re.S)
                           for n in ("robust_pi_heading.h", "robust_pi_heading.c"))
            assert not re.search(r"\b(float|double)\b|\d\.\d|\d[eE][+-]?\d", code)
