"""Persistent on-disk cache of the identified uncertain heading plant (identification + proofs).

Identification on the nonlinear slip plant, the weight calibration and the rigorous sampled-data
cover proof of the discrete weight take tens of seconds but are deterministic in (scenario file,
runs, seed, control period, package version, source of robust_pi.model/scenario/uncertain). The result is stored as one JSON document
(``robust-pi/plant-cache@1``: the key and the ``robust-pi/uncertain-plant@1`` document of
summary.py) under ``$ROBUST_PI_CACHE`` (default ``~/.cache/robust-pi``), written atomically.

Nothing read back is trusted blindly. On load: the key must match field by field; the continuous
weight's cover is re-proven exactly (plant_file.plant_from_document, cover.py); the discrete
plant is rebuilt from the continuous one with the stored W_d and delay samples, its envelope cover
on [0, pi/Tc] is re-proven (arb bisection) and its sampled-data grid ratio recomputed, and both
must equal the stored ones (status, pieces, ratio to 1e-12 relative), as must the derived pole
and c interpolation and the proof's region text. Only the rigorous sampled-data claim itself
(sampled_proof.py, the slow part) is taken from the file, and only when its status is not
REFUTED and everything it is about matched. Any mismatch, parse error or corrupt file means
"recompute" (the entry is then overwritten), never an error.

The package ships entries for its default scenario and formulations (``SHIPPED_DIR``, written by
``python -m robust_pi.uncertain.ship``), so a first run on a fresh machine skips identification;
they are validated exactly as above and used only when the key, source hash included, matches.
"""

from __future__ import annotations

import dataclasses
import enum
import json
import math
import os
from pathlib import Path

from robust_pi.io.atomic import atomic_write_text, dumps_json
from robust_pi.io.digest import sha256_bytes, sources_sha256

SCHEMA = "robust-pi/plant-cache@1"


class CacheUse(str, enum.Enum):
    HIT = "hit"            # loaded and validated
    SHIPPED = "shipped"    # loaded from the package's own entries (robust_pi/data/plants/) and validated
    MISS = "miss"          # no entry: computed and stored
    REJECTED = "rejected"  # an entry existed but failed validation: recomputed and overwritten


def cache_dir() -> Path:
    """``$ROBUST_PI_CACHE`` if set, else ``~/.cache/robust-pi``."""
    env = os.environ.get("ROBUST_PI_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "robust-pi"


#: the packages whose code decides the identified plant; their source is hashed into the key so
#: that an edit during development (same version number) does not reuse a stale entry
CODE_PACKAGES = ("model", "scenario", "uncertain")


def code_sha256() -> str:
    """sha256 over the relative paths and bytes of every .py file of ``CODE_PACKAGES`` (``io.digest``)."""
    return sources_sha256(CODE_PACKAGES)


def cache_key(*, scenario_sha256: str, runs: int, seed: int, period: float, corners: bool = False) -> dict:
    from robust_pi import __version__

    return {"scenario_sha256": scenario_sha256, "runs": int(runs), "seed": int(seed), "corners": bool(corners),
            "period": float(period),
            "version": __version__, "code_sha256": code_sha256()}


def entry_name(key: dict) -> str:
    """``plant-<first 32 hex digits of sha256(key JSON)>.json``."""
    return f"plant-{sha256_bytes(dumps_json(key).encode())[:32]}.json"


def entry_path(key: dict) -> Path:
    return cache_dir() / entry_name(key)


#: entries identified when the package was built, for its shipped scenarios and formulations; read
#: only, validated like the user's cache, and used only when their key (with the source hash of
#: CODE_PACKAGES) matches exactly, so an edited package never reads a stale one
SHIPPED_DIR = Path(__file__).resolve().parents[1] / "data" / "plants"


def store(key: dict, document: dict) -> Path:
    """Write the entry atomically (a crash leaves the old entry or none, never half a file)."""
    path = entry_path(key)
    path.parent.mkdir(parents=True, exist_ok=True)
    return atomic_write_text(path, dumps_json({"schema": SCHEMA, "key": key, "plant": document}))


def load(key: dict):
    """(discrete plant, CacheUse.HIT | SHIPPED, evidence) if a valid entry exists in the user's cache
    or among the package's shipped entries; (None, MISS | REJECTED, None) otherwise.

    ``evidence`` is the entry's ``identification.evidence`` (summary.identification_evidence):
    descriptive, taken from the entry whose key matched.
    """
    disc, use, evidence = _load_entry(entry_path(key), key, CacheUse.HIT)
    if disc is None and (SHIPPED_DIR / entry_name(key)).exists():
        shipped = _load_entry(SHIPPED_DIR / entry_name(key), key, CacheUse.SHIPPED)
        if shipped[0] is not None:
            return shipped
    return disc, use, evidence


def _load_entry(path: Path, key: dict, found: CacheUse):
    if not path.exists():
        return None, CacheUse.MISS, None
    try:
        doc = json.loads(path.read_text())
        if doc.get("schema") != SCHEMA or doc.get("key") != key:
            return None, CacheUse.REJECTED, None
        disc = discrete_from_document(doc["plant"], str(path), key["period"])
        return disc, found, doc["plant"]["identification"]["evidence"]
    except Exception:  # noqa: BLE001 -- any failure to validate means recompute (module docstring)
        return None, CacheUse.REJECTED, None


class _Mismatch(Exception):
    pass


def _same(a, b, what: str) -> None:
    if a != b:
        raise _Mismatch(f"{what}: stored {b!r}, recomputed {a!r}")


def discrete_from_document(document: dict, source: str, period: float):
    """The discrete plant of an uncertain-plant@1 document, validated as in the module docstring."""
    from robust_pi.uncertain.weighting.cover import CoverPiece, CoverStatus
    from robust_pi.uncertain.weighting.design import discrete_envelope, prove_discrete_cover, sampled_errors
    from robust_pi.uncertain.plant.discrete import discretise
    from robust_pi.uncertain.plant_file import plant_from_document
    from robust_pi.uncertain.proofs.sampled_claim import region
    from robust_pi.uncertain.summary import cover_summary, discrete_summary
    from robust_pi.uncertain.weighting.weights import DiscreteWeight

    plant = plant_from_document(document, source)          # continuous cover re-proven (exact)
    _same(cover_summary(plant.cover)["status"], document["continuous"]["cover"]["status"], "continuous cover")
    stored = document["discrete"]
    w = stored["weight"]
    _same(float(w["dt"]), float(period), "control period")
    weight = DiscreteWeight(num=tuple(float(v) for v in w["num"]), den=tuple(float(v) for v in w["den"]), dt=period)
    draft = discretise(plant, period, weight=weight, delay_samples=int(stored["delay_samples"]))
    proof = prove_discrete_cover(weight, discrete_envelope(draft), sampled_errors(draft))
    sc = stored["cover"]
    _same(proof.status.value, sc["status"], "discrete envelope cover status")
    _same([dataclasses.asdict(p) for p in proof.pieces], sc["pieces"], "discrete envelope cover pieces")
    if not math.isclose(proof.sampled_data_ratio, sc["sampled_data_ratio"], rel_tol=1e-12):
        raise _Mismatch("sampled-data grid ratio")
    if sc["sampled_data_status"] == CoverStatus.REFUTED.value:
        raise _Mismatch("a refuted sampled-data claim is never reused")
    if sc["sampled_data_status"] is not None:     # None: no claim stored, none made
        _same(region(draft), sc["sampled_data_region"], "sampled-data region")
        proof = dataclasses.replace(
            proof, sampled_data_status=CoverStatus(sc["sampled_data_status"]),
            sampled_data_pieces=tuple(CoverPiece(**p) for p in sc["sampled_data_pieces"]),
            sampled_data_witness=None, sampled_data_region=sc["sampled_data_region"])
    disc = dataclasses.replace(draft, cover=proof)
    rebuilt = json.loads(dumps_json(discrete_summary(disc)))
    _same(rebuilt, json.loads(dumps_json(stored)), "discrete plant summary")
    return disc


def identified_discrete_plant(scenario, *, scenario_sha256: str, runs: int, seed: int, corners: bool):
    """(discrete plant at the scenario's control period, CacheUse, evidence): from the cache, or identified + stored.

    Cold path: identify_heading_ranges + calibrate (identify.py; the chosen weight's sampled-data
    cover proven there) and the entry written; warm path: ``load`` (validated, module docstring).
    """
    from robust_pi.errors import BadInputError
    from robust_pi.uncertain.identification.identify import calibrate, identify_heading_ranges
    from robust_pi.uncertain.summary import identification_document

    period = float(scenario.firmware.control_period.value)
    key = cache_key(scenario_sha256=scenario_sha256, runs=runs, seed=seed, period=period, corners=corners)
    disc, use, evidence = load(key)
    if disc is not None:
        return disc, use, evidence
    ranges = identify_heading_ranges(scenario, runs=runs, seed=seed, corners=corners)
    if abs(period - ranges.frequency.Tc) > 1e-12:
        raise BadInputError(f"ranges identified at Tc = {ranges.frequency.Tc} s, scenario has {period} s",
                            key="firmware.control_period")
    calibration = calibrate(ranges)
    document = identification_document(ranges, calibration)
    try:
        store(key, document)
    except OSError:
        pass  # an unwritable cache directory only costs time next run
    return calibration.discrete, use, json.loads(dumps_json(document["identification"]["evidence"]))
