"""robust-pi/controller@1: a discrete state-space heading controller (e.g. the full-order D-K one).

Fields: ``schema``, ``kind`` "state-space", ``dt`` (s, the control period), ``A``, ``B``, ``C``, ``D``
(lists of rows; x_{k+1} = A x_k + B e_k, value_k = C x_k + D e_k), ``input`` "e" (heading error
e = measured yaw − set heading, rad), ``output`` "value" (rad/s; yaw-rate correction = −value, the
sign convention of the firmware PI, docs/firmware.md §conventions), ``order``, ``mu_peak`` (verified grid μ upper
bound, optional), ``provenance`` (free mapping of strings/numbers: method, scenario, formulation,
seed, tool version, notes), ``continuous`` (optional: {``A``, ``B``, ``C``, ``D``, ``discretisation``
"tustin"}, the continuous controller K_c(s) from e to value whose Tustin discretisation at ``dt``,
s = (2/dt)(z − 1)/(z + 1), is the discrete one: its w-plane image, ``robust_pi.fullorder.wplane``).
Deterministic: ``dumps_json`` (sorted keys, float reprs), no timestamps.
``read_controller`` validates a document and raises ``BadInputError`` naming the file and key.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from robust_pi import __version__ as TOOL_VERSION
from robust_pi.errors import BadInputError
from robust_pi.io.atomic import atomic_write_json
from robust_pi.io.jsonio import check_keys, check_schema, load_json, real_matrix

SCHEMA = "robust-pi/controller@1"
KEYS = ("schema", "kind", "dt", "A", "B", "C", "D", "input", "output", "order", "mu_peak", "provenance", "continuous")
CONTINUOUS_KEYS = ("A", "B", "C", "D", "discretisation")


def controller_document(A, B, C, D, *, dt: float, mu_peak: float | None = None, provenance: dict | None = None,
                        continuous=None) -> dict:
    """The JSON document of the controller e → value (shapes checked: SISO, A square); ``continuous``:
    optional (Ac, Bc, Cc, Dc) of the same order, the continuous controller whose Tustin map is (A, B, C, D)."""
    A, B, C, D = _siso(A, B, C, D)
    n = A.shape[0]
    if not (dt > 0 and np.isfinite(dt)):
        raise BadInputError(f"dt must be a positive period, got {dt!r}", key="dt")
    doc = {"schema": SCHEMA, "kind": "state-space", "dt": float(dt), "input": "e", "output": "value",
           "A": A.tolist(), "B": B.tolist(), "C": C.tolist(), "D": D.tolist(), "order": int(n),
           "provenance": {"tool_version": TOOL_VERSION, **(provenance or {})}}
    if mu_peak is not None:
        doc["mu_peak"] = float(mu_peak)
    if continuous is not None:
        Ac, Bc, Cc, Dc = _siso(*continuous)
        if Ac.shape[0] != n:
            raise BadInputError(f"the continuous controller has order {Ac.shape[0]}, the discrete one {n}",
                                key="continuous.A")
        doc["continuous"] = {"A": Ac.tolist(), "B": Bc.tolist(), "C": Cc.tolist(), "D": Dc.tolist(),
                             "discretisation": "tustin"}
    return doc


def _siso(A, B, C, D):
    A, B, C, D = (np.atleast_2d(np.asarray(x, dtype=float)) if np.size(x) else np.zeros((0, 0)) for x in (A, B, C, D))
    n = A.shape[0]
    B, C = B.reshape(n, 1), C.reshape(1, n)
    if A.shape != (n, n) or D.shape != (1, 1) or not all(np.all(np.isfinite(x)) for x in (A, B, C, D)):
        raise BadInputError("controller matrices must be finite with A n x n, B n x 1, C 1 x n, D 1 x 1", key="A")
    return A, B, C, D


def write_controller(path: str | Path, document: dict) -> Path:
    return atomic_write_json(path, document)


def read_controller(path: str | Path) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]:
    """(A, B, C, D, dt) of a robust-pi/controller@1 file; ``BadInputError`` naming file and key."""
    return parse_controller(load_json(path), str(path))


def parse_controller(doc, source: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]:
    """(A, B, C, D, dt) of a loaded robust-pi/controller@1 document; ``BadInputError`` naming ``source`` and key."""
    check_schema(doc, "controller", (1,), source)
    check_keys(doc, KEYS, ("schema", "kind", "dt", "A", "B", "C", "D"), source)
    if doc["kind"] != "state-space":
        raise BadInputError(f"unknown controller kind {doc['kind']!r}", source=source, key="kind")
    dt = doc["dt"]
    if isinstance(dt, bool) or not isinstance(dt, (int, float)) or not dt > 0:
        raise BadInputError("dt must be a positive number", source=source, key="dt")
    A, B, C, D = _matrices(doc, source, "")
    if "continuous" in doc:
        _continuous(doc["continuous"], A.shape[0], source)
    return A, B, C, D, float(dt)


def _matrices(doc: dict, source: str, prefix: str, n: int | None = None):
    """A, B, C, D of ``doc`` with consistent SISO shapes (order ``n`` when given)."""
    mats = [real_matrix(doc[k], source, prefix + k, allow_empty=True) for k in ("A", "B", "C", "D")]
    n = mats[0].shape[0] if n is None else n
    shapes = {"A": (n, n), "B": (n, 1), "C": (1, n), "D": (1, 1)}
    for key, m in zip("ABCD", mats):
        if m.shape != shapes[key] and not (m.size == 0 == n * shapes[key][1] * shapes[key][0]):
            raise BadInputError(f"{key} must be {shapes[key][0]} x {shapes[key][1]}, got {m.shape}",
                                source=source, key=prefix + key)
    return tuple(m.reshape(shapes[k]) for k, m in zip("ABCD", mats))


def _continuous(value, n: int, source: str) -> None:
    """Validate ``continuous``: an object with A..D of the discrete controller's order n, discretisation "tustin"."""
    if not isinstance(value, dict):
        raise BadInputError(f"expected an object, got {type(value).__name__}", source=source, key="continuous")
    check_keys(value, CONTINUOUS_KEYS, ("A", "B", "C", "D", "discretisation"), source, "continuous")
    if value["discretisation"] != "tustin":
        raise BadInputError(f"expected 'tustin', got {value['discretisation']!r}", source=source,
                            key="continuous.discretisation")
    _matrices(value, source, "continuous.", n)
