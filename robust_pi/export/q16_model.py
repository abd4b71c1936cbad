"""Bit-exact Python model of the generated Q16.16 heading controllers (fixed gains or a schedule).

Python integers carry the C's int32 / int64 values exactly (no intermediate exceeds 2^51, see
``c_fixed`` and ``c_schedule``), so the outputs equal the compiled C's bit for bit; the tests
check that on host and Cortex-M3 builds. Use it to evaluate what the MCU will do, e.g. the
quantised gains a certificate re-check needs.
"""

from __future__ import annotations

from robust_pi.export.c_fixed import ONE, wrap_q
from robust_pi.export.c_schedule import FixedTable


def round_q16(x: int) -> int:
    """round(x / 2^16), halves away from zero (the C's rpi_round_q16)."""
    return (x + (1 << 15)) >> 16 if x >= 0 else -((-x + (1 << 15)) >> 16)


def axis_q(x: int, bp: list[int], inv: list[int]) -> tuple[int, int]:
    """(i, t) of the C's rpi_axis_q; a single breakpoint gives (0, 0)."""
    n = len(bp)
    if n == 1 or x <= bp[0]:
        return 0, 0
    if x >= bp[-1]:
        return n - 2, ONE
    k = 0
    while x >= bp[k + 1]:
        k += 1
    return k, min(((x - bp[k]) * inv[k]) >> 16, ONE)


def lerp_q(a: int, b: int, t: int) -> int:
    return a + round_q16(t * (b - a))


def bilinear_q(table: list[list[int]], i: int, t: int, j: int, s: int) -> int:
    m, n = len(table), len(table[0])
    row = (lambda r: lerp_q(table[r][j], table[r][j + 1], s)) if n > 1 else (lambda r: table[r][0])
    return row(0) if m == 1 else lerp_q(row(i), row(i + 1), t)


class Q16Schedule:
    """The generated scheduled controller's state and update, in Python integers."""

    def __init__(self, table: FixedTable):
        self.table = table
        self.value, self.e_prev, self.started = 0, 0, False

    def gains(self, e: int, de: int) -> tuple[int, int]:
        q = self.table
        i, t = axis_q(abs(e), q.e_bp, q.e_inv)
        j, s = axis_q(abs(de), q.de_bp, q.de_inv)
        return bilinear_q(q.kp, i, t, j, s), bilinear_q(q.ki_t, i, t, j, s)

    def update(self, yaw_q: int, setpoint_q: int) -> int:
        e = wrap_q(int(yaw_q) - int(setpoint_q))
        de = e - self.e_prev if self.started else 0
        kp, ki_t = self.gains(e, de)
        lim = self.table.limit
        self.value = max(-lim, min(lim, self.value + round_q16(kp * de + ki_t * e)))
        self.e_prev, self.started = e, True
        return -self.value


def q16_fixed_run(yaw_q, setpoint_q, *, kp_q: int, kit_q: int, limit_q: int) -> list[int]:
    """Outputs of the generated fixed-gain Q16.16 controller from its initial state."""
    value, e_prev, started, out = 0, 0, False, []
    for y, s in zip(yaw_q, setpoint_q):
        e = wrap_q(int(y) - int(s))
        de = e - e_prev if started else 0
        value = max(-limit_q, min(limit_q, value + round_q16(kp_q * de + kit_q * e)))
        e_prev, started = e, True
        out.append(-value)
    return out
