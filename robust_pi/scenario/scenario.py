"""The Scenario: what the world is (docs/scenarios.md §scenario-file), as one frozen value.

File layout (``schema = "robust-pi/scenario@1"``): ``name``, ``description``, and the tables
``robot``, ``motor``, ``floor``, ``sensors``, ``firmware``, ``baseline``, ``manoeuvres.<name>``.
Numbers are stored in SI whatever unit the file used.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

from robust_pi.errors import BadInputError
from robust_pi.scenario.baseline import Baseline
from robust_pi.scenario.fields import Quantity
from robust_pi.scenario.manoeuvres import Manoeuvre
from robust_pi.scenario.sampling import ParameterDraw, sample
from robust_pi.scenario.sections import Firmware, Floor, Motor, Robot, Sensors

SCHEMA = "robust-pi/scenario@1"
#: the sections whose Quantity fields are the scenario's uncertain parameters, in file order
PARAMETER_SECTIONS = ("robot", "motor", "floor", "sensors")


@dataclass(frozen=True, kw_only=True)
class Scenario:
    name: str
    description: str
    source: str
    robot: Robot
    motor: Motor
    floor: Floor
    sensors: Sensors
    firmware: Firmware
    baseline: Baseline
    manoeuvres: tuple[Manoeuvre, ...]
    sha256: str = ""   #: hex SHA-256 of the file's bytes (provenance); "" when parsed from a dict

    @property
    def manoeuvre_names(self) -> tuple[str, ...]:
        return tuple(m.name for m in self.manoeuvres)

    def manoeuvre(self, name: str) -> Manoeuvre:
        """The manoeuvre called ``name``; an unknown name is bad input naming the choices."""
        for candidate in self.manoeuvres:
            if candidate.name == name:
                return candidate
        raise BadInputError(f"unknown manoeuvre {name!r}; this scenario has {list(self.manoeuvre_names)}",
                            source=self.source, key="manoeuvres")

    def parameters(self) -> dict[str, Quantity]:
        """Every uncertain parameter by key path (``"robot.mass"`` ...), in file order."""
        found = {}
        for section_name in PARAMETER_SECTIONS:
            section = getattr(self, section_name)
            for field in fields(section):
                value = getattr(section, field.name)
                if isinstance(value, Quantity):
                    found[f"{section_name}.{field.name}"] = value
        return found

    def sample(self, rng, n: int) -> ParameterDraw:
        """``n`` parameter sets drawn uniformly from the ranges (``robust_pi.scenario.sampling``)."""
        return sample(self, rng, n)
