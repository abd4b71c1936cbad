"""Persistent on-disk cache of the full-order D-K heading controller (``robust-pi/dk-cache@1``).

The full-order design (robust_pi.fullorder.iteration, after the structured PI of the first D
step, robust_pi.tuning.pipeline.design_problem) is deterministic in its inputs and takes of the
order of a minute: the discrete generalised plant G (state-space matrices and sample time, which
carry the identified plant, the weights and the performance level), the design frequency grid,
the formulation file (its [solver] and [full_order] options, by sha256), the seed, the package
version and the source of the packages that compute it (``CODE_PACKAGES``). The key holds a
sha256 of each; an entry stores the controller@1 document (robust_pi.export.controller) under
``$ROBUST_PI_CACHE`` (default ``~/.cache/robust-pi``, as robust_pi.uncertain.cache), written
atomically, both by ``robust-pi tune`` with a full-order formulation and by ``robust-pi compare``
when it designs the controller itself.

Nothing read back is trusted blindly: the key must match field by field, the document must be a
valid controller@1 at G's sample time, and the closed loop F_l(G, K) must be stable (spectral
radius < 1, recomputed). Any mismatch or unreadable entry means "recompute and overwrite", never an
error. A cached controller is a design, not a proof: the certificate is ``robust-pi tune``'s.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from robust_pi.io import keyed_cache
from robust_pi.io.digest import sha256_bytes, sources_sha256

SCHEMA = "robust-pi/dk-cache@1"
#: packages whose code decides the design from G (G itself is hashed, so the plant's packages are not)
CODE_PACKAGES = ("fullorder", "tuning", "mu")


def code_sha256() -> str:
    """sha256 over the relative paths and bytes of every .py file of ``CODE_PACKAGES``."""
    return sources_sha256(CODE_PACKAGES)


def _array_sha256(*arrays) -> str:
    """sha256 over each array's shape and float64 bytes (C order), NUL-separated."""
    parts = []
    for a in arrays:
        a = np.ascontiguousarray(np.asarray(a, dtype=float))
        parts.append(repr(a.shape).encode() + b"\0" + a.tobytes() + b"\0")
    return sha256_bytes(b"".join(parts))


def cache_key(problem, *, formulation_sha256: str, seed: int) -> dict:
    """The key of the design of ``problem`` (a pipeline.TuneProblem, before design_problem)."""
    from robust_pi import __version__

    g = problem.gp.system
    return {"plant_sha256": _array_sha256(g.A, g.B, g.C, g.D), "period": float(problem.gp.period),
            "grid_sha256": _array_sha256(problem.omega), "level": float(problem.level),
            "formulation_sha256": formulation_sha256, "seed": int(seed), "version": __version__,
            "code_sha256": code_sha256()}


def cache_dir() -> Path:
    from robust_pi.uncertain.cache import cache_dir as plant_cache_dir

    return plant_cache_dir()


#: the entries' file-name prefix in the cache folder (robust_pi.io.keyed_cache)
PREFIX = "dk"


def entry_path(key: dict) -> Path:
    """``dk-<first 32 hex digits of sha256(key JSON)>.json`` in the cache folder."""
    return keyed_cache.entry_path(cache_dir(), PREFIX, key)


def store(key: dict, controller: dict) -> Path | None:
    """Write the entry atomically; None (nothing cached, nothing raised) when the folder is not writable."""
    return keyed_cache.store(cache_dir(), PREFIX, key, {"schema": SCHEMA, "controller": controller})


@dataclass(frozen=True, kw_only=True)
class CachedController:
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    document: dict        #: the controller@1 document
    path: Path


def load(key: dict, problem) -> CachedController | None:
    """The entry of ``key`` if it exists and passes the checks of the module docstring, else None."""
    entry = keyed_cache.load(cache_dir(), PREFIX, key)
    if entry is None or entry.get("schema") != SCHEMA:
        return None
    try:
        return _validated(entry["controller"], entry_path(key), problem)
    except Exception:  # noqa: BLE001 -- any failure to validate means recompute (module docstring)
        return None


def _validated(document: dict, path: Path, problem) -> CachedController | None:
    import control

    from robust_pi.export.controller import parse_controller
    from robust_pi.tuning.genplant import lower_lft

    A, B, C, D, dt = parse_controller(document, str(path))
    if dt != problem.gp.period:
        return None
    cl = lower_lft(problem.gp.system, control.ss(A, B, -C, -D, dt), n_meas=1, n_ctrl=1)
    if not np.max(np.abs(np.linalg.eigvals(np.asarray(cl.A, dtype=float)))) < 1.0:
        return None
    return CachedController(A=A, B=B, C=C, D=D, document=document, path=path)
