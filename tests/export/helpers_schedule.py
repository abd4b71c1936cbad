"""Shared helpers of the schedule export tests: a schedule document, the Python controller
(robust_pi.model.heading_law.scheduled_step, as the simulation runs it), a float32 transcription of
the generated float C, recorded sequences that cross cell boundaries and the ±180° seam, harnesses
with the sequence compiled in (for targets without a standard input)."""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np

from robust_pi.export.gains import schedule_document
from robust_pi.model.heading_law import scheduled_step, wrap_angle

from helpers_export import wrap_float32

E_BP = [0.0, 0.05, 0.2, 0.6]          # rad
DE_BP = [0.0, 0.002, 0.01]            # rad per period
KP = [[28.0, 24.0, 18.0], [22.0, 18.0, 14.0], [12.0, 10.0, 8.0], [6.0, 5.0, 4.0]]
KI = [[200.0, 160.0, 120.0], [120.0, 100.0, 80.0], [40.0, 30.0, 20.0], [10.0, 8.0, 6.0]]


def schedule_doc(*, e_bp=E_BP, de_bp=DE_BP, kp=KP, ki=KI, period=0.005, **extra) -> dict:
    doc = schedule_document(e_breakpoints=e_bp, de_breakpoints=de_bp, kp=kp, ki=ki, period=period,
                            provenance={"scenario": "mecanum-heading-v1"}, certificate="certificate.json")
    doc.update(extra)
    return doc


def write_doc(directory: Path, doc: dict, name: str = "schedule.json") -> Path:
    path = directory / name
    path.write_text(json.dumps(doc))
    return path


def reference(yaw, setpoint, table, *, limit):
    """The Python run-time controller from its initial state: (corrections, clipped)."""
    value, e_prev, started = 0.0, 0.0, False
    out, clipped = np.empty(len(yaw)), np.zeros(len(yaw), dtype=bool)
    for k, (y, s) in enumerate(zip(yaw, setpoint)):
        value, e_prev, clipped[k] = scheduled_step(value, e_prev, started, float(y), float(s), table.e_breakpoints,
                                                   table.de_breakpoints, table.kp, table.ki,
                                                   table.control_period, limit)
        started = True
        out[k] = -value
    return out, clipped


def emulate_schedule_float(yaw, setpoint, ft):
    """numpy float32 transcription of the generated scheduled float C (same order, no FMA)."""
    f = np.float32
    e_bp, de_bp = [f(x) for x in ft.e_bp], [f(x) for x in ft.de_bp]
    kp = [[f(x) for x in row] for row in ft.kp]
    kit = [[f(x) for x in row] for row in ft.ki_t]
    lim = f(ft.limit)

    def axis(x, bp):
        if len(bp) == 1 or x <= bp[0]:
            return 0, f(0.0)
        if x >= bp[-1]:
            return len(bp) - 2, f(1.0)
        k = 0
        while x >= bp[k + 1]:
            k += 1
        return k, f(f(x - bp[k]) / f(bp[k + 1] - bp[k]))

    def bil(T, i, t, j, s):
        row = (lambda r: f(T[r][j] + f(s * f(T[r][j + 1] - T[r][j])))) if len(T[0]) > 1 else (lambda r: T[r][0])
        if len(T) == 1:
            return row(0)
        k0, k1 = row(i), row(i + 1)
        return f(k0 + f(t * f(k1 - k0)))

    value, e_prev, started, out = f(0.0), f(0.0), False, []
    for y, s in zip(yaw, setpoint):
        e = wrap_float32(f(f(y) - f(s)))
        de = f(e - e_prev) if started else f(0.0)
        i, t = axis(abs(e), e_bp)
        j, w = axis(abs(de), de_bp)
        v = f(f(value + f(bil(kp, i, t, j, w) * de)) + f(bil(kit, i, t, j, w) * e))
        v = min(max(v, -lim), lim)
        value, e_prev, started = f(v), e, True
        out.append(-float(v))
    return np.array(out)


def schedule_sequence(seed: int, n: int = 2400, around_pi: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """(yaw, setpoint), rad: set-heading jumps, an AR(1) error with rare jumps whose |e| and |Δe| sweep all
    cells and beyond the grid, a segment that sits exactly on the breakpoints; ``around_pi``: set headings
    near ±pi and the yaw reported wrapped to (−pi, pi], so it crosses ±180°."""
    rng = np.random.default_rng(seed)
    setpoint = np.repeat(rng.uniform(-1.0, 1.0, n // 300 + 1), 300)[:n]
    r = np.zeros(n)
    for k in range(1, n):
        r[k] = 0.985 * r[k - 1] + rng.normal(0.0, 0.006) + (rng.normal(0.0, 0.3) if rng.random() < 0.01 else 0.0)
    on_nodes = np.concatenate([np.repeat(E_BP, 3), np.arange(6) * DE_BP[1], 0.01 + np.arange(4) * DE_BP[2]])
    r[100:100 + on_nodes.size] = on_nodes
    setpoint[100:100 + on_nodes.size] = 0.0     # e = r exactly: the controller sits on the nodes
    yaw = setpoint + r
    if around_pi:
        seam = np.repeat(rng.choice([np.pi - 0.02, -np.pi + 0.03, 3.0, -3.1], n // 300 + 1), 300)[:n]
        yaw = np.array([wrap_angle(float(y)) for y in yaw + seam - setpoint])
        setpoint = seam
    return yaw, setpoint


def embedded_harness(inputs: list[tuple[str, str]], *, fixed_point: bool) -> str:
    """A harness with the recorded sequence as a C array, printing one output per line (no stdin needed):
    Q16.16 as a decimal integer, float as the hex of its IEEE bits (newlib's printf has no %a)."""
    ctype = "int32_t" if fixed_point else "float"
    if fixed_point:
        emit = 'printf("%ld\\n", (long)robust_pi_heading_update(&state, seq[k][0], seq[k][1]));'
    else:
        emit = ('float u = robust_pi_heading_update(&state, seq[k][0], seq[k][1]);\n'
                '        uint32_t bits;\n        memcpy(&bits, &u, sizeof bits);\n'
                '        printf("%08lx\\n", (unsigned long)bits);')
    rows = ",\n    ".join(f"{{{a}, {b}}}" for a, b in inputs)
    return f"""#include <stdio.h>
#include <stdint.h>
#include <string.h>
#include "robust_pi_heading.h"
static const {ctype} seq[{len(inputs)}][2] = {{
    {rows}
}};
int main(void)
{{
    robust_pi_heading_state state;
    unsigned k;
    robust_pi_heading_init(&state);
    for (k = 0; k < sizeof seq / sizeof seq[0]; k++) {{
        {emit}
    }}
    return 0;
}}
"""


def float_bits(lines: list[str]) -> np.ndarray:
    """The harness's float outputs from their IEEE bit patterns."""
    return np.array([struct.unpack("<f", struct.pack("<I", int(t, 16)))[0] for t in lines], dtype=float)
