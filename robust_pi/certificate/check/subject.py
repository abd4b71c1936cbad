"""What a certificate is about, besides the matrices: the controller and the provenance of the loop.

``system.controller`` names the gains whose closed loop system.A..D is::

    {"kind": "fixed", "kp": 15.5, "ki": 19.1, "control_period": 0.005 | null,
     "form": "incremental", "units": {"kp": "1/s", "ki": "1/s^2"}}

(the kind leaves room for a gain schedule's table). ``system.source`` names the scenario and
formulation the loop was built from (name and sha256 of the file's bytes), the gains file, and the
performance level alpha (the loop's performance weight is alpha x the formulation's W_p), plus the
evidence behind the uncertainty set (``uncertain_plant``, kept as written). Both are descriptive:
the proof is about system.A..D as written and the checker proves nothing about these fields; it
reads them strictly (types, hashes as 64 hex digits, no unknown keys) so that what it prints is
what the file says.
"""

from __future__ import annotations

import re

from robust_pi.io.fields import at, number, positive, table
from robust_pi.certificate.model import FixedGains
from robust_pi.errors import BadInputError
from robust_pi.io.jsonio import check_keys

UNITS = {"kp": "1/s", "ki": "1/s^2"}
CONTROLLER_KEYS = ("kind", "kp", "ki", "control_period", "form", "units")
#: Keys of system.source and what each holds.
SOURCE_KEYS = {
    "scenario": "name", "scenario_sha256": "sha256", "formulation": "name", "formulation_sha256": "sha256",
    "gains": "name", "gains_sha256": "sha256", "performance_level": "positive", "uncertain_plant": "object",
    "identification_evidence": "object", "note": "name",
}
_SHA256 = re.compile(r"[0-9a-f]{64}")


def controller_to_json(gains: FixedGains) -> dict:
    return {"kind": gains.kind, "kp": gains.kp, "ki": gains.ki, "control_period": gains.control_period,
            "form": gains.form, "units": dict(UNITS)}


def controller_from_json(value, src: str, key: str = "system.controller") -> FixedGains:
    """Strict reader of system.controller (BadInputError naming the file and key)."""
    c = table(value, at(src, key))
    check_keys(c, CONTROLLER_KEYS, ("kind", "kp", "ki", "control_period"), src, key)
    if c["kind"] != "fixed":
        raise BadInputError(f"expected 'fixed' (the only controller kind of this version), got {c['kind']!r}",
                            source=src, key=f"{key}.kind")
    if c.get("form", "incremental") != "incremental":
        raise BadInputError(f"expected 'incremental', got {c['form']!r}", source=src, key=f"{key}.form")
    if c.get("units", UNITS) != UNITS:
        raise BadInputError(f"expected {UNITS}, got {c['units']!r}", source=src, key=f"{key}.units")
    period = None if c["control_period"] is None else positive(c["control_period"], at(src, f"{key}.control_period"))
    return FixedGains(kp=number(c["kp"], at(src, f"{key}.kp")), ki=number(c["ki"], at(src, f"{key}.ki")),
                      control_period=period)


def source_from_json(value, src: str, key: str = "system.source") -> dict:
    """Strict reader of system.source: known keys only, each of its type; returns the object."""
    s = table(value, at(src, key))
    check_keys(s, tuple(SOURCE_KEYS), (), src, key)
    for name, kind in SOURCE_KEYS.items():
        if name not in s:
            continue
        v, where = s[name], f"{key}.{name}"
        if kind == "name" and not isinstance(v, str):
            raise BadInputError(f"expected a string, got {v!r}", source=src, key=where)
        if kind == "sha256" and not (isinstance(v, str) and _SHA256.fullmatch(v)):
            raise BadInputError(f"expected a sha256 as 64 lower-case hex digits, got {v!r}", source=src, key=where)
        if kind == "positive":
            positive(v, at(src, where))
        if kind == "object":
            table(v, at(src, where))
    return s


def subject_in_words(controller: FixedGains | None, source: dict | None) -> tuple[str, ...]:
    """Sentences naming the gains, scenario, formulation and performance level (when recorded)."""
    lines = []
    if controller is not None:
        period = "continuous time" if controller.control_period is None else \
            f"control period {controller.control_period:g} s"
        lines.append(f"Gains proven: fixed PI Kp = {controller.kp!r} 1/s, Ki = {controller.ki!r} 1/s^2, {period}, "
                     f"{controller.form} form (system.controller; the loop system.A..D is closed with them).")
    s = source or {}
    for name in ("scenario", "formulation", "gains"):
        if name in s or f"{name}_sha256" in s:
            label = {"gains": "Gains file"}.get(name, name.capitalize())
            lines.append(f"{label}: {s.get(name, '(unnamed)')} (sha256 {s.get(f'{name}_sha256', 'not recorded')}).")
    if "performance_level" in s:
        lines.append(f"Performance level: alpha = {s['performance_level']:g} (the performance weight is "
                     f"alpha x the formulation's W_p).")
    if isinstance(s.get("identification_evidence"), dict):
        lines.append(evidence_in_words(s["identification_evidence"]))
    return tuple(lines)


def evidence_in_words(evidence: dict) -> str:
    """One sentence on what the uncertainty set rests on (plants fitted, corners, plants left out)."""
    if evidence.get("source") == "log":
        return (f"Uncertainty set evidence: identified from the robot log {evidence.get('log', '?')} (sha256 "
                f"{evidence.get('log_sha256', '?')}, {evidence.get('runs', '?')} run(s)) by robust-pi identify, read "
                f"from {evidence.get('heading_model', '?')} (sha256 {evidence.get('heading_model_sha256', '?')}); "
                f"fit residual {evidence.get('residual', '?')}, class misfit c = {evidence.get('class_misfit', '?')}.")
    corners = evidence.get("corners") or []
    left_out = evidence.get("left_out") or []
    words = (f"Uncertainty set evidence: {evidence.get('plants', '?')} plants identified on the slip plant "
             f"({evidence.get('random_draws', '?')} random draws, {len(corners)} corners), "
             f"{evidence.get('in_set', '?')} inside the set")
    if not left_out:
        return words + "; none left out."
    reasons = "; ".join(f"{item.get('label', '?')}: {item.get('reason', '?')}" for item in left_out)
    return words + f"; left out ({len(left_out)}): {reasons} (outside the claim, validated by simulation only)."
