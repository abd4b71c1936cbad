"""The performance level recorded with a gains file: what ``robust-pi certify`` designs the loop at.

``tune`` writes gains.json next to the certificate it names (key ``certificate``), and that
certificate records the level alpha of the loop it proves (system.source.performance_level; the
weight is alpha x the formulation's W_p; a maximised level differs from 1). The level applies to
the gains only if that certificate is about the same scenario and formulation (sha256 of the
files) and, when it names its gains (system.controller), the same Kp, Ki. Otherwise the
formulation's own weight is used (alpha None here), and the words say why.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from robust_pi.certificate.files import read_certificate
from robust_pi.io.jsonio import load_json


@dataclass(frozen=True, kw_only=True)
class RecordedLevel:
    value: float | None     # None: use the formulation's weight as written
    words: str


def recorded_level(gains_path: Path, kp: float, ki: float, *, scenario_sha256: str,
                   formulation_sha256: str) -> RecordedLevel:
    """The level recorded with ``gains_path`` for these gains, scenario and formulation (see module doc)."""
    name = load_json(gains_path).get("certificate")
    if not isinstance(name, str):
        return _formulations("gains file names no certificate recording a level")
    path = Path(gains_path).parent / name
    if not path.is_file():
        return _formulations(f"the certificate {path} named by the gains file does not exist")
    cert = read_certificate(path)
    source = cert.system.source or {}
    level = source.get("performance_level")
    if level is None:
        return _formulations(f"{path} records no system.source.performance_level")
    other = [what for what, ok in (
        ("scenario", source.get("scenario_sha256") == scenario_sha256),
        ("formulation", source.get("formulation_sha256") == formulation_sha256),
        ("gains", cert.system.controller is None or (cert.system.controller.kp, cert.system.controller.ki) == (kp, ki)),
    ) if not ok]
    if other:
        return _formulations(f"{path} records alpha = {level:g}, but for another {' and '.join(other)}")
    return RecordedLevel(value=float(level), words=f"performance level α = {level:g}, recorded with the gains "
                                                   f"({path}: system.source.performance_level)")


def _formulations(why: str) -> RecordedLevel:
    return RecordedLevel(value=None, words=f"performance level: the formulation's weight as written (α = 1); {why}")
