r"""Single-precision C of the firmware heading PI (study eq. 8; ``robust_pi.model.firmware.heading_pi``).

Per update, with e_k = wrap(yaw_meas - setpoint) in (-PI, PI] (rad; ``heading_law.wrap_angle``:
x - TWO_PI trunc(x INV_TWO_PI), then one conditional +-TWO_PI step, no library call), e_{-1} = e_0
on the first call, and the constants rounded once to float:

    value_k = clamp(value_{k-1} + KP (e_k - e_{k-1}) + KI_T e_k, +-LIMIT),   correction = -value_k,

evaluated left to right exactly as the reference does. Constants are written as C99 hexadecimal
float literals, so the compiler reads back exactly the float this module rounded to.

Error versus exact arithmetic on the same float inputs (standard model fl(a op b) = (a op b)(1+d),
|d| <= u = 2^-24, no FMA contraction, FLT_EVAL_METHOD 0): one update adds at most
u [Kp (|e_k| + |e_{k-1}| + 5|e_k - e_{k-1}|) + 5 KiT |e_k| + 2 |value_{k-1}|] + |LIMIT - L| (first
order in u) to |value error|, since the clamp is 1-Lipschitz; errors of successive updates add.
When the wrap acts (|x| > PI for x = fl(yaw - setpoint)) it adds to |e_k| an error of at most
eps_w = (|x|/2pi + 1) |2pi - TWO_PI| + u (|x| + 3 pi) (``wrap_error``: N <= |x|/2pi + 1 multiples of
TWO_PI are removed in all, the product n TWO_PI is rounded once (u |n| 2pi <= u |x|), the
subtraction once (|result| < 2 pi) and the conditional step once (|result| <= pi)), which enters
value as Kp (eps_w,k + eps_w,k-1) + KI_T eps_w,k. Near e = +-pi the float and exact wraps may pick opposite
ends of the interval (a 2 pi difference of the same angle): the bound holds for |e| < pi - eps_w.
"""

from __future__ import annotations

import math

import numpy as np

from robust_pi.errors import BadInputError
from robust_pi.export.c_inputs import ExportSpec

UNIT_ROUNDOFF = 2.0 ** -24
PI_F, TWO_PI_F, INV_TWO_PI_F = (float(np.float32(x)) for x in (math.pi, 2 * math.pi, 1 / (2 * math.pi)))


def wrap_error(raw: float) -> float:
    """Bound on |float wrap - exact wrap| of the raw difference yaw - setpoint (module docstring)."""
    if abs(raw) <= math.pi * (1 - 2 * UNIT_ROUNDOFF):
        return 0.0
    return (abs(raw) / (2 * math.pi) + 1) * abs(2 * math.pi - TWO_PI_F) + UNIT_ROUNDOFF * (abs(raw) + 3 * math.pi)


WRAP_DEFINES = """#define ROBUST_PI_HEADING_PI {pi}   /* pi rounded to float: the error is wrapped to (-PI, PI] */
#define ROBUST_PI_HEADING_TWO_PI {two_pi}
#define ROBUST_PI_HEADING_INV_TWO_PI {inv_two_pi}
"""


def wrap_defines() -> str:
    return WRAP_DEFINES.format(pi=c_float_literal(PI_F), two_pi=c_float_literal(TWO_PI_F),
                               inv_two_pi=c_float_literal(INV_TWO_PI_F))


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
{wrap_defines()}
/* Controller state; robust_pi_heading_init zeroes it (started = 0: the first update takes e_prev = e). */
typedef struct {{
    float value;   /* accumulated output before the sign flip, rad/s, |value| <= LIMIT */
    float e_prev;  /* previous heading error, rad */
    int started;   /* 0 before the first update */
}} robust_pi_heading_state;

void robust_pi_heading_init(robust_pi_heading_state *state);

/* One update at the control period: e = wrap(yaw_meas_rad - setpoint_rad) in (-PI, PI] (rad);
 * returns the yaw-rate correction (rad/s) to add to the body yaw-rate command, = -value. */
float robust_pi_heading_update(robust_pi_heading_state *state, float yaw_meas_rad, float setpoint_rad);
"""


FLOAT_WRAP = """/* x reduced to (-PI, PI]: x - TWO_PI trunc(x / TWO_PI), then one conditional step (|x| < 2^31 rad). */
static float rpi_wrap(float x)
{
    if (x > ROBUST_PI_HEADING_PI || x <= -ROBUST_PI_HEADING_PI) {
        x -= (float)(long)(x * ROBUST_PI_HEADING_INV_TWO_PI) * ROBUST_PI_HEADING_TWO_PI;
        if (x > ROBUST_PI_HEADING_PI) {
            x -= ROBUST_PI_HEADING_TWO_PI;
        } else if (x <= -ROBUST_PI_HEADING_PI) {
            x += ROBUST_PI_HEADING_TWO_PI;
        }
    }
    return x;
}
"""

#: The state's reset, shared by the fixed-gain and the scheduled float controllers.
FLOAT_INIT = """void robust_pi_heading_init(robust_pi_heading_state *state)
{
    state->value = 0.0f;
    state->e_prev = 0.0f;
    state->started = 0;
}
"""

FLOAT_SOURCE_BODY = FLOAT_WRAP + "\n" + FLOAT_INIT + """
float robust_pi_heading_update(robust_pi_heading_state *state, float yaw_meas_rad, float setpoint_rad)
{
    float e = rpi_wrap(yaw_meas_rad - setpoint_rad);
    float de = state->started ? e - state->e_prev : 0.0f;
    float v = state->value + ROBUST_PI_HEADING_KP * de + ROBUST_PI_HEADING_KI_T * e;
    if (v > ROBUST_PI_HEADING_LIMIT) {
        v = ROBUST_PI_HEADING_LIMIT;
    } else if (v < -ROBUST_PI_HEADING_LIMIT) {
        v = -ROBUST_PI_HEADING_LIMIT;
    }
    state->value = v;
    state->e_prev = e;
    state->started = 1;
    return -v;
}
"""
