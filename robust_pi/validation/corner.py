"""Named corners of a scenario's parameter box: each listed parameter at one end of its range.

A corner names, for some of the scenario's uncertain parameters (key paths of
``Scenario.parameters()``), the end of the range it takes; every other parameter stays at its
nominal value. The values are read from the scenario, never written here, so a scenario with
other ranges gets its own corner.

``HEAVY_SLOW_WHEEL``, the heavy / slow-wheel corner: the adverse end for the heading loop of each
parameter that slows the wheels or the body, weakens traction, or raises the yaw-loop gain —
the most mass and yaw inertia, the heaviest wheels, the weakest motors (the least back-EMF
constant, the most winding resistance, the least gear efficiency, the emptiest battery: the
least torque per volt and volt), the least floor friction and the softest contact (the largest
slip velocity of the Coulomb regularisation), the gyro reading high (+ scale error) and late (the
top of the yaw-latency range). On the default scenario: 6 kg, 0.10 kg m^2, 5e-4 kg m^2,
0.25 V s/rad, 10 ohm, 0.6, 10.5 V, mu 0.3, 0.05 m/s, +3 %, the top of the latency range.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from types import MappingProxyType
from typing import Mapping

import numpy as np

from robust_pi.errors import BadInputError
from robust_pi.scenario import ParameterDraw


class End(str, Enum):
    LO = "lo"
    HI = "hi"


@dataclass(frozen=True, kw_only=True)
class Corner:
    """A named corner: ``ends[path]`` is the end of the range parameter ``path`` takes."""

    name: str
    description: str
    ends: Mapping[str, End]

    def values(self, scenario) -> dict[str, float]:
        """Every parameter of ``scenario`` (SI): the corner's ends, the rest nominal."""
        parameters = scenario.parameters()
        missing = sorted(set(self.ends) - set(parameters))
        if missing:
            raise BadInputError(f"the {self.name} corner needs the uncertain parameters {missing}",
                                source=scenario.source, key=missing[0])
        return {path: float(getattr(q, self.ends[path].value)) if path in self.ends else float(q.nominal)
                for path, q in parameters.items()}

    def draw(self, scenario, n: int = 1) -> ParameterDraw:
        """The corner as an ``n``-run draw (the same parameters repeated)."""
        columns = {}
        for path, value in self.values(scenario).items():
            column = np.full(n, value)
            column.setflags(write=False)
            columns[path] = column
        return ParameterDraw(n=n, values=MappingProxyType(columns))


HEAVY_SLOW_WHEEL = Corner(
    name="heavy / slow-wheel",
    description="the most mass, yaw inertia and wheel inertia, the weakest motors (least back-EMF, most resistance, "
                "least efficiency, lowest battery), the least floor friction, the largest slip velocity, "
                "the gyro reading high and late",
    ends=MappingProxyType({
        "robot.mass": End.HI, "robot.inertia": End.HI, "robot.wheel_inertia": End.HI,
        "motor.back_emf": End.LO, "motor.resistance": End.HI, "motor.efficiency": End.LO,
        "motor.battery_voltage": End.LO, "floor.mu": End.LO, "floor.slip_velocity": End.HI,
        "sensors.gyro_scale_error": End.HI, "sensors.yaw_latency": End.HI}))
