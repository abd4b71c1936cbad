"""Shared helpers of the export-c tests: gains files, compiling the generated C with a harness,
the Python reference (the numba ``heading_pi`` of the firmware model), bit-level emulations and
the rounding-error bounds stated in the generated headers (robust_pi.export.c_float / c_fixed)."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from robust_pi.export.c_fixed import wrap_q
from robust_pi.io.digest import sha256_file
from robust_pi.scenario import default_scenario_path
from robust_pi.export.c_float import INV_TWO_PI_F, PI_F, TWO_PI_F
from robust_pi.model.engine import layout as L
from robust_pi.model.firmware import heading_pi
from robust_pi.model.heading_law import wrap_angle

CFLAGS = ["-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror", "-O2", "-ffp-contract=off"]
U32 = 2.0 ** -24     # float unit roundoff
U64 = 2.0 ** -53     # double unit roundoff
HALF_LSB = 2.0 ** -17

GAINS = {"schema": "robust-pi/gains@1", "kind": "fixed", "kp": 28.57, "ki": 204.1, "control_period": 0.005,
         "form": "incremental", "units": {"kp": "1/s", "ki": "1/s^2"}, "mu_peak": 0.93, "margin": 1.0752,
         "certificate": "certificate.json",
         "provenance": {"scenario": "mecanum-heading-v1", "scenario_sha256": sha256_file(default_scenario_path()), "formulation": "robust-pi-v1",
                        "formulation_sha256": "cd" * 32, "tool_version": "0.1.0", "seed": 0}}

FLOAT_HARNESS = r"""#include <stdio.h>
#include "robust_pi_heading.h"
int main(void)
{
    robust_pi_heading_state state;
    float yaw, setpoint;
    robust_pi_heading_init(&state);
    while (scanf("%a %a", &yaw, &setpoint) == 2) {
        printf("%a\n", (double)robust_pi_heading_update(&state, yaw, setpoint));
    }
    return 0;
}
"""

FIXED_HARNESS = r"""#include <stdio.h>
#include "robust_pi_heading.h"
int main(void)
{
    robust_pi_heading_state state;
    long yaw, setpoint;
    robust_pi_heading_init(&state);
    while (scanf("%ld %ld", &yaw, &setpoint) == 2) {
        printf("%ld\n", (long)robust_pi_heading_update(&state, (int32_t)yaw, (int32_t)setpoint));
    }
    return 0;
}
"""


def write_gains(directory: Path, changes: dict | None = None, name: str = "gains.json", text: str | None = None) -> Path:
    path = directory / name
    path.write_text(text if text is not None else json.dumps({**GAINS, **(changes or {})}))
    return path


def compiler() -> str:
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.skip("no C compiler (cc/gcc) on PATH: the generated C cannot be compiled here")
    return cc


def build_harness(directory: Path, harness: str) -> Path:
    """Compile the generated robust_pi_heading.c in ``directory`` with ``harness``; returns the binary."""
    (directory / "harness.c").write_text(harness)
    binary = directory / "harness"
    subprocess.run([compiler(), *CFLAGS, "-I", str(directory), str(directory / "harness.c"),
                    str(directory / "robust_pi_heading.c"), "-o", str(binary)], check=True, capture_output=True,
                   text=True, timeout=60)
    return binary


def run_harness(binary: Path, lines: list[str]) -> list[str]:
    done = subprocess.run([str(binary)], input="\n".join(lines) + "\n", capture_output=True, text=True, check=True,
                          timeout=30)
    return done.stdout.split()


def heading_sequence(seed: int, n: int = 2000, scale: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Seeded (yaw, setpoint), rad: set heading jumps every 200 steps, yaw = set heading + ``scale`` x an AR(1)
    error with rare large jumps, so the PI both saturates and runs linear (scale ~ 28.57 / Kp)."""
    rng = np.random.default_rng(seed)
    setpoint = np.repeat(rng.uniform(-1.0, 1.0, n // 200 + 1), 200)[:n]
    r = np.zeros(n)
    for k in range(1, n):
        r[k] = 0.97 * r[k - 1] + rng.normal(0.0, 0.01) + (rng.normal(0.0, 0.4) if rng.random() < 0.01 else 0.0)
    return setpoint + scale * r, setpoint


def wrap_sequence(seed: int, n: int = 2000, scale: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """As ``heading_sequence`` around the ±180° seam: set headings near ±pi, and the yaw reported wrapped
    to (−pi, pi] as an IMU does, so it crosses ±180° back and forth (raw yaw − setpoint near ±2 pi)."""
    yaw, setpoint = heading_sequence(seed, n, scale)
    rng = np.random.default_rng(seed + 1000)
    seam = np.repeat(rng.choice([np.pi - 0.02, -np.pi + 0.03, 3.0, -3.1], n // 200 + 1), 200)[:n]
    offset = seam - setpoint
    return np.array([wrap_angle(float(y)) for y in yaw + offset]), setpoint + offset


def reference(yaw, setpoint, *, kp, ki, tc, limit):
    """The firmware model's heading PI (numba ``heading_pi``) from zero state: (corrections, clipped)."""
    fw = np.zeros(L.NFW)
    par = np.zeros(L.NPAR)
    par[L.HKP], par[L.HKI], par[L.TC], par[L.HCLAMP] = kp, ki, tc, limit
    out, clipped = np.empty(len(yaw)), np.zeros(len(yaw), dtype=bool)
    for k in range(len(yaw)):
        out[k], clipped[k] = heading_pi(fw, float(yaw[k]), float(setpoint[k]), par)
    return out, clipped


def wrap_float32(x):
    """numpy float32 transcription of the generated rpi_wrap."""
    f = np.float32
    pi, two_pi, inv = f(PI_F), f(TWO_PI_F), f(INV_TWO_PI_F)
    if x > pi or x <= -pi:
        x = f(x - f(float(int(f(x * inv)))) * two_pi)
        if x > pi:
            x = f(x - two_pi)
        elif x <= -pi:
            x = f(x + two_pi)
    return x


def emulate_float(yaw, setpoint, *, kp32, kit32, limit32):
    """numpy float32 transcription of the generated float C (same operation order, no FMA)."""
    f = np.float32
    value, e_prev, out, started = f(0.0), f(0.0), [], False
    for y, s in zip(yaw, setpoint):
        e = wrap_float32(f(f(y) - f(s)))
        de = f(e - e_prev) if started else f(0.0)
        started = True
        v = value + f(kp32) * de + f(kit32) * e
        v = min(max(v, f(-limit32)), f(limit32))
        value, e_prev = f(v), e
        out.append(-float(v))
    return np.array(out)


def emulate_fixed(yaw_q, setpoint_q, *, kp_q, kit_q, limit_q):
    """Python-integer transcription of the generated Q16.16 C."""
    def rnd(x):
        return (x + (1 << 15)) >> 16 if x >= 0 else -((-x + (1 << 15)) >> 16)
    value, e_prev, out, started = 0, 0, [], False
    for y, s in zip(yaw_q, setpoint_q):
        e = wrap_q(int(y) - int(s))
        de = e - e_prev if started else 0
        started = True
        v = max(-limit_q, min(limit_q, value + rnd(kp_q * de + kit_q * e)))
        value, e_prev = v, e
        out.append(-v)
    return out


def accumulated_bound(yaw, setpoint, ref, local):
    """B_k = B_{k-1} + local(|e_k|, |e_{k-1}|, |Δe_k|, |value_{k-1}| + B_{k-1}, k) on the wrapped error with
    e_{-1} = e_0: the clamp is 1-Lipschitz, errors add."""
    e = np.array([wrap_angle(float(y - s)) for y, s in zip(np.asarray(yaw, float), np.asarray(setpoint, float))])
    bounds, b, e_prev, v_prev = [], 0.0, e[0], 0.0
    for k in range(len(e)):
        b += local(abs(e[k]), abs(e_prev), abs(e[k] - e_prev), abs(v_prev) + b, k)
        bounds.append(b)
        e_prev, v_prev = e[k], -ref[k]
    return np.array(bounds)
