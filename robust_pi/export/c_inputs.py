"""What ``robust-pi export-c`` needs: fixed heading-PI gains, the scenario's clamp and period, provenance.

The gains come from a ``robust-pi/gains@1`` document of kind ``"fixed"`` (CONTRACT.md "Gain
table"; validated by ``robust_pi.export.gains_reader.read_gains``, the same reader
``simulate`` uses). A schedule, or any other kind, is refused naming the key ``kind`` before any
other check: the exported firmware runs the study's fixed-gain incremental PI (eq. 8). The heading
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
from robust_pi.scenario import default_scenario_path, load_scenario
from robust_pi.export.gains_reader import read_gains


@dataclass(frozen=True, kw_only=True)
class ExportSpec:
    """Everything the generated C depends on (COMMON.md units)."""

    kp: float                 #: proportional gain, 1/s ((rad/s)/rad)
    ki: float                 #: integral gain, 1/s^2 (continuous-time units)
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

    @property
    def ki_t(self) -> float:
        """The per-sample integral gain Ki T_c (study eq. 8 in COMMON.md units)."""
        return self.ki * self.control_period


def read_export_spec(gains_path: str | Path, scenario_path: str | Path | None = None) -> ExportSpec:
    """Validate the gains file against the scenario; ``BadInputError`` names file and key."""
    source = str(gains_path)
    document = load_json(gains_path)
    check_schema(document, "gains", (1,), source)
    kind = document.get("kind")
    if kind != "fixed":
        raise BadInputError(f"kind {kind!r} cannot be exported: the C controller runs fixed gains (kind 'fixed')",
                            source=source, key="kind")
    scenario_file = Path(scenario_path) if scenario_path is not None else default_scenario_path()
    scenario = load_scenario(scenario_file)
    period = float(scenario.firmware.control_period.value)
    gains = read_gains(gains_path, control_period=period)   # every other key, NaN, period mismatch
    limit = float(scenario.firmware.heading_limit.value)
    if not (math.isfinite(limit) and limit > 0):
        raise BadInputError(f"expected a positive finite clamp, got {limit!r}", source=str(scenario_file),
                            key="firmware.heading_limit")
    provenance = document.get("provenance", {})
    return ExportSpec(
        kp=gains.kp, ki=gains.ki, control_period=period, heading_limit=limit,
        gains_source=source, gains_name=Path(gains_path).name, gains_sha256=sha256_file(gains_path),
        scenario_name=scenario.name, scenario_sha256=scenario.sha256, scenario_source=str(scenario_file),
        certificate=document.get("certificate"),
        margin=float(document["margin"]) if "margin" in document else None,
        mu_peak=float(document["mu_peak"]) if "mu_peak" in document else None,
        tuned_on=_text(provenance, "scenario"), tuned_on_sha256=_text(provenance, "scenario_sha256"),
    )


def _text(mapping: dict, key: str) -> str | None:
    value = mapping.get(key)
    return value if isinstance(value, str) else None
