"""What ``robust-pi export-c`` needs: heading-PI gains (fixed or a schedule), the scenario's clamp and period.

The gains come from a ``robust-pi/gains@1`` document of kind ``"fixed"`` (docs/formats.md
§gains; validated by ``read_gains``, the same reader ``simulate`` uses) or ``"scheduled"``
(``robust_pi.export.schedule.read_schedule``). Any other kind is refused naming the key ``kind``
before any other check. The heading
clamp and the control period T_c come from the scenario (``firmware.heading_limit``,
``firmware.control_period``); a gains file tuned for another T_c is refused naming
``control_period`` (its Ki T_c would be wrong).

Files that do not belong together are refused naming both (``robust_pi.io.belonging``, exit 2):
gains whose provenance names another scenario than the one given (or the default), and fixed
gains whose named certificate exists but is about other gains (system.controller), fails the
solver-free check, or proves a claim short of its goal. With ``allow_mismatch`` they are
exported anyway and the words are kept in ``ExportSpec.overrides`` for the output to record.
With ``simulation_path`` (``export-c --simulation``, a ``simulate`` metrics.json) fixed gains are
also refused when that simulation is about other gains or another scenario, or flags a run
unstable or oscillating (``robust_pi.io.simulation_ties``). A schedule's named certificate
summary (schedule-certificate@1) is refused when its cells were certified for another scenario or
for other gains than the table's (``robust_pi.export.schedule_ties``); its node certificates are not
re-checked here. Without ``--simulation`` nothing says whether the gains simulate stably.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from robust_pi import __version__ as TOOL_VERSION
from robust_pi.errors import BadInputError
from robust_pi.io.belonging import ScenarioFile, controller_mismatch, named_certificate, refuse_unless, \
    scenario_mismatch
from robust_pi.io.digest import sha256_file
from robust_pi.io.jsonio import check_schema, load_json
from robust_pi.io.simulation_ties import simulation_mismatches
from robust_pi.export.c_example import Integration, integration_of
from robust_pi.export.schedule import KIND as SCHEDULED, ScheduleTable, read_schedule
from robust_pi.export.schedule_ties import schedule_ties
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
    overrides: tuple[str, ...] = ()         #: mismatches exported anyway (--allow-mismatch), in words

    @property
    def ki_t(self) -> float:
        """The per-sample integral gain Ki T_c (study eq. 8 in the units of docs/firmware.md §conventions)."""
        return self.ki * self.control_period


def read_export_spec(gains_path: str | Path, scenario_path: str | Path | None = None, *,
                     allow_mismatch: bool = False, simulation_path: str | Path | None = None) -> ExportSpec:
    """Validate the gains file against the scenario; ``BadInputError`` names file and key.

    Files that do not belong together (see the module doc) are refused naming both, unless
    ``allow_mismatch``: the words then go to ``ExportSpec.overrides``."""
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
    scenario_ref = ScenarioFile(path=scenario_file, name=scenario.name, sha256=scenario.sha256)
    overrides = [refuse_unless(scenario_mismatch(gains_path, scenario_ref), allow_mismatch, source=source,
                               key="provenance")]
    if gains is not None:
        overrides += certificate_ties(gains_path, gains.kp, gains.ki, period, allow_mismatch)
    else:
        overrides += schedule_ties(gains_path, table, scenario_ref, allow_mismatch)
    if simulation_path is not None:
        if gains is None:
            raise BadInputError("simulate runs fixed gains only: a schedule cannot be tied to a simulation",
                                source=str(simulation_path), key="--simulation")
        overrides += [refuse_unless(words, allow_mismatch, source=source, key="--simulation") for words in
                      simulation_mismatches(simulation_path, kp=gains.kp, ki=gains.ki, scenario=scenario_ref,
                                            gains_path=gains_path)]
    named = (gains_path, scenario_file, named_certificate(gains_path), simulation_path)
    return ExportSpec(
        overrides=tuple(_names_only(words, named) for words in overrides if words is not None),
        kp=gains.kp if gains else None, ki=gains.ki if gains else None, schedule=table,
        control_period=period, heading_limit=limit, integration=integration_of(scenario),
        gains_source=source, gains_name=Path(gains_path).name, gains_sha256=sha256_file(gains_path),
        scenario_name=scenario.name, scenario_sha256=scenario.sha256, scenario_source=str(scenario_file),
        certificate=document.get("certificate"),
        margin=_scalar(document, "margin"), mu_peak=_scalar(document, "mu_peak"),
        tuned_on=_text(provenance, "scenario"), tuned_on_sha256=_text(provenance, "scenario_sha256"),
    )


def certificate_ties(gains_path: str | Path, kp: float, ki: float, period: float, allow: bool) -> list[str | None]:
    """Refuse fixed gains whose named certificate is about other gains, invalid, or short of its goal.

    The certificate named by the gains document (key ``certificate``, relative to its folder) is
    checked only if it exists, by the solver-free checker (``robust_pi.certificate.check``,
    exact rational arithmetic). A malformed certificate is exit 2 whatever the override."""
    from robust_pi.certificate.check import check_certificate
    from robust_pi.certificate.check.schema import certificate_from_json

    path = named_certificate(gains_path)
    if path is None:
        return []
    try:
        doc = load_json(path)
        report = check_certificate(doc, str(path))
        controller = certificate_from_json(doc, str(path)).system.controller
    except BadInputError as exc:
        raise BadInputError(f"the certificate named by the gains file cannot be read: {exc}", source=str(gains_path),
                            key="certificate") from None
    words = [controller_mismatch(controller, kp, ki, period, certificate=path, gains=gains_path)]
    if not report.valid:
        words.append(f"certificate {path} named by gains {gains_path} is INVALID "
                     f"({'; '.join(report.failures[:1])})")
    elif not report.goal_met:
        words.append(f"certificate {path} named by gains {gains_path} proves a claim short of its goal "
                     f"({report.verdict(report.lines, report.failures)})")
    return [refuse_unless(w, allow, source=str(gains_path), key="certificate") for w in words]


def _names_only(words: str, paths) -> str:
    """``words`` with each path replaced by its file name: the generated bytes name no folder."""
    for path in sorted((str(p) for p in paths if p is not None), key=len, reverse=True):
        words = words.replace(path, Path(path).name)
    return words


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
