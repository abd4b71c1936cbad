r"""Single-precision C of the firmware heading PI (study eq. 8; ``robust_pi.model.firmware.heading_pi``).

Per update, with e_k = yaw_meas - setpoint (rad) and the constants rounded once to float:

    value_k = clamp(value_{k-1} + KP (e_k - e_{k-1}) + KI_T e_k, +-LIMIT),   correction = -value_k,

evaluated left to right exactly as the reference does. Constants are written as C99 hexadecimal
float literals, so the compiler reads back exactly the float this module rounded to.

Error versus exact arithmetic on the same float inputs (standard model fl(a op b) = (a op b)(1+d),
|d| <= u = 2^-24, no FMA contraction, FLT_EVAL_METHOD 0): one update adds at most
u [Kp (|e_k| + |e_{k-1}| + 5|e_k - e_{k-1}|) + 5 KiT |e_k| + 2 |value_{k-1}|] + |LIMIT - L| (first
order in u) to |value error|, since the clamp is 1-Lipschitz; errors of successive updates add.
"""

from __future__ import annotations

import math

import numpy as np

from robust_pi.errors import BadInputError
from robust_pi.export.c_inputs import ExportSpec

UNIT_ROUNDOFF = 2.0 ** -24


def float32(x: float) -> float:
    """x rounded to the nearest single-precision float (returned as a Python float; inf beyond its range)."""
    with np.errstate(over="ignore"):
        return float(np.float32(x))


def c_float_literal(x: float) -> str:
    """Exact C99 hex literal of the float32 value x, e.g. ``0x1.8p+1f``."""
    text = float(x).hex()
    mantissa, exponent = text.split("p")
    if "." in mantissa:
        mantissa = mantissa.rstrip("0").rstrip(".")
    return f"{mantissa}p{exponent}f"


def float_constants(spec: ExportSpec) -> dict[str, float]:
    """KP, KI_T, LIMIT, TC as floats; a gain that overflows float is bad input naming it."""
    values = {"KP": ("kp", spec.kp), "KI_T": ("ki", spec.ki_t), "LIMIT": (None, spec.heading_limit),
              "TC": (None, spec.control_period)}
    out = {}
    for name, (key, exact) in values.items():
        rounded = float32(exact)
        if not math.isfinite(rounded) or (exact != 0 and rounded == 0):
            where = (spec.gains_source, key) if key else (spec.scenario_source, "firmware.heading_limit")
            raise BadInputError(f"{exact!r} does not fit a single-precision float", source=where[0], key=where[1])
        out[name] = rounded
    return out


def float_header_body(spec: ExportSpec) -> str:
    c = float_constants(spec)
    return f"""#define ROBUST_PI_HEADING_KP {c_float_literal(c['KP'])}   /* Kp = {spec.kp!r} 1/s -> {c['KP']!r} */
#define ROBUST_PI_HEADING_KI_T {c_float_literal(c['KI_T'])}   /* Ki*Tc = {spec.ki!r} * {spec.control_period!r} = {spec.ki_t!r} -> {c['KI_T']!r} (per sample) */
#define ROBUST_PI_HEADING_LIMIT {c_float_literal(c['LIMIT'])}   /* clamp of value: {spec.heading_limit!r} rad/s -> {c['LIMIT']!r} */
#define ROBUST_PI_HEADING_TC {c_float_literal(c['TC'])}   /* control period Tc = {spec.control_period!r} s -> {c['TC']!r} */

/* Controller state; robust_pi_heading_init sets both to zero. */
typedef struct {{
    float value;   /* accumulated output before the sign flip, rad/s, |value| <= LIMIT */
    float e_prev;  /* previous heading error, rad */
}} robust_pi_heading_state;

void robust_pi_heading_init(robust_pi_heading_state *state);

/* One update at the control period: e = yaw_meas_rad - setpoint_rad (rad);
 * returns the yaw-rate correction (rad/s) to add to the body yaw-rate command, = -value. */
float robust_pi_heading_update(robust_pi_heading_state *state, float yaw_meas_rad, float setpoint_rad);
"""


FLOAT_SOURCE_BODY = """void robust_pi_heading_init(robust_pi_heading_state *state)
{
    state->value = 0.0f;
    state->e_prev = 0.0f;
}

float robust_pi_heading_update(robust_pi_heading_state *state, float yaw_meas_rad, float setpoint_rad)
{
    float e = yaw_meas_rad - setpoint_rad;
    float v = state->value + ROBUST_PI_HEADING_KP * (e - state->e_prev) + ROBUST_PI_HEADING_KI_T * e;
    if (v > ROBUST_PI_HEADING_LIMIT) {
        v = ROBUST_PI_HEADING_LIMIT;
    } else if (v < -ROBUST_PI_HEADING_LIMIT) {
        v = -ROBUST_PI_HEADING_LIMIT;
    }
    state->value = v;
    state->e_prev = e;
    return -v;
}
"""
