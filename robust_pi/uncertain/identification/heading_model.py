"""The ``robust-pi/heading-model@1`` document: a heading plant identified from a log (docs/identify.md).

``{"schema": "robust-pi/heading-model@1", "k": {"nominal", "range"}, "tau_s": {...},
"delay_s": {...}, "period_s", "residual", "source": {"log", "sha256", "runs"}}``, plus optional
provenance (``scenario``, ``fits``, ``amplitude``, ``linear_regime``) that is not read back. k is
dimensionless (yaw rate per yaw-rate correction), tau and the delay in seconds, the residual the
largest relative RMS yaw-rate misfit of a run against its own fit (log_fit.py, log_identify.py).

``uncertain_plant`` turns a model into the tuner's uncertain plant: the ranges as the real
parameters k, tau and the delay range, and the unmodelled-dynamics weight W_m of cover.py with
class misfit c = the smallest of identify.CREEPS at or above the log's residual and no extra
neglected lag (the fitted tau already holds the robot's own lags). W_m is proven to cover that
envelope (cover.py); that the envelope holds the robot rests on the log's residual being an RMS
misfit over the log's excitation -- evidence, not proof (no membership check of a measured
frequency response, unlike identify.calibrate on the slip plant).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from robust_pi.errors import BadInputError
from robust_pi.io.digest import sha256_file
from robust_pi.io.jsonio import check_keys, check_schema, load_json
from robust_pi.uncertain.identification.fits import LOWER, UPPER, RunFit
from robust_pi.uncertain.plant.discrete import discretise

SCHEMA = "robust-pi/heading-model@1"
REQUIRED = ("schema", "k", "tau_s", "delay_s", "period_s", "residual", "source")
OPTIONAL = ("scenario", "fits", "amplitude", "linear_regime", "notes")


@dataclass(frozen=True, kw_only=True)
class Range:
    nominal: float
    lo: float
    hi: float

    def document(self) -> dict:
        return {"nominal": self.nominal, "range": [self.lo, self.hi]}


@dataclass(frozen=True, kw_only=True)
class HeadingModel:
    k: Range
    tau: Range
    delay: Range
    period: float
    residual: float
    log: str
    sha256: str
    runs: int
    path: str = ""
    file_sha256: str = ""

    # attributes identify.plant_with reads (the IdentifiedRanges interface)
    @property
    def nominal(self) -> RunFit:
        return RunFit(k=self.k.nominal, tau=self.tau.nominal, delay=self.delay.nominal, residual=self.residual)

    @property
    def ranges(self) -> dict[str, tuple[float, float]]:
        return {"k": (self.k.lo, self.k.hi), "tau": (self.tau.lo, self.tau.hi), "delay": (self.delay.lo, self.delay.hi)}


def model_document(model: HeadingModel, **provenance) -> dict:
    """The JSON document of a model (module docstring); ``provenance`` keys from OPTIONAL."""
    unknown = set(provenance) - set(OPTIONAL)
    if unknown:
        raise ValueError(f"unknown provenance keys {sorted(unknown)}")
    return {"schema": SCHEMA, "k": model.k.document(), "tau_s": model.tau.document(), "delay_s": model.delay.document(),
            "period_s": model.period, "residual": model.residual,
            "source": {"log": model.log, "sha256": model.sha256, "runs": model.runs}, **provenance}


def _number(value, source: str, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise BadInputError(f"expected a finite number, got {value!r}", source=source, key=key)
    return float(value)


def _range(value, source: str, key: str, lower: float, upper: float) -> Range:
    if not isinstance(value, dict):
        raise BadInputError("expected {\"nominal\": x, \"range\": [lo, hi]}", source=source, key=key)
    check_keys(value, ("nominal", "range"), ("nominal", "range"), source, key)
    rng = value["range"]
    if not isinstance(rng, list) or len(rng) != 2:
        raise BadInputError("expected [lo, hi]", source=source, key=f"{key}.range")
    nominal = _number(value["nominal"], source, f"{key}.nominal")
    lo, hi = (_number(v, source, f"{key}.range") for v in rng)
    if not lower <= lo <= nominal <= hi <= upper:
        raise BadInputError(f"need {lower:g} <= lo <= nominal <= hi <= {upper:g}, got lo = {lo:g}, nominal = "
                            f"{nominal:g}, hi = {hi:g}", source=source, key=key)
    return Range(nominal=nominal, lo=lo, hi=hi)


def model_from_document(document: dict, source: str) -> HeadingModel:
    """Validate a heading-model@1 document (every key named on error)."""
    check_schema(document, "heading-model", (1,), source)
    check_keys(document, REQUIRED + OPTIONAL, REQUIRED, source)
    src = document["source"]
    if not isinstance(src, dict):
        raise BadInputError("expected {\"log\", \"sha256\", \"runs\"}", source=source, key="source")
    check_keys(src, ("log", "sha256", "runs"), ("log", "sha256", "runs"), source, "source")
    sha = src["sha256"]
    if not isinstance(sha, str) or len(sha) != 64 or any(c not in "0123456789abcdef" for c in sha):
        raise BadInputError("expected 64 lower-case hex digits", source=source, key="source.sha256")
    runs = src["runs"]
    if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
        raise BadInputError(f"expected a positive integer, got {runs!r}", source=source, key="source.runs")
    if not isinstance(src["log"], str):
        raise BadInputError("expected the log's path (a string)", source=source, key="source.log")
    period = _number(document["period_s"], source, "period_s")
    residual = _number(document["residual"], source, "residual")
    if period <= 0:
        raise BadInputError(f"expected > 0, got {period:g}", source=source, key="period_s")
    if residual < 0:
        raise BadInputError(f"expected >= 0, got {residual:g}", source=source, key="residual")
    return HeadingModel(k=_range(document["k"], source, "k", 1e-9, math.inf),
                        tau=_range(document["tau_s"], source, "tau_s", LOWER[0], UPPER[0]),
                        delay=_range(document["delay_s"], source, "delay_s", LOWER[1], UPPER[1]),
                        period=period, residual=residual, log=src["log"], sha256=sha, runs=runs)


def load_heading_model(path: str | Path) -> HeadingModel:
    """``model_from_document`` of a file, remembering its path and sha256."""
    from dataclasses import replace

    model = model_from_document(load_json(path), str(path))
    return replace(model, path=str(path), file_sha256=sha256_file(path))


@dataclass(frozen=True, kw_only=True)
class _Ranges:
    """The slice of identify.IdentifiedRanges that identify.plant_with reads."""

    nominal: RunFit
    k: tuple[float, float]
    tau: tuple[float, float]
    delay: tuple[float, float]


def class_misfit(model: HeadingModel, source: str) -> float:
    """c of W_m: the smallest of identify.CREEPS >= the log's residual (module docstring)."""
    from robust_pi.uncertain.identification.identify import CREEPS

    fitting = [c for c in CREEPS if c >= model.residual]
    if not fitting:
        raise BadInputError(f"fit residual {model.residual:.3g} exceeds the largest class misfit the weight "
                            f"covers ({max(CREEPS)}): the first-order class does not describe this log",
                            source=source, key="residual")
    return float(min(fitting))


def uncertain_plant(model: HeadingModel, scenario):
    """(continuous UncertainHeadingPlant, c) of a model at the scenario's control period (module docstring)."""
    from robust_pi.uncertain.identification.identify import plant_with

    source = model.path or "heading model"
    period = scenario.firmware.control_period.value
    if abs(model.period - period) > 1e-9 * period:
        raise BadInputError(f"identified at a control period of {model.period * 1e3:g} ms, the scenario runs at "
                            f"{period * 1e3:g} ms", source=source, key="period_s")
    r = model.ranges
    creep = class_misfit(model, source)
    return plant_with(_Ranges(nominal=model.nominal, k=r["k"], tau=r["tau"], delay=r["delay"]), creep, 0.0), creep


def evidence(model: HeadingModel, creep: float) -> dict:
    """What the uncertainty set rests on, for the certificate: the log (path, sha256) and the fit."""
    return {"source": "log", "log": model.log, "log_sha256": model.sha256, "runs": model.runs,
            "heading_model": model.path, "heading_model_sha256": model.file_sha256,
            "plants": model.runs, "in_set": model.runs, "random_draws": 0, "corners": [], "left_out": [],
            "residual": model.residual, "class_misfit": creep, "neglected_lag": 0.0,
            "ranges": {"k": list(model.ranges["k"]), "tau": list(model.ranges["tau"]),
                       "delay": list(model.ranges["delay"])}}


def discrete_with_evidence(model: HeadingModel, scenario) -> tuple[object, dict]:
    """(discrete uncertain plant at the scenario's period, evidence): what tune --plant designs on."""
    plant, creep = uncertain_plant(model, scenario)
    return discretise(plant, scenario.firmware.control_period.value), evidence(model, creep)
