"""Is every wheel speed loop the scenario allows stable? A check on the scenario's ranges.

The heading loop the tool tunes sits on four wheel speed loops (the firmware's incremental PI on
the encoder speed, model/firmware.py). If one of them is unstable for some plant inside the
scenario's ranges, no heading gains can help, and identification would fit garbage. The linear
speed loop of ``robust_pi.model.wheel_loop`` is evaluated in two conditions:

* *on the floor* (the condition identification and the certificate assume): the wheel rolls
  without slip and carries a quarter of the robot's mass in translation, so the inertia it drives
  is J = J_w + m r^2/4 (rigid-body reflection of the translational mass through the wheel radius;
  the yaw mode reflects less, I r^2/(4 (a + b)^2), and is left out: the translational value is the
  larger on the shipped robots and the loop slows with inertia). Unstable here: bad input, exit 2.
* *off the floor* (wheel lifted or sliding freely: only J_w, the inner loop's worst case). On the
  shipped scenarios this loop is unstable at the light-wheel end of the ranges (spectral radius
  up to 1.6 at J_w = 1e-4 kg m^2, 0.98 at the nominal 1.5e-4): a wheel that loses contact
  oscillates until the PWM clamp bounds it. That is a property of the study's speed-loop gains,
  reported, not refused; the nonlinear simulation (wheel-unloaded manoeuvre) carries it.

Each is evaluated at the nominal point and at every vertex of the box of the parameters it depends
on (2^m + 1 points, m <= 7: at most 129 4x4 eigenvalue problems, about 0.1 s). That is a check at
those points, not a proof for the whole box (the spectral radius need not peak at a vertex).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, replace
from types import MappingProxyType

import numpy as np

from robust_pi.errors import BadInputError
from robust_pi.model.wheel_loop import free_wheel_speed_loop
from robust_pi.scenario.mapping import engine_inputs
from robust_pi.scenario.sampling import ParameterDraw, nominal_draw

#: the scenario parameters the free-wheel speed loop depends on (model/wheel_loop.py)
WHEEL_LOOP_PARAMETERS = ("robot.wheel_inertia", "motor.efficiency", "motor.back_emf", "motor.resistance",
                         "motor.viscous_friction", "motor.battery_voltage")
#: ... and the loaded one (the robot's mass reflected through the wheel radius)
LOADED_PARAMETERS = WHEEL_LOOP_PARAMETERS + ("robot.mass",)


@dataclass(frozen=True, kw_only=True)
class WheelLoopVerdict:
    """The largest spectral radius over the grid and the parameter set where it occurs."""

    spectral_radius: float
    worst: dict[str, float]
    points: int
    loaded: bool            # True: on the floor (J_w + m r^2/4); False: wheel off the floor (J_w)

    @property
    def stable(self) -> bool:
        return self.spectral_radius < 1.0


def wheel_loop_verdict(scenario, *, loaded: bool) -> WheelLoopVerdict:
    """The speed loop's largest spectral radius over the nominal point and the box's vertices."""
    firmware = engine_inputs(scenario, kp=0.0, ki=0.0).firmware
    quantities = scenario.parameters()
    paths = LOADED_PARAMETERS if loaded else WHEEL_LOOP_PARAMETERS
    worst, radius, points = {}, -1.0, 0
    vertices = itertools.product(*[(quantities[p].lo, quantities[p].hi) for p in paths])
    for values in itertools.chain([tuple(quantities[p].nominal for p in paths)], vertices):
        point = {path: float(v) for path, v in zip(paths, values)}
        check = free_wheel_speed_loop(plant_at(scenario, point, loaded=loaded), firmware)
        points += 1
        if check.spectral_radius > radius:
            radius, worst = check.spectral_radius, point
    return WheelLoopVerdict(spectral_radius=radius, worst=worst, points=points, loaded=loaded)


def plant_at(scenario, point: dict[str, float], *, loaded: bool):
    """PlantParams of the nominal parameter set with ``point``'s values (scenario key paths, SI), through
    the scenario's own mapping (mapping.engine_inputs); ``loaded``: J_w carries the reflected m r^2/4."""
    nominal = nominal_draw(scenario)
    values = {path: np.array([point[path]]) if path in point else column for path, column in nominal.values.items()}
    plant = engine_inputs(scenario, kp=0.0, ki=0.0, draw=ParameterDraw(n=1, values=MappingProxyType(values))).plant
    return replace(plant, jw=plant.jw + plant.mass * plant.r ** 2 / 4.0) if loaded else plant


def require_stable_wheel_loops(scenario) -> WheelLoopVerdict:
    """The on-the-floor ``wheel_loop_verdict``; BadInputError (exit 2) naming the parameters if unstable."""
    verdict = wheel_loop_verdict(scenario, loaded=True)
    if not verdict.stable:
        where = ", ".join(f"{path} = {value:.6g}" for path, value in verdict.worst.items())
        fw = scenario.firmware
        raise BadInputError(
            f"the wheel speed loop (firmware.speed_kp = {fw.speed_kp.value:g}, firmware.speed_ki = "
            f"{fw.speed_ki.value:g}, period {fw.control_period.value:g} s) is unstable inside the scenario's "
            f"ranges: spectral radius {verdict.spectral_radius:.4f} >= 1 with the wheel on the floor at {where}; "
            "narrow those ranges or retune the speed loop", source=scenario.source, key="firmware.speed_kp")
    return verdict
