"""What ``robust-pi export-c`` needs: heading-PI gains (fixed or a schedule), the scenario's clamp and period.

The gains come from a ``robust-pi/gains@1`` document of kind ``"fixed"`` (docs/formats.md
§gains; validated by ``read_gains``, the same reader ``simulate`` uses) or ``"scheduled"``
(``robust_pi.export.schedule.read_schedule``). Any other kind is refused naming the key ``kind``
before any other check. The heading
clamp and the control period T_c come from the scenario (``firmware.heading_limit``,
``firmware.control_period``); a gains file tuned for another T_c is refused naming
``control_period`` (its Ki T_c would be wrong).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from robust_pi import __version__ as TOOL_VERSION
from robust_pi.errors import BadInputError
from robust_pi.io.digest import sha256_file
from robust_pi.io.jsonio import check_schema, load_json
from robust_pi.export.c_example import Integration, integration_of
from robust_pi.export.schedule import KIND as SCHEDULED, ScheduleTable, read_schedule
from robust_pi.scenario import default_scenario_path, load_scenario
from robust_pi.export.gains_reader import read_gains


@dataclass(frozen=True, kw_only=True)
class ExportSpec:
    """Everything the generated C depends on (units of docs/firmware.md §conventions)."""

    kp: float | None          #: proportional gain, 1/s ((rad/s)/rad); None for a schedule
    ki: float | None          #: integral gain, 1/s^2 (continuous-time units); None for a schedule
    control_period: float     #: T_c, s
    heading_limit: float      #: clamp of the accumulated value, rad/s
    gains_source: str         #: path of the gains file, for error messages
    gains_name: str           #: file name of the gains document (no directory: deterministic bytes)
    gains_sha256: str
    scenario_name: str
    scenario_sha256: str
    scenario_source: str      #: path of the scenario file, for error messages
    certificate: str | None   #: the certificate file the gains belong to, if named
    margin: float | None      #: the certificate claim's margin (1/beta), if certified
    mu_peak: float | None
    tuned_on: str | None      #: provenance.scenario of the gains document, if given
    tuned_on_sha256: str | None = None   #: provenance.scenario_sha256 of the gains document, if given
    tool_version: str = TOOL_VERSION
    schedule: ScheduleTable | None = None   #: the gain table, for a document of kind "scheduled"
    integration: Integration | None = None  #: geometry and wheel loops of the scenario (worked example)

    @property
    def ki_t(self) -> float:
        """The per-sample integral gain Ki T_c (study eq. 8 in the units of docs/firmware.md §conventions)."""
        return self.ki * self.control_period


def read_export_spec(gains_path: str | Path, scenario_path: str | Path | None = None) -> ExportSpec:
    """Validate the gains file against the scenario; ``BadInputError`` names file and key."""
    source = str(gains_path)
    document = load_json(gains_path)
    check_schema(document, "gains", (1,), source)
    kind = document.get("kind")
    if kind not in ("fixed", SCHEDULED):
        raise BadInputError(f"kind {kind!r} cannot be exported: expected 'fixed' or {SCHEDULED!r}",
                            source=source, key="kind")
    scenario_file = Path(scenario_path) if scenario_path is not None else default_scenario_path()
    scenario = load_scenario(scenario_file)
    period = float(scenario.firmware.control_period.value)
    if kind == SCHEDULED:   # every other key, NaN, breakpoints, period mismatch
        table, gains = read_schedule(gains_path, control_period=period), None
    else:
        table, gains = None, read_gains(gains_path, control_period=period)
    limit = float(scenario.firmware.heading_limit.value)
    if not (math.isfinite(limit) and limit > 0):
        raise BadInputError(f"expected a positive finite clamp, got {limit!r}", source=str(scenario_file),
                            key="firmware.heading_limit")
    provenance = document.get("provenance", {})
    return ExportSpec(
        kp=gains.kp if gains else None, ki=gains.ki if gains else None, schedule=table,
        control_period=period, heading_limit=limit, integration=integration_of(scenario),
        gains_source=source, gains_name=Path(gains_path).name, gains_sha256=sha256_file(gains_path),
        scenario_name=scenario.name, scenario_sha256=scenario.sha256, scenario_source=str(scenario_file),
        certificate=document.get("certificate"),
        margin=_scalar(document, "margin"), mu_peak=_scalar(document, "mu_peak"),
        tuned_on=_text(provenance, "scenario"), tuned_on_sha256=_text(provenance, "scenario_sha256"),
    )


def _scalar(document: dict, key: str) -> float | None:
    """A fixed table's number, or a schedule's smallest (margin) / largest (mu_peak) over the nodes."""
    value = document.get(key)
    if value is None:
        return None
    if isinstance(value, list):
        cells = [float(x) for row in value for x in row]
        return min(cells) if key == "margin" else max(cells)
    return float(value)


def _text(mapping: dict, key: str) -> str | None:
    value = mapping.get(key)
    return value if isinstance(value, str) else None
