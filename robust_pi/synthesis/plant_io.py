"""Strict reader of ``robust-pi/plant@1`` files (docs/formats.md §plant) into a ``PartitionedPlant``.

All nine matrices are required (D22 = 0 must be written out: an implicit zero hides
dimension errors); ``dt`` is required and is null (continuous) or the sample time in seconds.
Unknown keys, ragged or non-finite matrices and dimension mismatches are ``BadInputError``s
naming the file and the key.
"""

from __future__ import annotations

from pathlib import Path

from robust_pi.errors import BadInputError
from robust_pi.io.fields import Where, kind_of, positive, string
from robust_pi.io.jsonio import check_keys, check_schema, load_json, real_matrix
from robust_pi.synthesis.plant import MATRICES, PartitionedPlant, check_dimensions

OPTIONAL = ("w_names", "u_names", "z_names", "y_names", "name", "description")


def plant_from_json(document: dict, source: str = "<plant>") -> PartitionedPlant:
    """Validate a parsed plant@1 document and build the plant."""
    check_schema(document, "plant", (1,), source)
    check_keys(document, ("schema", "dt", *MATRICES, *OPTIONAL), ("dt", *MATRICES), source)
    mats = {name: real_matrix(document[name], source, name) for name in MATRICES}
    check_dimensions(mats, source=source)
    dt = _sample_time(document["dt"], source)
    names = {key: _names(document[key], source, key) for key in OPTIONAL[:4] if key in document}
    try:
        return PartitionedPlant(**mats, dt=dt, **names)
    except BadInputError as exc:
        raise BadInputError(str(exc), source=source) from None


def load_plant(path: str | Path) -> PartitionedPlant:
    """Read and validate a plant@1 file."""
    return plant_from_json(load_json(path), str(path))


def _sample_time(value, source: str) -> float | None:
    """null (continuous) or the sample time in seconds (> 0)."""
    where = Where(source=source, path="dt")
    if value is None:
        return None
    try:
        return positive(value, where)
    except BadInputError:
        raise where.error(f"expected null or a positive number of seconds, got {value!r}") from None


def _names(value, source: str, key: str) -> tuple[str, ...]:
    where = Where(source=source, path=key)
    if not isinstance(value, list):
        raise where.error(f"expected a list of strings, got {kind_of(value)}")
    return tuple(string(item, where.at(i), empty=True) for i, item in enumerate(value))
