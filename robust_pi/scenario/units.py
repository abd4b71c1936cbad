"""Units accepted in scenario files and their conversion to SI.

Every physical number in a scenario file carries a ``unit`` string. The loader converts it to the
SI unit that the key expects (``robot.mass`` expects ``kg``, so ``"g"`` is accepted and scaled by
1e-3) and refuses a unit of the wrong dimension. The table is deliberately small and explicit:
a unit that is not listed here is an error, never a guess.

Two units are conventions of this project rather than SI:

* ``mg/4`` measures a diagonal warp load W as a fraction of the static wheel load m g / 4
  (docs/math.md §normal-loads);
* ``counts`` are PWM compare-register or encoder counts of the firmware.
"""

from __future__ import annotations

import math

DEG = math.pi / 180.0

#: spelling -> (SI unit it measures, factor that converts one of it to the SI unit)
UNITS: dict[str, tuple[str, float]] = {
    "1": ("1", 1.0),
    "%": ("1", 1e-2),
    "kg": ("kg", 1.0),
    "g": ("kg", 1e-3),
    "kg*m^2": ("kg*m^2", 1.0),
    "g*cm^2": ("kg*m^2", 1e-7),
    "m": ("m", 1.0),
    "cm": ("m", 1e-2),
    "mm": ("m", 1e-3),
    "s": ("s", 1.0),
    "ms": ("s", 1e-3),
    "Hz": ("Hz", 1.0),
    "kHz": ("Hz", 1e3),
    "V": ("V", 1.0),
    "ohm": ("ohm", 1.0),
    "V*s/rad": ("V*s/rad", 1.0),
    "N*m": ("N*m", 1.0),
    "N*m*s/rad": ("N*m*s/rad", 1.0),
    "m/s": ("m/s", 1.0),
    "mm/s": ("m/s", 1e-3),
    "rad": ("rad", 1.0),
    "deg": ("rad", DEG),
    "rad/s": ("rad/s", 1.0),
    "deg/s": ("rad/s", DEG),
    "rad/s/sqrt(Hz)": ("rad/s/sqrt(Hz)", 1.0),
    "deg/s/sqrt(Hz)": ("rad/s/sqrt(Hz)", DEG),
    "1/s": ("1/s", 1.0),
    "1/s^2": ("1/s^2", 1.0),
    "mg/4": ("mg/4", 1.0),
    "counts": ("counts", 1.0),
    "counts/rev": ("counts/rev", 1.0),
    "counts/(rad/s)": ("counts/(rad/s)", 1.0),
    "counts/rad": ("counts/rad", 1.0),
    "samples": ("samples", 1.0),
}


def spellings_of(si_unit: str) -> list[str]:
    """All accepted spellings of a quantity measured in ``si_unit`` (for error messages)."""
    return sorted(name for name, (si, _) in UNITS.items() if si == si_unit)


def si_factor(unit: str, si_unit: str) -> float | None:
    """Factor converting ``unit`` to ``si_unit``, or None when ``unit`` does not measure it."""
    entry = UNITS.get(unit)
    if entry is None or entry[0] != si_unit:
        return None
    return entry[1]
