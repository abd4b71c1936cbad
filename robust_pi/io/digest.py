"""SHA-256 digests of input files: what provenance fields (``*_sha256``) and caches record."""

from __future__ import annotations

import hashlib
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
