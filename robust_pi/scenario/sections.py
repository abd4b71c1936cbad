"""The physical sections of a scenario: robot, motor, floor, sensors, firmware.

Each section is a frozen dataclass whose fields are ``Quantity`` (uncertain parameter with a
range), ``Setting`` (exact design value) or ``str`` (a descriptive name, e.g. the MCU). The
tables below are the single source of truth for each key's SI unit and physical limits; the
symbols are those of docs/math.md §slip-model and docs/scenarios.md §parameters.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

from robust_pi.io.fields import Where, keys, string, table
from robust_pi.scenario.fields import Limits, Quantity, Setting, exact_quantity, quantity, setting

POS = math.inf


#: The model's class: Mecanum platforms from kit robots to carts (the slip plant's rigid-body and
#: roller-friction model makes no claim beyond); a mass or inertia past these is a typing error.
MAX_MASS, MAX_INERTIA = 1000.0, 1000.0
#: Heading-loop periods an MCU interrupt can run (10 kHz down to 1 Hz): beyond them the simulation's
#: step count (duration / period) is unbounded or the loop is not a feedback loop at all.
MIN_PERIOD, MAX_PERIOD = 1e-4, 1.0
#: Yaw latencies, control periods: a heading loop whose yaw is more than 100 periods old is not
#: the class of loop this tool tunes (a typing error, e.g. milliseconds written as samples).
MAX_LATENCY = 100.0
#: Keys a section may leave out (their dataclass default applies).
OPTIONAL = {"gyro_bandwidth"}
#: Quantities that also accept the exact form ``{value, unit}`` (read as the range [value, value]).
EXACT_ALLOWED = {"yaw_latency"}


def _pos(unit: str, hi: float = POS) -> Limits:
    return Limits(unit=unit, lo=0.0, lo_open=True, hi=hi)


def _nonneg(unit: str, hi: float = POS) -> Limits:
    return Limits(unit=unit, lo=0.0, hi=hi)


def _free(unit: str) -> Limits:
    return Limits(unit=unit)


@dataclass(frozen=True, kw_only=True)
class Robot:
    """Body and wheel geometry: m, I_z, r, a (half-track), b (half-wheelbase), h, c_x, c_y, W, J_w."""

    mass: Quantity
    inertia: Quantity
    wheel_radius: Quantity
    half_track: Quantity
    half_wheelbase: Quantity
    com_height: Quantity
    com_offset_x: Quantity
    com_offset_y: Quantity
    warp: Quantity
    wheel_inertia: Quantity


@dataclass(frozen=True, kw_only=True)
class Motor:
    """DC gear motor and driver: G, K_e (wheel side), R, eta, tau_c, b_v, V_bat."""

    model: str
    gear_ratio: Quantity
    back_emf: Quantity
    resistance: Quantity
    efficiency: Quantity
    coulomb_torque: Quantity
    viscous_friction: Quantity
    battery_voltage: Quantity


@dataclass(frozen=True, kw_only=True)
class Floor:
    """Roller-axis friction mu, free-direction rolling resistance mu_rr, regularisation speed v_s."""

    mu: Quantity
    rolling_resistance: Quantity
    slip_velocity: Quantity


@dataclass(frozen=True, kw_only=True)
class Sensors:
    """Wheel encoders and the MPU6050-class gyro (yaw = integral of the gyro rate).

    ``yaw_latency`` (samples, may be fractional) is an uncertain parameter; the legacy exact form
    ``{value, unit}`` reads as the range [value, value]. ``gyro_bandwidth`` (Hz) is the gyro's
    digital low-pass filter (MPU6050 DLPF_CFG, docs/scenarios.md §dlpf); None (key absent): no
    filter modelled.
    """

    gyro_model: str
    encoder_cpr: Setting
    gyro_noise_density: Quantity
    gyro_bias: Quantity
    gyro_scale_error: Quantity
    yaw_latency: Quantity
    gyro_bandwidth: Setting | None = None


@dataclass(frozen=True, kw_only=True)
class Firmware:
    """STM32F103-class firmware: PWM timer, control period, speed PI, clamps."""

    mcu: str
    pwm_levels: Setting
    pwm_frequency: Setting
    pwm_limit: Setting
    control_period: Setting
    speed_kp: Setting
    speed_ki: Setting
    heading_limit: Setting


#: per section: key -> Limits for quantities; settings marked (Limits, whole-number?)
QUANTITIES: dict[type, dict[str, Limits]] = {
    Robot: {
        "mass": _pos("kg", MAX_MASS), "inertia": _pos("kg*m^2", MAX_INERTIA), "wheel_radius": _pos("m", 1.0),
        "half_track": _pos("m", 5.0), "half_wheelbase": _pos("m", 5.0), "com_height": _nonneg("m", 5.0),
        "com_offset_x": _free("m"), "com_offset_y": _free("m"),
        "warp": Limits(unit="mg/4", lo=-4.0, hi=4.0), "wheel_inertia": _pos("kg*m^2"),
    },
    Motor: {
        "gear_ratio": _pos("1"), "back_emf": _pos("V*s/rad"), "resistance": _pos("ohm"),
        "efficiency": _pos("1", 1.0), "coulomb_torque": _nonneg("N*m"),
        "viscous_friction": _nonneg("N*m*s/rad"), "battery_voltage": _pos("V"),
    },
    Floor: {"mu": _nonneg("1", 2.0), "rolling_resistance": _nonneg("1", 2.0), "slip_velocity": _pos("m/s")},
    Sensors: {
        "gyro_noise_density": _nonneg("rad/s/sqrt(Hz)"), "gyro_bias": _free("rad/s"),
        "gyro_scale_error": Limits(unit="1", lo=-1.0, hi=1.0, lo_open=True, hi_open=True),
        "yaw_latency": Limits(unit="samples", lo=0.0, hi=MAX_LATENCY),
    },
    Firmware: {},
}

SETTINGS: dict[type, dict[str, tuple[Limits, bool]]] = {
    Robot: {},
    Motor: {},
    Floor: {},
    Sensors: {"encoder_cpr": (_pos("counts/rev"), True), "gyro_bandwidth": (_pos("Hz"), False)},
    Firmware: {
        "pwm_levels": (_pos("counts"), True), "pwm_frequency": (_pos("Hz"), False),
        "pwm_limit": (_pos("counts"), True), "control_period": (Limits(unit="s", lo=MIN_PERIOD, hi=MAX_PERIOD), False),
        "speed_kp": (_nonneg("counts/(rad/s)"), False), "speed_ki": (_nonneg("counts/rad"), False),
        "heading_limit": (_pos("rad/s"), False),
    },
}


def read_section(cls: type, value: Any, where: Where) -> Any:
    """Read one section table into ``cls``; every field but the OPTIONAL ones is required, no other
    key is allowed."""
    spec = table(value, where)
    names = [f.name for f in fields(cls)]
    keys(spec, names, [n for n in names if n not in OPTIONAL], where)
    quantities, settings = QUANTITIES[cls], SETTINGS[cls]
    values = {}
    for name in names:
        if name not in spec:
            continue
        if name in EXACT_ALLOWED and isinstance(spec[name], dict) and "value" in spec[name]:
            values[name] = exact_quantity(spec[name], where.at(name), quantities[name])
        elif name in quantities:
            values[name] = quantity(spec[name], where.at(name), quantities[name])
        elif name in settings:
            limits, whole = settings[name]
            values[name] = setting(spec[name], where.at(name), limits, whole=whole)
        else:
            values[name] = string(spec[name], where.at(name))
    return cls(**values)


def check_robot(robot: Robot, where: Where) -> None:
    """The centre of mass must lie inside the wheel rectangle, |c_x| < b and |c_y| < a, for every
    value in the ranges (otherwise the static load of a wheel, (mg/4)(1 +- c_x/b +- c_y/a), is
    negative: the robot tips over; docs/math.md §normal-loads)."""
    for offset, half, name in ((robot.com_offset_x, robot.half_wheelbase, "half_wheelbase"),
                               (robot.com_offset_y, robot.half_track, "half_track")):
        reach = max(abs(offset.lo), abs(offset.hi))
        if reach >= half.lo:
            key = "com_offset_x" if offset is robot.com_offset_x else "com_offset_y"
            raise where.at(key).at("range").error(
                f"physically impossible: |offset| up to {reach:g} m reaches robot.{name} >= {half.lo:g} m "
                "(centre of mass outside the wheels)")


def check_firmware(firmware: Firmware, where: Where) -> None:
    """Cross-key limits of the firmware: the PWM clamp cannot exceed the timer's range."""
    if firmware.pwm_limit.value > firmware.pwm_levels.value:
        raise where.at("pwm_limit").at("value").error(
            f"PWM clamp {firmware.pwm_limit.value:g} exceeds the timer's {firmware.pwm_levels.value:g} levels")
