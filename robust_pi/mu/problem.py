"""Reading a robust-pi/mu-problem@1 file (docs/formats.md §mu-problem) into a validated ``MuProblem``.

``{"schema": "robust-pi/mu-problem@1", "blocks": [...], "matrix": {"re", "im"}}`` or, instead of
``matrix``, ``"system": {"A", "B", "C", "D", "dt"}`` with optional ``"frequencies"`` (rad/s).
Every error is a ``BadInputError`` naming the file and the key path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from robust_pi.errors import BadInputError
from robust_pi.io.jsonio import check_keys, check_schema, complex_matrix, load_json, real_matrix
from robust_pi.mu.blocks import BlockStructure
from robust_pi.mu.system import StateSpace

KIND = "mu-problem"


@dataclass(frozen=True, kw_only=True)
class MuProblem:
    """Exactly one of ``matrix`` and ``system`` is set."""

    structure: BlockStructure
    matrix: np.ndarray | None
    system: StateSpace | None
    frequencies: np.ndarray | None


def load_mu_problem(path: str | Path) -> MuProblem:
    source = str(path)
    return parse_mu_problem(load_json(path), source)


def parse_mu_problem(doc: dict, source: str) -> MuProblem:
    check_schema(doc, KIND, (1,), source)
    check_keys(doc, ("schema", "blocks", "matrix", "system", "frequencies"), ("blocks",), source)
    structure = BlockStructure.from_blk(doc["blocks"], source=source, key="blocks")
    has_matrix, has_system = "matrix" in doc, "system" in doc
    if has_matrix == has_system:
        raise BadInputError("give exactly one of 'matrix' and 'system'", source=source, key="matrix")
    if has_matrix:
        if "frequencies" in doc:
            raise BadInputError("'frequencies' needs a 'system', not a 'matrix'", source=source, key="frequencies")
        matrix = structure.check_matrix(complex_matrix(doc["matrix"], source, "matrix"), source, "matrix")
        return MuProblem(structure=structure, matrix=matrix, system=None, frequencies=None)
    system = _system(doc["system"], source)
    try:
        structure.check_matrix(np.zeros(system.shape), source, "system.D")
    except BadInputError as exc:
        raise BadInputError(f"system has {system.shape[0]} outputs and {system.shape[1]} inputs; {exc}",
                            source=source, key="system") from None
    freqs = _frequencies(doc["frequencies"], source, system) if "frequencies" in doc else None
    return MuProblem(structure=structure, matrix=None, system=system, frequencies=freqs)


def _system(value: object, source: str) -> StateSpace:
    if not isinstance(value, dict):
        raise BadInputError("expected an object with A, B, C, D, dt", source=source, key="system")
    check_keys(value, ("A", "B", "C", "D", "dt"), ("A", "B", "C", "D", "dt"), source, "system")
    mats = {k: real_matrix(value[k], source, f"system.{k}") for k in ("A", "B", "C", "D")}
    dt = value["dt"]
    if dt is not None and (isinstance(dt, bool) or not isinstance(dt, (int, float)) or not math.isfinite(dt) or dt <= 0):
        raise BadInputError(f"dt must be null or a positive number, got {dt!r}", source=source, key="system.dt")
    a, b, c, d = mats["A"], mats["B"], mats["C"], mats["D"]
    n = a.shape[0]
    for key, ok in (("A", a.shape == (n, n)), ("B", b.shape[0] == n), ("C", c.shape[1] == n),
                    ("D", d.shape == (c.shape[0], b.shape[1]))):
        if not ok:
            raise BadInputError(f"inconsistent shapes A{a.shape} B{b.shape} C{c.shape} D{d.shape}",
                                source=source, key=f"system.{key}")
    return StateSpace(a=a, b=b, c=c, d=d, dt=None if dt is None else float(dt))


def _frequencies(value: object, source: str, system: StateSpace) -> np.ndarray:
    if not isinstance(value, list) or not value:
        raise BadInputError("expected a non-empty list of frequencies (rad/s)", source=source, key="frequencies")
    for i, w in enumerate(value):
        if isinstance(w, bool) or not isinstance(w, (int, float)) or not math.isfinite(w) or w < 0:
            raise BadInputError(f"entry [{i}] must be a finite number >= 0, got {w!r}", source=source, key="frequencies")
        if w > system.nyquist:
            raise BadInputError(f"entry [{i}] = {w} exceeds pi/dt = {system.nyquist}", source=source, key="frequencies")
    return np.array(value, dtype=float)
