"""``load_scenario(path)``: the one gatekeeper between a scenario file and the rest of the tool.

Reads TOML with the standard library's ``tomllib``; every problem (syntax, unknown or missing
key, wrong type, unknown unit, physically impossible value, nominal outside its range, a control
period longer than a manoeuvre) is a ``BadInputError`` naming the file and the key path.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

from robust_pi.errors import BadInputError
from robust_pi.io.digest import sha256_bytes
from robust_pi.scenario.baseline import read_baseline
from robust_pi.io.fields import Where, keys, string, table
from robust_pi.scenario.manoeuvres import read_manoeuvre
from robust_pi.scenario.scenario import SCHEMA, Scenario
from robust_pi.scenario.sections import (Firmware, Floor, Motor, Robot, Sensors, check_firmware, check_robot,
                                        read_section)

_TOP = ("schema", "name", "description", "robot", "motor", "floor", "sensors", "firmware", "baseline",
        "manoeuvres")
_NAME = re.compile(r"^[a-z0-9]+(-[a-z0-9]+)*-v[0-9]+$")


def load_scenario(path: str | Path) -> Scenario:
    """Load and validate a scenario file (see ``robust_pi.scenario.scenario`` for the layout)."""
    source = str(path)
    raw = _read_bytes(Path(path), source)
    return parse_scenario(_parse_toml(raw, source), source, sha256=sha256_bytes(raw))


def parse_scenario(document: dict, source: str, *, sha256: str = "") -> Scenario:
    """Validate an already-parsed TOML document; ``source`` names it in error messages."""
    top = Where(source=source)
    if str(document.get("schema", "")).startswith("robust-pi/formulation@"):
        raise top.at("schema").error("this is a formulation file (robust-pi/formulation@…), not a scenario: "
                                     "pass it with --formulation")
    keys(document, _TOP, _TOP, top)
    schema = document["schema"]
    if schema != SCHEMA:
        raise top.at("schema").error(f"expected {SCHEMA!r}, got {schema!r}")
    name = string(document["name"], top.at("name"))
    if not _NAME.match(name):
        raise top.at("name").error(f"expected a versioned kebab-case name like 'mecanum-heading-v1', got {name!r}")
    sections = {key: read_section(cls, document[key], top.at(key))
                for key, cls in (("robot", Robot), ("motor", Motor), ("floor", Floor), ("sensors", Sensors),
                                 ("firmware", Firmware))}
    check_robot(sections["robot"], top.at("robot"))
    check_firmware(sections["firmware"], top.at("firmware"))
    manoeuvres = _read_manoeuvres(document["manoeuvres"], top.at("manoeuvres"))
    _check_durations(manoeuvres, sections["firmware"].control_period.value, top.at("manoeuvres"))
    return Scenario(name=name, description=string(document["description"], top.at("description")), source=source,
                    baseline=read_baseline(document["baseline"], top.at("baseline")), manoeuvres=manoeuvres,
                    sha256=sha256, **sections)


def _read_bytes(path: Path, source: str) -> bytes:
    try:
        return path.read_bytes()
    except OSError as exc:
        raise BadInputError(f"cannot read scenario file ({exc.strerror})", source=source) from None


def _parse_toml(raw: bytes, source: str) -> dict:
    try:
        return tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise BadInputError(f"not UTF-8 text (byte {exc.start})", source=source) from None
    except tomllib.TOMLDecodeError as exc:
        raise BadInputError(f"TOML syntax error: {exc}", source=source) from None


def _read_manoeuvres(value, where: Where) -> tuple:
    spec = table(value, where)
    if not spec:
        raise where.error("a scenario needs at least one manoeuvre")
    return tuple(read_manoeuvre(name, body, where.at(name)) for name, body in spec.items())


def _check_durations(manoeuvres: tuple, control_period: float, where: Where) -> None:
    for manoeuvre in manoeuvres:
        if manoeuvre.duration < control_period:
            raise where.at(manoeuvre.name).at("duration").error(
                f"manoeuvre lasts {manoeuvre.duration:g} s, shorter than the control period "
                f"firmware.control_period = {control_period:g} s")
