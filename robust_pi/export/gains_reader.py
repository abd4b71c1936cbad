"""Read the fixed heading-PI gains of a ``robust-pi/gains@1`` file (docs/formats.md §gains).

Accepted document (``kind = "fixed"``; the only kind the slip-plant firmware model runs)::

    {"schema": "robust-pi/gains@1", "kind": "fixed",
     "kp": 5.0,                      # required, 1/s  ((rad/s)/rad), > 0
     "ki": 5.0,                      # required, 1/s^2, >= 0 (per-sample gain is ki*T)
     "control_period": 0.005,        # optional, s: must equal the scenario's (gains are per T)
     "form": "incremental",          # optional: the study's eq. 8 form, the only one supported
     "units": {"kp": "1/s", "ki": "1/s^2"},   # optional; if given, exactly these
     "mu_peak": 0.8, "margin": 1.25, # optional numbers (per-cell mu peak and margin)
     "certificate": "certificate.json",        # optional file name
     "provenance": {"scenario", "scenario_sha256", "formulation", "formulation_sha256",
                    "tool_version", "seed"}}  # optional; each key optional, no others

Any other key, at any level, is an error naming the file and key (exit 2). A schedule
(``kind = "scheduled"``) is refused with that reason: this reader is for the verbs that take fixed
gains (``certify``, ``check``, ``compare``); ``simulate`` and ``export-c`` read either kind
(robust_pi.export.schedule.read_controller_gains, c_inputs).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from robust_pi.errors import BadInputError
from robust_pi.io import fields
from robust_pi.io.fields import Where
from robust_pi.io.jsonio import check_keys, check_schema, load_json

TOP_KEYS = ("schema", "kind", "kp", "ki", "control_period", "form", "units", "mu_peak", "margin", "certificate",
            "provenance")
PROVENANCE_KEYS = ("scenario", "scenario_sha256", "formulation", "formulation_sha256", "tool_version", "seed")
UNITS = {"kp": "1/s", "ki": "1/s^2"}


@dataclass(frozen=True, kw_only=True)
class FixedGains:
    """Heading PI gains in the units of docs/firmware.md §conventions and where they came from."""

    kp: float
    ki: float
    source: str
    control_period: float | None = None


def read_gains(path: str | Path, *, control_period: float) -> FixedGains:
    """Validate a gains@1 file against this module's format and the scenario's control period."""
    source = str(path)
    document = load_json(path)
    check_schema(document, "gains", (1,), source)
    check_keys(document, TOP_KEYS, ("schema", "kind", "kp", "ki"), source)
    kind = document["kind"]
    if kind != "fixed":
        raise BadInputError(f"kind {kind!r}: this command takes fixed gains (kind 'fixed')",
                            source=source, key="kind")
    kp = _number(document, "kp", source, positive=True)
    ki = _number(document, "ki", source, positive=False)
    _optional_fields(document, source)
    period = _period(document, source, control_period)
    return FixedGains(kp=kp, ki=ki, source=source, control_period=period)


def _number(document: dict, key: str, source: str, *, positive: bool) -> float:
    where = Where(source=source, path=key)
    return fields.positive(document[key], where) if positive else fields.non_negative(document[key], where)


def _optional_fields(document: dict, source: str) -> None:
    if "form" in document and document["form"] != "incremental":
        raise BadInputError(f"expected 'incremental' (study eq. 8), got {document['form']!r}", source=source, key="form")
    if "units" in document and document["units"] != UNITS:
        raise BadInputError(f"expected {UNITS}, got {document['units']!r}", source=source, key="units")
    for key in ("mu_peak", "margin"):
        if key in document:
            _number(document, key, source, positive=False)
    if document.get("certificate") is not None and not isinstance(document["certificate"], str):
        raise BadInputError("expected a file name (string), or null when nothing was certified", source=source,
                            key="certificate")
    check_provenance(document, source)


def check_provenance(document: dict, source: str) -> None:
    """The optional ``provenance`` object of a gains@1 document (fixed or scheduled): known keys only."""
    provenance = document.get("provenance", {})
    if not isinstance(provenance, dict):
        raise BadInputError("expected an object", source=source, key="provenance")
    check_keys(provenance, PROVENANCE_KEYS, (), source, "provenance")


def _period(document: dict, source: str, control_period: float) -> float | None:
    if "control_period" not in document:
        return None
    period = _number(document, "control_period", source, positive=True)
    if abs(period - control_period) > 1e-12 * control_period:
        raise BadInputError(f"gains are for T = {period:g} s but the scenario's control period is {control_period:g} s",
                            source=source, key="control_period")
    return period
