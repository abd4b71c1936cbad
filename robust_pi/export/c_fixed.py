r"""Integer-only C of the firmware heading PI (study eq. 8) in Q16.16 for a Cortex-M3.

Formats: angles (rad), rates (rad/s), Kp (1/s) and the per-sample gain Ki T_c are int32 Q16.16
(x = X / 2^16). One update, with int64 intermediates:

    e_k   = wrap_q(yaw_q - setpoint_q) in (PI_Q - TWO_PI_Q, PI_Q]   (Q16.16, exact modulo TWO_PI_Q)
    acc   = KP_Q (e_k - e_{k-1}) + KI_T_Q e_k                       (Q32.32, exact; e_{-1} = e_0)
    value = clamp(value + round(acc / 2^16), +-LIMIT_Q)             (round half away from zero)
    correction = -value.

The wrap reduces each input modulo TWO_PI_Q = round(2 pi 2^16) = 411775 first (int32 %, SDIV + MLS
on a Cortex-M3), so the difference cannot overflow, then at most two +-TWO_PI_Q steps; the result is
the unique representative of yaw_q - setpoint_q modulo TWO_PI_Q in (PI_Q - TWO_PI_Q, PI_Q], PI_Q =
round(pi 2^16) = 205887. Versus the exact wrap of the same inputs it differs by n |2 pi - TWO_PI_Q/2^16|
<= n 2.6e-6 rad for n = |round((yaw - setpoint)/2 pi)| turns (``wrap_error``), except within that
distance of e = +-pi, where either end of the interval may be chosen.

Overflow: |e| <= PI_Q < 2^18, so |e_k - e_{k-1}| < 2^19 and |acc| < 2^31 (2^19 + 2^18) < 2^51.
Each product is int32 x int32 -> int64 (SMULL on a Cortex-M3); the rounding uses shifts of
non-negative numbers only, no division.

Error versus exact arithmetic on the same Q16.16 inputs: a constant c quantised to c_q = round(c 2^16)
has |c - c_q/2^16| <= 2^-17; one update adds at most
|Kp - Kp_q| |e_k - e_{k-1}| + |KiT - KiT_q| |e_k| + 2^-17 + |L - L_q| to |value error| (the clamp is
1-Lipschitz); errors of successive updates add (the integrator keeps them).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

from robust_pi.errors import BadInputError
from robust_pi.export.c_inputs import ExportSpec

FRAC_BITS = 16
ONE = 1 << FRAC_BITS
INT32_MAX = 2 ** 31 - 1
PI_Q = 205887           # round(pi 2^16)
TWO_PI_Q = 411775       # round(2 pi 2^16)
TWO_PI_ERROR = float(abs(Fraction(TWO_PI_Q, ONE) - Fraction(2 * 3.141592653589793)))  # < 2.6e-6 rad (float64 2 pi)


def wrap_q(x: int) -> int:
    """Python model of the C wrap: the representative of x modulo TWO_PI_Q in (PI_Q - TWO_PI_Q, PI_Q]."""
    low = PI_Q - TWO_PI_Q + 1
    return (x - low) % TWO_PI_Q + low


def wrap_error(raw: float) -> float:
    """Bound on |fixed wrap - exact wrap| (rad) for the raw difference yaw - setpoint (rad), module docstring."""
    return (abs(raw) / (2 * 3.141592653589793) + 1.0) * TWO_PI_ERROR if abs(raw) > 3.1 else 0.0


FIXED_WRAP = """/* (yaw - setpoint) modulo TWO_PI_Q in (PI_Q - TWO_PI_Q, PI_Q]: rad, Q16.16, never overflows. */
static int32_t rpi_wrap_q16(int32_t yaw, int32_t setpoint)
{
    int32_t e = yaw % ROBUST_PI_HEADING_TWO_PI_Q - setpoint % ROBUST_PI_HEADING_TWO_PI_Q;
    if (e > ROBUST_PI_HEADING_PI_Q) {
        e -= ROBUST_PI_HEADING_TWO_PI_Q;
    }
    if (e > ROBUST_PI_HEADING_PI_Q) {
        e -= ROBUST_PI_HEADING_TWO_PI_Q;
    }
    if (e <= ROBUST_PI_HEADING_PI_Q - ROBUST_PI_HEADING_TWO_PI_Q) {
        e += ROBUST_PI_HEADING_TWO_PI_Q;
    }
    if (e <= ROBUST_PI_HEADING_PI_Q - ROBUST_PI_HEADING_TWO_PI_Q) {
        e += ROBUST_PI_HEADING_TWO_PI_Q;
    }
    return e;
}
"""

WRAP_DEFINES = (f"#define ROBUST_PI_HEADING_PI_Q INT32_C({PI_Q})   /* round(pi 2^16) */\n"
                f"#define ROBUST_PI_HEADING_TWO_PI_Q INT32_C({TWO_PI_Q})   /* round(2 pi 2^16); the error is wrapped to "
                f"(PI_Q - TWO_PI_Q, PI_Q] */\n")


@dataclass(frozen=True, kw_only=True)
class QConstant:
    """A constant c as the integer q = round(c 2^16) and its exact quantisation error |c - q/2^16|."""

    exact: float
    q: int

    @property
    def error(self) -> float:
        return float(abs(Fraction(self.exact) - Fraction(self.q, ONE)))


def quantise(value: float, *, source: str, key: str) -> QConstant:
    """round(value 2^16) half away from zero (value >= 0 here); refuses what int32 cannot hold or rounds to 0."""
    q = int(Fraction(value) * ONE + Fraction(1, 2)) if value >= 0 else -int(-Fraction(value) * ONE + Fraction(1, 2))
    if abs(q) > INT32_MAX:
        raise BadInputError(f"{value!r} does not fit Q16.16 (|x| < 32768 required)", source=source, key=key)
    if value != 0 and q == 0:
        raise BadInputError(f"{value!r} rounds to 0 in Q16.16 (resolution 2^-16): the exported term would vanish",
                            source=source, key=key)
    return QConstant(exact=value, q=q)


def fixed_constants(spec: ExportSpec) -> dict[str, QConstant]:
    """KP_Q, KI_T_Q, LIMIT_Q, TC_Q; bad input names ``kp``, ``ki`` or ``firmware.heading_limit``."""
    return {"KP": quantise(spec.kp, source=spec.gains_source, key="kp"),
            "KI_T": quantise(spec.ki_t, source=spec.gains_source, key="ki"),
            "LIMIT": quantise(spec.heading_limit, source=spec.scenario_source, key="firmware.heading_limit"),
            "TC": quantise(spec.control_period, source=spec.scenario_source, key="firmware.control_period")}


def fixed_header_body(spec: ExportSpec) -> str:
    c = fixed_constants(spec)
    lines = [f"#define ROBUST_PI_HEADING_FRAC_BITS {FRAC_BITS}   /* every constant and signal is Q16.16: x = X / 65536 */"]
    notes = {"KP": f"Kp = {spec.kp!r} 1/s", "KI_T": f"Ki*Tc = {spec.ki!r} * {spec.control_period!r} = {spec.ki_t!r}",
             "LIMIT": f"clamp {spec.heading_limit!r} rad/s", "TC": f"Tc = {spec.control_period!r} s"}
    for name, const in c.items():
        lines.append(f"#define ROBUST_PI_HEADING_{name}_Q INT32_C({const.q})   /* {notes[name]}; "
                     f"|exact - Q/2^16| = {const.error:.3e} <= 2^-17 */")
    return "\n".join(lines) + "\n" + WRAP_DEFINES + """
/* Controller state (Q16.16); robust_pi_heading_init zeroes it (started = 0: the first update takes e_prev = e). */
typedef struct {
    int32_t value;   /* accumulated output before the sign flip, rad/s, |value| <= LIMIT_Q */
    int32_t e_prev;  /* previous heading error, rad */
    int32_t started; /* 0 before the first update */
} robust_pi_heading_state;

void robust_pi_heading_init(robust_pi_heading_state *state);

/* One update at the control period. Inputs: measured yaw and set heading, rad, Q16.16 (any int32;
 * the error is wrapped to (-pi, pi]).
 * Returns the yaw-rate correction, rad/s, Q16.16 (= -value), to add to the body yaw-rate command. */
int32_t robust_pi_heading_update(robust_pi_heading_state *state, int32_t yaw_meas_q16, int32_t setpoint_q16);
"""


FIXED_HELPERS = """static int64_t rpi_clamp(int64_t x, int64_t limit)
{
    if (x > limit) {
        return limit;
    }
    if (x < -limit) {
        return -limit;
    }
    return x;
}

/* round(x / 2^16), halves away from zero; shifts act on non-negative values only. */
static int64_t rpi_round_q16(int64_t x)
{
    if (x >= 0) {
        return (x + (INT64_C(1) << 15)) >> 16;
    }
    return -((-x + (INT64_C(1) << 15)) >> 16);
}
""" + "\n" + FIXED_WRAP

#: The state's reset, shared by the fixed-gain and the scheduled Q16.16 controllers.
FIXED_INIT = """void robust_pi_heading_init(robust_pi_heading_state *state)
{
    state->value = 0;
    state->e_prev = 0;
    state->started = 0;
}
"""

FIXED_SOURCE_BODY = FIXED_HELPERS + "\n" + FIXED_INIT + """
int32_t robust_pi_heading_update(robust_pi_heading_state *state, int32_t yaw_meas_q16, int32_t setpoint_q16)
{
    int32_t e = rpi_wrap_q16(yaw_meas_q16, setpoint_q16);
    int32_t de = state->started ? e - state->e_prev : 0;
    int64_t acc = (int64_t)ROBUST_PI_HEADING_KP_Q * de + (int64_t)ROBUST_PI_HEADING_KI_T_Q * e;
    int64_t v = rpi_clamp((int64_t)state->value + rpi_round_q16(acc), ROBUST_PI_HEADING_LIMIT_Q);
    state->value = (int32_t)v;
    state->e_prev = e;
    state->started = 1;
    return (int32_t)(-v);
}
"""
