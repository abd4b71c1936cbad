"""Reading robust-pi JSON files: schema tags, real and complex matrices, unknown keys.

Every JSON file carries ``"schema": "robust-pi/<kind>@<version>"``. A real matrix is a list of
equal-length lists of finite numbers; a complex matrix is ``{"re": [[...]], "im": [[...]]}``
(docs/formats.md §conventions). Every error names the file and the key path.

Python's ``json`` module accepts three things RFC 8259 does not: the literals ``NaN``,
``Infinity`` and ``-Infinity``, numbers that overflow to infinity (``1e309``), and an object that
names a key twice (the last value silently wins). ``load_json`` refuses all of them, naming the
key path, so no loader ever sees a non-finite number or a value the user did not mean.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from robust_pi.errors import BadInputError
from robust_pi.io.fields import Where, keys


def load_json(path: str | Path) -> dict:
    """Parse a JSON object from ``path``: syntax errors, text that is not UTF-8, NaN/Infinity and
    repeated keys become ``BadInputError`` (module docstring)."""
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise BadInputError(f"cannot read file ({exc.strerror})", source=source) from None
    except UnicodeDecodeError as exc:
        raise BadInputError(f"not UTF-8 text (byte {exc.start})", source=source) from None
    try:
        document = json.loads(text, object_pairs_hook=_Object)
        if not isinstance(document, dict):
            raise BadInputError("expected a JSON object at the top level", source=source)
        return _strict(document, source, "")
    except json.JSONDecodeError as exc:
        raise BadInputError(f"invalid JSON at line {exc.lineno} column {exc.colno}: {exc.msg}", source=source) from None
    except RecursionError:
        raise BadInputError("JSON nested too deeply", source=source) from None


class _Object(dict):
    """A parsed JSON object that remembers the first key it was given more than once."""

    def __init__(self, pairs: list[tuple[str, Any]]):
        super().__init__(pairs)
        self.repeated = None
        if len(self) < len(pairs):
            names = [k for k, _ in pairs]
            self.repeated = next(k for i, k in enumerate(names) if k in names[:i])


def _strict(value: Any, source: str, path: str) -> Any:
    """Plain dicts and lists again; a repeated key or a non-finite number is an error at its key path."""
    if isinstance(value, _Object):
        if value.repeated is not None:
            raise BadInputError("key given more than once", source=source, key=_join(path, value.repeated))
        return {k: _strict(v, source, _join(path, k)) for k, v in value.items()}
    if isinstance(value, list):
        return [_strict(v, source, f"{path}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, float) and not math.isfinite(value):
        raise BadInputError(f"{value} is not finite: NaN, Infinity and numbers beyond 1.8e308 are not JSON numbers",
                            source=source, key=path or None)
    return value


def check_schema(document: dict, kind: str, versions: Iterable[int], source: str) -> int:
    """Check ``document["schema"] == "robust-pi/<kind>@<v>"`` for a supported v; returns v."""
    tag = document.get("schema")
    if not isinstance(tag, str) or not tag.startswith(f"robust-pi/{kind}@"):
        raise BadInputError(f"expected 'robust-pi/{kind}@N', got {tag!r}", source=source, key="schema")
    version_text = tag.rsplit("@", 1)[1]
    supported = sorted(versions)
    if not version_text.isdigit() or int(version_text) not in supported:
        raise BadInputError(f"unknown schema version {version_text!r}; supported: {supported}", source=source, key="schema")
    return int(version_text)


def check_keys(mapping: dict, allowed: Iterable[str], required: Iterable[str], source: str, path: str = "") -> None:
    """Unknown keys and missing required keys are errors naming the key path (``fields.keys``)."""
    keys(mapping, allowed, required, Where(source=source, path=path))


def real_matrix(value: Any, source: str, key: str, *, allow_empty: bool = False) -> np.ndarray:
    """A finite real matrix from a list of equal-length lists of numbers."""
    if not isinstance(value, list) or not all(isinstance(row, list) for row in value):
        raise BadInputError("expected a matrix (list of lists of numbers)", source=source, key=key)
    widths = {len(row) for row in value}
    if len(widths) > 1:
        raise BadInputError(f"ragged matrix: row lengths {sorted(widths)}", source=source, key=key)
    for i, row in enumerate(value):
        for j, entry in enumerate(row):
            if isinstance(entry, bool) or not isinstance(entry, (int, float)):
                raise BadInputError(f"entry [{i}][{j}] is {type(entry).__name__}, expected a number", source=source, key=key)
            if not math.isfinite(entry):
                raise BadInputError(f"entry [{i}][{j}] is not finite", source=source, key=key)
    matrix = np.array(value, dtype=float).reshape(len(value), widths.pop() if widths else 0)
    if matrix.size == 0 and not allow_empty:
        raise BadInputError("empty matrix", source=source, key=key)
    return matrix


def complex_matrix(value: Any, source: str, key: str) -> np.ndarray:
    """A finite complex matrix from ``{"re": [[...]], "im": [[...]]}`` (or a real matrix)."""
    if isinstance(value, list):
        return real_matrix(value, source, key).astype(complex)
    if not isinstance(value, dict):
        raise BadInputError('expected {"re": [[...]], "im": [[...]]} or a real matrix', source=source, key=key)
    check_keys(value, ("re", "im"), ("re", "im"), source, key)
    re = real_matrix(value["re"], source, f"{key}.re")
    im = real_matrix(value["im"], source, f"{key}.im")
    if re.shape != im.shape:
        raise BadInputError(f"re has shape {re.shape} but im has shape {im.shape}", source=source, key=key)
    return re + 1j * im


def complex_to_json(matrix: np.ndarray) -> dict:
    """Inverse of ``complex_matrix``."""
    matrix = np.atleast_2d(np.asarray(matrix, dtype=complex))
    return {"re": matrix.real.tolist(), "im": matrix.imag.tolist()}


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key
