r"""C of the gain-scheduled heading PI (``robust_pi.model.heading_law.scheduled_step``), float and Q16.16.

Per update: e_k = wrap(yaw − setpoint), Δe_k = e_k − e_{k−1} (0 on the first call); the gains are
bilinear in the node table at (|e_k|, |Δe_k|), clamped to the border outside the grid; then the
incremental PI value_k = clamp(value_{k−1} + Kp Δe_k + KiT e_k, ±LIMIT), correction −value_k. The
node table holds Kp (1/s) and the per-sample KiT = Ki T_c. An axis with one breakpoint is constant.

Float (u = 2^-24, first order in u). With S_e, S_de the largest slopes of the exact table along
|e_y| and |Δe_y| (|ΔK| / breakpoint spacing), D_e, D_de its largest neighbour differences, K_max its
largest entry, b_max, c_max the largest breakpoints and δe, δde the errors of the float e, Δe:

    |K_float − K_exact| <= S_e (u b_max + δe) + S_de (u c_max + δde) + u K_max + err_2,
    err_1 = 5 u D_de + u K_max,  err_2 = err_1 + 5 u (D_e + 2 err_1) + u K_max

(breakpoints rounded to float move the knots by <= u b: the interpolant is Lipschitz with S in each
axis; the weight s = fl(fl(x − b_i) / fl(b_{i+1} − b_i)) is within 3 u of exact, the difference
and the product add 2 u of |ΔK|, the sum u of |k|).

Q16.16 (h = 2^-17, int64 intermediates). Weights t = floor((x − b_i) R_i / 2^16) with the stored
reciprocal R_i = round(2^32 / w_i) of the quantised spacing w_i (LSB) are within
ε_i = 2^-16 + w_i / 2^33 of (x − b_i)/w_i (no division at run time); each interpolation
a + round(t (b − a) / 2^16) rounds once (h). With D^q the neighbour differences of the quantised table:

    |K_q − K_exact| <= σ_e + σ_de + h + err_2,
    err_1 = ε_de D^q_de + h,  err_2 = err_1 + ε_e (D^q_e + 2 err_1) + h,
    σ = max_i slope_i max(|b_i − b^q_i|, |b_{i+1} − b^q_{i+1}|)  per axis (<= h S)

(quantising the knots moves them by the stated amounts: on interval i the interpolant is evaluated
at a point moved by at most the larger knot error of its ends, and its slope there is slope_i =
max over the other axis of |ΔK| / w_i; node gains are within h, a convex combination keeps that). Both
bounds enter the value error of one update as δKp |Δe_k| + δKiT |e_k| on top of the fixed-gain
terms (``c_float``, ``c_fixed``); errors of successive updates add (the clamp is 1-Lipschitz).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robust_pi.errors import BadInputError
from robust_pi.export.c_fixed import FIXED_HELPERS, FIXED_INIT, FRAC_BITS, ONE, WRAP_DEFINES as FIXED_WRAP_DEFINES, quantise
from robust_pi.export.c_float import FLOAT_INIT, FLOAT_WRAP, UNIT_ROUNDOFF, c_float_literal, float32, wrap_defines
from robust_pi.export.c_inputs import ExportSpec
from robust_pi.export.schedule import ScheduleTable

HALF_LSB = 2.0 ** -17


@dataclass(frozen=True, kw_only=True)
class TableStats:
    """S_e, S_de (largest slopes), D_e, D_de (largest neighbour differences), K_max of a node table."""

    s_e: float
    s_de: float
    d_e: float
    d_de: float
    k_max: float


def table_stats(table: np.ndarray, e_bp: np.ndarray, de_bp: np.ndarray) -> TableStats:
    de_rows = np.abs(np.diff(table, axis=0)) if table.shape[0] > 1 else np.zeros((1, 1))
    de_cols = np.abs(np.diff(table, axis=1)) if table.shape[1] > 1 else np.zeros((1, 1))
    s_e = float(np.max(de_rows / np.diff(e_bp)[:, None])) if table.shape[0] > 1 else 0.0
    s_de = float(np.max(de_cols / np.diff(de_bp)[None, :])) if table.shape[1] > 1 else 0.0
    return TableStats(s_e=s_e, s_de=s_de, d_e=float(np.max(de_rows)), d_de=float(np.max(de_cols)),
                      k_max=float(np.max(np.abs(table))))


def float_gain_error(stats: TableStats, *, b_max: float, c_max: float, de: float, dde: float) -> float:
    """Bound on |K_float − K_exact| (module docstring) for input errors de = δe, dde = δΔe."""
    u = UNIT_ROUNDOFF
    err1 = 5 * u * stats.d_de + u * stats.k_max
    err2 = err1 + 5 * u * (stats.d_e + 2 * err1) + u * stats.k_max
    return stats.s_e * (u * b_max + de) + stats.s_de * (u * c_max + dde) + u * stats.k_max + err2


def weight_error(widths_q) -> float:
    """ε of the Q16.16 weights of one axis (0 for a single breakpoint)."""
    return 2.0 ** -16 + max(widths_q) / 2.0 ** 33 if len(widths_q) else 0.0


def knot_shift(table: np.ndarray, bp: np.ndarray, bp_q: np.ndarray, axis: int) -> float:
    """σ of one axis (module docstring): the interpolant's change when its knots move from bp to bp_q."""
    if bp.size == 1:
        return 0.0
    slopes = np.max(np.abs(np.diff(table, axis=axis)), axis=1 - axis) / np.diff(bp)
    moved = np.abs(bp - bp_q)
    return float(np.max(slopes * np.maximum(moved[:-1], moved[1:])))


def fixed_gain_error(quantised: TableStats, *, sigma: float, eps_e: float, eps_de: float) -> float:
    """Bound on |K_q − K_exact| (module docstring); ``quantised`` holds D^q (in real units), sigma = σ_e + σ_de."""
    h = HALF_LSB
    err1 = eps_de * quantised.d_de + h
    err2 = err1 + eps_e * (quantised.d_e + 2 * err1) + h
    return sigma + h + err2


# ---------------------------------------------------------------- constants


def _float_axis(points: np.ndarray, spec: ExportSpec, key: str) -> list[float]:
    values = [float32(x) for x in points]
    for i in range(1, len(values)):
        if not values[i] > values[i - 1]:
            raise BadInputError("breakpoints merge when rounded to float", source=spec.gains_source, key=f"{key}[{i}]")
    return values


def _float_grid(grid: np.ndarray, spec: ExportSpec, key: str) -> list[list[float]]:
    out = []
    for i, row in enumerate(grid):
        out.append([])
        for j, x in enumerate(row):
            r = float32(x)
            if not np.isfinite(r) or (x != 0 and r == 0):
                raise BadInputError(f"{x!r} does not fit a single-precision float", source=spec.gains_source,
                                    key=f"{key}[{i}][{j}]")
            out[-1].append(r)
    return out


@dataclass(frozen=True, kw_only=True)
class FloatTable:
    e_bp: list[float]
    de_bp: list[float]
    kp: list[list[float]]
    ki_t: list[list[float]]
    limit: float
    tc: float


def float_table(spec: ExportSpec) -> FloatTable:
    t = spec.schedule
    return FloatTable(e_bp=_float_axis(t.e_breakpoints, spec, "axes.e_y"),
                      de_bp=_float_axis(t.de_breakpoints, spec, "axes.de_y"),
                      kp=_float_grid(t.kp, spec, "kp"), ki_t=_float_grid(t.ki * spec.control_period, spec, "ki"),
                      limit=float32(spec.heading_limit), tc=float32(spec.control_period))


@dataclass(frozen=True, kw_only=True)
class FixedTable:
    e_bp: list[int]
    de_bp: list[int]
    e_inv: list[int]       #: round(2^32 / w_i) per e_y interval
    de_inv: list[int]
    kp: list[list[int]]
    ki_t: list[list[int]]
    limit: int
    errors: dict[str, float]   #: |exact - Q/2^16| of the largest node error per table, for the comment


def _fixed_axis(points: np.ndarray, spec: ExportSpec, key: str) -> tuple[list[int], list[int]]:
    q = [quantise(float(x), source=spec.gains_source, key=f"{key}[{i}]").q for i, x in enumerate(points)]
    for i in range(1, len(q)):
        if not q[i] > q[i - 1]:
            raise BadInputError("breakpoints merge in Q16.16 (spacing below 2^-16 rad)", source=spec.gains_source,
                                key=f"{key}[{i}]")
    inv = [((1 << 33) // (b - a) + 1) // 2 for a, b in zip(q, q[1:])]   # round(2^32 / w), w >= 1
    return q, inv


def _fixed_grid(grid: np.ndarray, spec: ExportSpec, key: str) -> list[list[int]]:
    return [[quantise(float(x), source=spec.gains_source, key=f"{key}[{i}][{j}]").q for j, x in enumerate(row)]
            for i, row in enumerate(grid)]


def fixed_table(spec: ExportSpec) -> FixedTable:
    t = spec.schedule
    e_bp, e_inv = _fixed_axis(t.e_breakpoints, spec, "axes.e_y")
    de_bp, de_inv = _fixed_axis(t.de_breakpoints, spec, "axes.de_y")
    kp, ki_t = _fixed_grid(t.kp, spec, "kp"), _fixed_grid(t.ki * spec.control_period, spec, "ki")
    limit = quantise(spec.heading_limit, source=spec.scenario_source, key="firmware.heading_limit").q
    errors = {"kp": float(np.max(np.abs(np.array(kp) / ONE - t.kp))),
              "ki_t": float(np.max(np.abs(np.array(ki_t) / ONE - t.ki * spec.control_period)))}
    return FixedTable(e_bp=e_bp, de_bp=de_bp, e_inv=e_inv, de_inv=de_inv, kp=kp, ki_t=ki_t, limit=limit, errors=errors)


def gain_error_bounds(spec: ExportSpec, *, fixed_point: bool, de: float = 0.0, dde: float = 0.0) -> dict[str, float]:
    """The stated bounds on the interpolated Kp and KiT (module docstring), per table."""
    t = spec.schedule
    exact = {"kp": t.kp, "ki_t": t.ki * spec.control_period}
    out = {}
    if fixed_point:
        q = fixed_table(spec)
        eps_e = weight_error([b - a for a, b in zip(q.e_bp, q.e_bp[1:])])
        eps_de = weight_error([b - a for a, b in zip(q.de_bp, q.de_bp[1:])])
        e_q, de_q = np.array(q.e_bp) / ONE, np.array(q.de_bp) / ONE
        for name, grid_q in (("kp", q.kp), ("ki_t", q.ki_t)):
            sigma = (knot_shift(exact[name], t.e_breakpoints, e_q, 0)
                     + knot_shift(exact[name], t.de_breakpoints, de_q, 1))
            out[name] = fixed_gain_error(table_stats(np.array(grid_q) / ONE, e_q, de_q), sigma=sigma,
                                         eps_e=eps_e, eps_de=eps_de)
    else:
        for name, grid in exact.items():
            out[name] = float_gain_error(table_stats(grid, t.e_breakpoints, t.de_breakpoints),
                                         b_max=float(t.e_breakpoints[-1]), c_max=float(t.de_breakpoints[-1]),
                                         de=de, dde=dde)
    return out


# ---------------------------------------------------------------- C text


def _array(ctype: str, name: str, values, fmt, comment: str) -> str:
    if values and isinstance(values[0], list):
        body = ",\n    ".join("{" + ", ".join(fmt(x) for x in row) + "}" for row in values)
        return f"/* {comment} */\nstatic const {ctype} {name}[{len(values)}][{len(values[0])}] = {{\n    {body}\n}};\n"
    return f"/* {comment} */\nstatic const {ctype} {name}[{len(values)}] = {{{', '.join(fmt(x) for x in values)}}};\n"


def _shape_defines(t: ScheduleTable) -> str:
    m, n = t.shape
    return (f"#define ROBUST_PI_HEADING_N_E {m}    /* breakpoints of |e_y| (rad) */\n"
            f"#define ROBUST_PI_HEADING_N_DE {n}   /* breakpoints of |delta e_y| (rad per control period) */\n")


def _state(ctype: str, unit_note: str) -> str:
    return f"""
/* Controller state; robust_pi_heading_init zeroes it (started = 0: the first update takes e_prev = e). */
typedef struct {{
    {ctype} value;   /* accumulated output before the sign flip, rad/s{unit_note} */
    {ctype} e_prev;  /* previous wrapped heading error, rad{unit_note} */
    {"int32_t" if ctype == "int32_t" else "int"} started;
}} robust_pi_heading_state;

void robust_pi_heading_init(robust_pi_heading_state *state);
"""


def schedule_float_header_body(spec: ExportSpec) -> str:
    f = float_table(spec)
    b = gain_error_bounds(spec, fixed_point=False)
    return (_shape_defines(spec.schedule)
            + f"#define ROBUST_PI_HEADING_LIMIT {c_float_literal(f.limit)}   /* clamp of value: {spec.heading_limit!r} rad/s */\n"
            + f"#define ROBUST_PI_HEADING_TC {c_float_literal(f.tc)}   /* control period Tc = {spec.control_period!r} s */\n"
            + wrap_defines()
            + f"/* Interpolated gains versus the exact table on exact inputs: |Kp| error <= {b['kp']:.3e} 1/s,\n"
            + f" * |Ki*Tc| error <= {b['ki_t']:.3e} (plus S_e de + S_de dde for input errors; robust_pi.export.c_schedule). */\n"
            + _state("float", "")
            + """
/* One update at the control period: e = wrap(yaw_meas_rad - setpoint_rad) in (-PI, PI] (rad); gains
 * interpolated at (|e|, |e - e_prev|); returns the yaw-rate correction (rad/s) = -value. */
float robust_pi_heading_update(robust_pi_heading_state *state, float yaw_meas_rad, float setpoint_rad);
""")


def _bilinear_c(m: int, n: int, lerp) -> str:
    """Body computing k from table T at (i, t, j, s), specialised to the table shape."""
    row = (lambda r: lerp(f"T[{r}][j]", f"T[{r}][j + 1]", "s")) if n > 1 else (lambda r: f"T[{r}][0]")
    if m == 1:
        return f"    return {row('0')};\n"
    return f"    k0 = {row('i')};\n    k1 = {row('i + 1')};\n    return {lerp('k0', 'k1', 't')};\n"


def schedule_float_source_body(spec: ExportSpec) -> str:
    f = float_table(spec)
    m, n = spec.schedule.shape
    lit = c_float_literal
    parts = [FLOAT_WRAP, "\n"]
    if m > 1:
        parts.append(_array("float", "rpi_e_bp", f.e_bp, lit, "|e_y| breakpoints, rad"))
    if n > 1:
        parts.append(_array("float", "rpi_de_bp", f.de_bp, lit, "|delta e_y| breakpoints, rad per control period"))
    parts.append(_array("float", "rpi_kp", f.kp, lit, "Kp at the nodes, 1/s (rows: e_y, columns: delta e_y)"))
    parts.append(_array("float", "rpi_ki_t", f.ki_t, lit, "Ki*Tc at the nodes, per sample"))
    parts.append("""
/* (i, t): x = (1 - t) bp[i] + t bp[i+1], clamped to the grid. */
static void rpi_axis(float x, const float *bp, int n, int *i, float *t)
{
    int k = 0;
    if (x <= bp[0]) {
        *i = 0;
        *t = 0.0f;
        return;
    }
    if (x >= bp[n - 1]) {
        *i = n - 2;
        *t = 1.0f;
        return;
    }
    while (x >= bp[k + 1]) {
        k++;
    }
    *i = k;
    *t = (x - bp[k]) / (bp[k + 1] - bp[k]);
}
""" if m > 1 or n > 1 else "")
    lerp = lambda a, b, w: f"{a} + {w} * ({b} - {a})"   # noqa: E731
    decl = "    float k0, k1;\n" if m > 1 else ""
    unused = "".join(f"    (void){v};\n" for v, used in (("i", m > 1), ("t", m > 1), ("j", n > 1), ("s", n > 1))
                     if not used)
    parts.append(f"""
/* Bilinear in the node table, exact at the nodes (t or s = 0). */
static float rpi_bilinear(const float T[][{n}], int i, float t, int j, float s)
{{
{decl}{unused}{_bilinear_c(m, n, lerp)}}}

{FLOAT_INIT}
float robust_pi_heading_update(robust_pi_heading_state *state, float yaw_meas_rad, float setpoint_rad)
{{
    float e = rpi_wrap(yaw_meas_rad - setpoint_rad);
    float de = state->started ? e - state->e_prev : 0.0f;
    int i = 0, j = 0;
    float t = 0.0f, s = 0.0f;
    float kp, ki_t, v;
{"    rpi_axis(e < 0.0f ? -e : e, rpi_e_bp, ROBUST_PI_HEADING_N_E, &i, &t);" + chr(10) if m > 1 else ""}\
{"    rpi_axis(de < 0.0f ? -de : de, rpi_de_bp, ROBUST_PI_HEADING_N_DE, &j, &s);" + chr(10) if n > 1 else ""}\
    kp = rpi_bilinear(rpi_kp, i, t, j, s);
    ki_t = rpi_bilinear(rpi_ki_t, i, t, j, s);
    v = state->value + kp * de + ki_t * e;
    if (v > ROBUST_PI_HEADING_LIMIT) {{
        v = ROBUST_PI_HEADING_LIMIT;
    }} else if (v < -ROBUST_PI_HEADING_LIMIT) {{
        v = -ROBUST_PI_HEADING_LIMIT;
    }}
    state->value = v;
    state->e_prev = e;
    state->started = 1;
    return -v;
}}
""")
    return "".join(parts)


def schedule_fixed_header_body(spec: ExportSpec) -> str:
    q = fixed_table(spec)
    b = gain_error_bounds(spec, fixed_point=True)
    return (f"#define ROBUST_PI_HEADING_FRAC_BITS {FRAC_BITS}   /* every constant and signal is Q16.16: x = X / 65536 */\n"
            + _shape_defines(spec.schedule)
            + f"#define ROBUST_PI_HEADING_LIMIT_Q INT32_C({q.limit})   /* clamp {spec.heading_limit!r} rad/s */\n"
            + f"#define ROBUST_PI_HEADING_ONE_Q INT32_C({ONE})\n"
            + FIXED_WRAP_DEFINES
            + f"/* Node quantisation: max |exact - Q/2^16| = {q.errors['kp']:.3e} (Kp), {q.errors['ki_t']:.3e} (Ki*Tc), <= 2^-17.\n"
            + f" * Interpolated gains versus the exact table on the same inputs: |Kp| error <= {b['kp']:.3e} 1/s,\n"
            + f" * |Ki*Tc| error <= {b['ki_t']:.3e} (robust_pi.export.c_schedule). */\n"
            + _state("int32_t", ", Q16.16")
            + """
/* One update at the control period. Inputs: measured yaw and set heading, rad, Q16.16 (any int32;
 * the error is wrapped to (-pi, pi]). Returns the yaw-rate correction, rad/s, Q16.16 (= -value). */
int32_t robust_pi_heading_update(robust_pi_heading_state *state, int32_t yaw_meas_q16, int32_t setpoint_q16);
""")


def schedule_fixed_source_body(spec: ExportSpec) -> str:
    q = fixed_table(spec)
    m, n = spec.schedule.shape
    i32 = lambda x: f"INT32_C({x})"   # noqa: E731
    i64 = lambda x: f"INT64_C({x})"   # noqa: E731
    parts = [FIXED_HELPERS, "\n"]
    if m > 1:
        parts.append(_array("int32_t", "rpi_e_bp", q.e_bp, i32, "|e_y| breakpoints, rad, Q16.16"))
        parts.append(_array("int64_t", "rpi_e_inv", q.e_inv, i64, "round(2^32 / spacing) per |e_y| interval"))
    if n > 1:
        parts.append(_array("int32_t", "rpi_de_bp", q.de_bp, i32, "|delta e_y| breakpoints, rad per period, Q16.16"))
        parts.append(_array("int64_t", "rpi_de_inv", q.de_inv, i64, "round(2^32 / spacing) per |delta e_y| interval"))
    parts.append(_array("int32_t", "rpi_kp", q.kp, i32, "Kp at the nodes, 1/s, Q16.16 (rows: e_y, columns: delta e_y)"))
    parts.append(_array("int32_t", "rpi_ki_t", q.ki_t, i32, "Ki*Tc at the nodes, per sample, Q16.16"))
    parts.append("""
/* (i, t): weight t in Q16.16, t = floor((x - bp[i]) inv[i] / 2^16) <= 2^16, clamped to the grid. */
static void rpi_axis_q(int32_t x, const int32_t *bp, const int64_t *inv, int n, int *i, int32_t *t)
{
    int k = 0;
    int64_t w;
    if (x <= bp[0]) {
        *i = 0;
        *t = 0;
        return;
    }
    if (x >= bp[n - 1]) {
        *i = n - 2;
        *t = ROBUST_PI_HEADING_ONE_Q;
        return;
    }
    while (x >= bp[k + 1]) {
        k++;
    }
    w = ((int64_t)(x - bp[k]) * inv[k]) >> 16;
    *i = k;
    *t = (int32_t)(w > ROBUST_PI_HEADING_ONE_Q ? ROBUST_PI_HEADING_ONE_Q : w);
}
""" if m > 1 or n > 1 else "")
    parts.append("""
/* a + round(t (b - a) / 2^16): between a and b for 0 <= t <= 2^16. */
static int32_t rpi_lerp_q(int32_t a, int32_t b, int32_t t)
{
    return (int32_t)((int64_t)a + rpi_round_q16((int64_t)t * ((int64_t)b - (int64_t)a)));
}
""" if m > 1 or n > 1 else "")
    lerp = lambda a, b, w: f"rpi_lerp_q({a}, {b}, {w})"   # noqa: E731
    decl = "    int32_t k0, k1;\n" if m > 1 else ""
    unused = "".join(f"    (void){v};\n" for v, used in (("i", m > 1), ("t", m > 1), ("j", n > 1), ("s", n > 1))
                     if not used)
    parts.append(f"""
/* Bilinear in the node table, exact at the nodes. */
static int32_t rpi_bilinear_q(const int32_t T[][{n}], int i, int32_t t, int j, int32_t s)
{{
{decl}{unused}{_bilinear_c(m, n, lerp)}}}

{FIXED_INIT}
int32_t robust_pi_heading_update(robust_pi_heading_state *state, int32_t yaw_meas_q16, int32_t setpoint_q16)
{{
    int32_t e = rpi_wrap_q16(yaw_meas_q16, setpoint_q16);
    int32_t de = state->started ? e - state->e_prev : 0;
    int i = 0, j = 0;
    int32_t t = 0, s = 0, kp, ki_t;
    int64_t acc, v;
{"    rpi_axis_q(e < 0 ? -e : e, rpi_e_bp, rpi_e_inv, ROBUST_PI_HEADING_N_E, &i, &t);" + chr(10) if m > 1 else ""}\
{"    rpi_axis_q(de < 0 ? -de : de, rpi_de_bp, rpi_de_inv, ROBUST_PI_HEADING_N_DE, &j, &s);" + chr(10) if n > 1 else ""}\
    kp = rpi_bilinear_q(rpi_kp, i, t, j, s);
    ki_t = rpi_bilinear_q(rpi_ki_t, i, t, j, s);
    acc = (int64_t)kp * de + (int64_t)ki_t * e;
    v = rpi_clamp((int64_t)state->value + rpi_round_q16(acc), ROBUST_PI_HEADING_LIMIT_Q);
    state->value = (int32_t)v;
    state->e_prev = e;
    state->started = 1;
    return (int32_t)(-v);
}}
""")
    return "".join(parts)
