"""Scenario -> the engine's flat inputs (``robust_pi.model.params``).

The scenario speaks in the file's vocabulary (key paths, SI values, wheel names); the engine
takes ``PlantParams``, ``FirmwareParams``, ``SensorParams``, ``FloorMap`` and ``ManoeuvreSpec``.
Parameter values come from a ``ParameterDraw`` (nominal or Monte Carlo, batched (n,) arrays).
The warp is stored in the file as a fraction of the static wheel load m g / 4 and handed to the
engine in newtons: W = warp * m * g / 4 (docs/math.md §normal-loads). The yaw latency (samples, drawn
like every ranged parameter, may be fractional) and the gyro's low-pass bandwidth (absent: none,
an infinite bandwidth) go to ``SensorParams``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from robust_pi.model.params import (FirmwareParams, FloorMap, FloorPatch, ManoeuvreSpec, MotorWeakness,
                                    PlantParams, Profile, SensorParams, WheelUnload)
from robust_pi.scenario.manoeuvres import Curve, Manoeuvre
from robust_pi.scenario.sampling import ParameterDraw, nominal_draw

G = 9.81
_PLANT = {"robot.mass": "mass", "robot.inertia": "inertia", "robot.wheel_radius": "r", "robot.half_track": "a",
          "robot.half_wheelbase": "b", "robot.com_height": "h", "robot.com_offset_x": "cx",
          "robot.com_offset_y": "cy", "robot.wheel_inertia": "jw", "motor.gear_ratio": "gear",
          "motor.back_emf": "ke", "motor.resistance": "resistance", "motor.efficiency": "eta",
          "motor.coulomb_torque": "tau_c", "motor.viscous_friction": "b_v", "motor.battery_voltage": "v_bat",
          "floor.mu": "mu_nominal", "floor.rolling_resistance": "mu_rr", "floor.slip_velocity": "v_s"}
_SENSORS = {"sensors.gyro_noise_density": "gyro_noise_density", "sensors.gyro_bias": "gyro_bias",
            "sensors.gyro_scale_error": "gyro_scale_error", "sensors.yaw_latency": "yaw_latency_samples"}


@dataclass(frozen=True, kw_only=True)
class EngineInputs:
    """Everything ``robust_pi.model.experiments.simulate`` needs besides the manoeuvre."""

    plant: PlantParams
    firmware: FirmwareParams
    sensors: SensorParams
    floor: FloorMap
    batch: int


def engine_inputs(scenario, *, kp: float, ki: float, heading_enabled: bool = True,
                  draw: ParameterDraw | None = None) -> EngineInputs:
    """The engine's inputs for heading gains (kp in 1/s, ki in 1/s^2) and a parameter draw."""
    draw = draw or nominal_draw(scenario)
    v = draw.values
    plant = PlantParams(**{field: _col(v[path]) for path, field in _PLANT.items()},
                        warp=_col(v["robot.warp"] * v["robot.mass"] * G / 4.0), g=G,
                        pwm_levels=int(scenario.firmware.pwm_levels.value),
                        cpr=int(scenario.sensors.encoder_cpr.value))
    bandwidth = scenario.sensors.gyro_bandwidth
    sensors = SensorParams(**{field: _col(v[path]) for path, field in _SENSORS.items()},
                           gyro_bandwidth=math.inf if bandwidth is None else bandwidth.value)
    fw = scenario.firmware
    firmware = FirmwareParams(t_c=fw.control_period.value, kp_w=fw.speed_kp.value, ki_w=fw.speed_ki.value,
                              pwm_clamp=int(fw.pwm_limit.value), heading_kp=float(kp), heading_ki=float(ki),
                              heading_clamp=fw.heading_limit.value, heading_enabled=heading_enabled)
    return EngineInputs(plant=plant, firmware=firmware, sensors=sensors, floor=FloorMap(), batch=draw.n)


def manoeuvre_spec(manoeuvre: Manoeuvre) -> ManoeuvreSpec:
    """The engine's ManoeuvreSpec of a scenario manoeuvre (multi-wheel events split per wheel)."""
    return ManoeuvreSpec(
        name=manoeuvre.name, duration=manoeuvre.duration, vx=_profile(manoeuvre.vx), vy=_profile(manoeuvre.vy),
        heading=_profile(manoeuvre.heading), gyro_bias=manoeuvre.gyro_bias,
        unloads=tuple(WheelUnload(wheel=w, factor=u.factor, t0=u.t[0], t1=u.t[1])
                      for u in manoeuvre.unloads for w in u.wheels),
        weak_motors=tuple(MotorWeakness(wheel=m.wheel, factor=m.duty_factor) for m in manoeuvre.weak_motors),
        patches=tuple(FloorPatch(x0=p.x[0], x1=p.x[1], y0=p.y[0], y1=p.y[1], mu=p.mu, wheels=p.wheels)
                      for p in manoeuvre.patches))


def _profile(curve: Curve) -> Profile:
    return Profile(times=curve.t, values=curve.value)


def _col(column: np.ndarray) -> float | np.ndarray:
    """A one-run draw becomes a float (the engine's scalar case); otherwise the (n,) array."""
    column = np.asarray(column, dtype=float)
    return float(column[0]) if column.size == 1 else column
