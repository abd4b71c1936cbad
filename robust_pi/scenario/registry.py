"""Registry of the shipped scenarios, each with what it is expected to contain.

Every file in the repository's ``scenarios/`` folder must be registered here (a test fails on an
unregistered file) and every registered scenario is loaded and simulated by the test suite. The
expectations are facts a reader can check in the file: its manoeuvres and the nominal values
that distinguish a variant from the default.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path

#: manoeuvre names fixed by docs/scenarios.md §manoeuvres
CONTRACT_MANOEUVRES = ("split-friction-launch", "strafe-step", "wheel-unloaded", "weak-motor", "heading-step",
                       "gyro-bias")
DEFAULT = "mecanum-heading-v1"


@dataclass(frozen=True, kw_only=True)
class RegisteredScenario:
    """A shipped scenario: file name, the manoeuvres it must define, nominal values it must have."""

    name: str
    summary: str
    manoeuvres: tuple[str, ...] = CONTRACT_MANOEUVRES
    nominal: tuple[tuple[str, float], ...] = ()

    @property
    def filename(self) -> str:
        return f"{self.name}.toml"


REGISTRY: tuple[RegisteredScenario, ...] = (
    RegisteredScenario(name=DEFAULT, summary="the study's robot class (default)",
                       nominal=(("robot.mass", 4.0), ("floor.mu", 0.6), ("motor.resistance", 6.0),)),
    RegisteredScenario(name="mecanum-heading-lowfriction-v1", summary="low-friction floor",
                       nominal=(("robot.mass", 4.0), ("floor.mu", 0.3),)),
    RegisteredScenario(name="mecanum-heading-heavy-v1", summary="heavier robot (payload)",
                       nominal=(("robot.mass", 6.0), ("floor.mu", 0.6),)),
    RegisteredScenario(name="mecanum-heading-weakmotor-v1", summary="weak motors and a tired battery",
                       nominal=(("robot.mass", 4.0), ("motor.resistance", 9.0),
                                                 ("motor.battery_voltage", 10.8),)),
)


def registered(name: str) -> RegisteredScenario:
    """The registry entry called ``name`` (KeyError naming the known ones)."""
    for entry in REGISTRY:
        if entry.name == name:
            return entry
    raise KeyError(f"no registered scenario {name!r}; known: {[e.name for e in REGISTRY]}")


def default_scenario_path() -> Path:
    """The default scenario shipped inside the package (robust_pi/data/scenarios/)."""
    return Path(str(resources.files("robust_pi") / "data" / "scenarios" / f"{DEFAULT}.toml"))
