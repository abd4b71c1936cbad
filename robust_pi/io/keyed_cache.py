"""Side entries of the disk cache: one JSON document per key, found by the key's hash, written atomically.

An entry is ``<prefix>-<first 32 hex digits of sha256(key JSON)>.json`` in a cache folder and holds
{"key": key, ...}. ``load`` returns the document only when the key stored in it equals the key asked
for (a hash collision or a hand-edited file is not an entry of that key); ``store`` never raises for a
folder that cannot be written (nothing is cached then, the caller goes on). What an entry must satisfy
beyond its key (a schema, a re-check of what it stores) is the caller's to decide.
"""

from __future__ import annotations

import json
from pathlib import Path

from robust_pi.io.atomic import atomic_write_text, dumps_json
from robust_pi.io.digest import sha256_bytes


def entry_path(folder: Path, prefix: str, key: dict) -> Path:
    """``folder / <prefix>-<first 32 hex digits of sha256(dumps_json(key))>.json``."""
    return Path(folder) / f"{prefix}-{sha256_bytes(dumps_json(key).encode())[:32]}.json"


def store(folder: Path, prefix: str, key: dict, body: dict) -> Path | None:
    """Write {"key": key, **body} atomically (a crash leaves the old entry or none); None if not writable."""
    path = entry_path(folder, prefix, key)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        return atomic_write_text(path, dumps_json({"key": key, **body}))
    except OSError:
        return None


def load(folder: Path, prefix: str, key: dict) -> dict | None:
    """The stored document of ``key``, or None (no entry, unreadable or not JSON, or another key inside)."""
    try:
        doc = json.loads(entry_path(folder, prefix, key).read_text())
    except (OSError, ValueError):
        return None
    return doc if isinstance(doc, dict) and doc.get("key") == key else None
