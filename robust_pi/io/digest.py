"""SHA-256 digests of input files: what provenance fields (``*_sha256``) and caches record."""

from __future__ import annotations

import hashlib
from functools import lru_cache
from pathlib import Path

from robust_pi.errors import BadInputError


def sha256_bytes(data: bytes) -> str:
    """Hex SHA-256 of ``data``."""
    return hashlib.sha256(data).hexdigest()


def sha256_file(path: str | Path) -> str:
    """Hex SHA-256 of a file's bytes; an unreadable file is ``BadInputError`` naming it."""
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise BadInputError(f"cannot read file ({exc.strerror})", source=str(path)) from None
    return sha256_bytes(data)


@lru_cache(maxsize=1)
def package_digest() -> str:
    """SHA-256 over the package version and every file of the installed package (sources and
    shipped data such as the identified plants; no byte-code), by sorted relative path: what
    keys a checkpoint to the code that computed it."""
    import robust_pi

    root = Path(robust_pi.__file__).parent
    parts = [robust_pi.__version__.encode()]
    for path in sorted(p for p in root.rglob("*") if p.is_file() and "__pycache__" not in p.parts):
        parts += [path.relative_to(root).as_posix().encode(), path.read_bytes()]
    return sha256_bytes(b"\0".join(parts))


def sources_sha256(packages: tuple[str, ...]) -> str:
    """Hex SHA-256 over the Python sources of the given robust_pi sub-packages: for every ``.py``
    file (sorted by path within each package, packages in the given order) its path relative to
    the robust_pi folder (POSIX form), a NUL byte, its bytes and a NUL byte. What caches record
    as the code their results were computed with."""
    root = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    for package in packages:
        for path in sorted((root / package).rglob("*.py")):
            digest.update(path.relative_to(root).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()
