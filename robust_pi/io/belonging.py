"""Do two files belong together? Gains vs the scenario they were tuned for, a certificate vs its gains.

Files written by ``tune`` name what they came from: a gains@1 document's ``provenance.scenario``
and ``provenance.scenario_sha256`` (the scenario's name and the SHA-256 of its file's bytes,
``robust_pi.io.digest.sha256_file``), its ``certificate`` (a file name relative to the gains
file's folder), and a certificate's ``system.controller`` (the Kp, Ki and control period it
proves, docs/formats.md). A verb given two files checks these ties before any work; a tie that
fails is ``BadInputError`` (exit 2) naming both files, unless the user overrides it
(``--allow-mismatch``), in which case the words of the mismatch are returned so the output can
record them. A field that is absent is no tie: hand-written gains without provenance are
accepted.

Gains are compared exactly, as the floats written in the two JSON files (no tolerance: the
certificate is about the loop closed with exactly those numbers).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from robust_pi.errors import BadInputError
from robust_pi.io.jsonio import load_json

OVERRIDE_FLAG = "--allow-mismatch"


@dataclass(frozen=True, kw_only=True)
class ScenarioFile:
    """A scenario file as the gains' provenance names it: path, name (its ``name`` key), sha256."""

    path: Path
    name: str
    sha256: str


def scenario_mismatch(gains_path: str | Path, scenario: ScenarioFile) -> str | None:
    """Words of the mismatch when the gains' provenance names another scenario, else None.

    The sha256 is compared when the provenance records one, otherwise the name; no provenance
    (or neither field) is no tie."""
    document = load_json(gains_path)
    other = other_scenario(document.get("provenance") if isinstance(document, dict) else None, scenario)
    if other is None:
        return None
    return f"gains {gains_path} were tuned for scenario {other}, not {describe_scenario(scenario)}"


def other_scenario(provenance, scenario: ScenarioFile) -> str | None:
    """``"NAME (sha256 DIGEST)"`` when a provenance object names another scenario than ``scenario``,
    else None: the sha256 is compared when it is recorded, otherwise the name; a provenance that is
    not an object, or records neither, is no tie."""
    if not isinstance(provenance, dict):
        return None
    name, digest = provenance.get("scenario"), provenance.get("scenario_sha256")
    if isinstance(digest, str):
        differs = digest != scenario.sha256
    elif isinstance(name, str):
        differs = name != scenario.name
    else:
        return None
    if not differs:
        return None
    return (f"{name if isinstance(name, str) else '(unnamed)'} "
            f"(sha256 {digest if isinstance(digest, str) else 'not recorded'})")


def describe_scenario(scenario: ScenarioFile) -> str:
    """``"PATH (NAME, sha256 DIGEST)"``: the scenario a tie is checked against, in words."""
    return f"{scenario.path} ({scenario.name}, sha256 {scenario.sha256})"


def controller_mismatch(controller, kp: float, ki: float, control_period: float | None, *,
                        certificate: str | Path, gains: str | Path) -> str | None:
    """Words of the mismatch when a certificate's system.controller is not exactly these gains.

    ``controller`` is the certificate's ``FixedGains`` (or None: the certificate names no gains,
    which ties it to none). ``control_period`` None on the gains side means the gains file does
    not state one, and only Kp and Ki are compared."""
    if controller is None:
        return (f"certificate {certificate} names no gains (no system.controller), so it cannot be tied to "
                f"gains {gains}")
    pairs = [("Kp", controller.kp, kp), ("Ki", controller.ki, ki)]
    if control_period is not None:
        pairs.append(("control period", controller.control_period, control_period))
    wrong = [f"{what} {theirs!r} vs {ours!r}" for what, theirs, ours in pairs if theirs != ours]
    if not wrong:
        return None
    return (f"certificate {certificate} is about other gains than {gains} "
            f"(system.controller vs the gains file: {', '.join(wrong)})")


def named_certificate(gains_path: str | Path) -> Path | None:
    """The certificate file a gains document names (key ``certificate``, relative to its folder), if it exists."""
    document = load_json(gains_path)
    name = document.get("certificate") if isinstance(document, dict) else None
    if not isinstance(name, str):
        return None
    path = Path(gains_path).parent / name
    return path if path.is_file() else None


def refuse_unless(words: str | None, allow: bool, *, source: str | Path, key: str | None = None) -> str | None:
    """Raise ``BadInputError`` with ``words`` unless ``allow``; returns the words to record (None: no mismatch)."""
    if words is None:
        return None
    if not allow:
        raise BadInputError(f"{words}; refused ({OVERRIDE_FLAG} to proceed anyway, which the output records)",
                            source=str(source), key=key)
    return f"{OVERRIDE_FLAG}: {words}"
