"""Reading and writing certificate files (atomic write; strict read)."""

from __future__ import annotations

import os
from pathlib import Path

from robust_pi.certificate.model import Certificate
from robust_pi.certificate.check.schema import certificate_from_json, certificate_to_json
from robust_pi.io.atomic import atomic_write_json
from robust_pi.io.jsonio import load_json


def write_certificate(path: str | os.PathLike, cert: Certificate) -> Path:
    """Write ``cert`` as robust-pi/certificate@1 JSON, atomically."""
    return atomic_write_json(path, certificate_to_json(cert))


def read_certificate(path: str | os.PathLike) -> Certificate:
    """Read and strictly validate a certificate file (BadInputError naming the file and key)."""
    return certificate_from_json(load_json(path), str(path))
