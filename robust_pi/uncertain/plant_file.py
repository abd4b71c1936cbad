"""Reading an uncertain heading plant back from its ``robust-pi/uncertain-plant@1`` document.

Identification is deterministic but takes seconds; a tool may store the document written by
``summary.identification_document`` and load the plant from it. Nothing in the file is trusted:
the parameters are validated, and the weight's cover is *re-proven* on load (cover.py, exact);
a weight that does not cover its stated envelope is bad input. The discrete plant is rebuilt
from the continuous one by ``discrete.discretise(plant, Tc)`` (its weight designed and checked again).
Only the "continuous" section is read; "identification", "calibration" and "discrete" are
provenance, checked for presence only.
"""

from __future__ import annotations

import math
from pathlib import Path

from robust_pi.errors import BadInputError
from robust_pi.io.jsonio import check_keys, check_schema, load_json
from robust_pi.uncertain.weighting.cover import Envelope, prove_continuous_cover
from robust_pi.uncertain.plant.heading import UncertainHeadingPlant
from robust_pi.uncertain.plant.parameters import UncertainParameter
from robust_pi.uncertain.weighting.weights import ContinuousWeight

TOP = ("schema", "identification", "calibration", "continuous", "discrete")
CONTINUOUS = ("model", "time", "parameters", "delay", "neglected_lag", "creep", "blocks", "weight", "cover")


def _number(value, source: str, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise BadInputError(f"expected a finite number, got {value!r}", source=source, key=key)
    return float(value)


def _parameter(value, source: str, key: str) -> UncertainParameter:
    if not isinstance(value, dict):
        raise BadInputError("expected an object", source=source, key=key)
    check_keys(value, ("name", "nominal", "range", "unit", "block"), ("name", "nominal", "range", "unit"), source, key)
    rng = value["range"]
    if not isinstance(rng, list) or len(rng) != 2:
        raise BadInputError("expected [lo, hi]", source=source, key=f"{key}.range")
    try:
        return UncertainParameter(name=str(value["name"]), nominal=_number(value["nominal"], source, f"{key}.nominal"),
                                  lo=_number(rng[0], source, f"{key}.range"), hi=_number(rng[1], source, f"{key}.range"),
                                  unit=str(value["unit"]))
    except BadInputError as exc:
        raise BadInputError(str(exc), source=source, key=key) from None


def plant_from_document(document: dict, source: str) -> UncertainHeadingPlant:
    """The continuous UncertainHeadingPlant of a document, with its cover re-proven."""
    check_schema(document, "uncertain-plant", (1,), source)
    check_keys(document, TOP, TOP, source)
    section = document["continuous"]
    if not isinstance(section, dict):
        raise BadInputError("expected an object", source=source, key="continuous")
    check_keys(section, CONTINUOUS, CONTINUOUS, source, "continuous")
    params = section["parameters"]
    if not isinstance(params, list) or len(params) != 2:
        raise BadInputError("expected the two parameters [k, tau]", source=source, key="continuous.parameters")
    k, tau = (_parameter(p, source, f"continuous.parameters[{i}]") for i, p in enumerate(params))
    delay = section["delay"].get("range") if isinstance(section["delay"], dict) else None
    if not isinstance(delay, list) or len(delay) != 2:
        raise BadInputError("expected {\"range\": [lo, hi], ...}", source=source, key="continuous.delay")
    w = section["weight"]
    if not isinstance(w, dict):
        raise BadInputError("expected an object", source=source, key="continuous.weight")
    check_keys(w, ("form", "b1", "b0", "a1"), ("b1", "b0", "a1"), source, "continuous.weight")
    numbers = {name: _number(w[name], source, f"continuous.weight.{name}") for name in ("b1", "b0", "a1")}
    try:
        weight = ContinuousWeight(**numbers)
    except BadInputError as exc:
        raise BadInputError(str(exc), source=source, key="continuous.weight") from None
    lag = _number(section["neglected_lag"], source, "continuous.neglected_lag")
    creep = _number(section["creep"], source, "continuous.creep")
    lo, hi = (_number(v, source, "continuous.delay.range") for v in delay)
    proof = prove_continuous_cover(weight, Envelope(delay_deviation=hi, neglected_lag=lag, creep=creep))
    if not proof.proven:
        raise BadInputError(f"the weight does not cover its envelope ({proof.status.value}, witness w = {proof.witness})",
                            source=source, key="continuous.weight")
    try:
        return UncertainHeadingPlant(k=k, tau=tau, delay_lo=lo, delay_hi=hi, neglected_lag=lag, creep=creep,
                                     weight=weight, cover=proof)
    except BadInputError as exc:
        raise BadInputError(str(exc), source=source, key="continuous") from None


def load_uncertain_plant(path: str | Path) -> UncertainHeadingPlant:
    """``plant_from_document`` of a JSON file."""
    return plant_from_document(load_json(path), str(path))
