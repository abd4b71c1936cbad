"""Tie a certificate to the scenario it names: sha256 of the scenario file vs system.source.

``system.source`` (written by tune and certify; its keys are read in subject.py) may hold
``scenario`` (a name) and ``scenario_sha256`` (hex digest of the file's bytes). Rebuilding the
closed loop from the scenario and gains is not done here: the proof is about system.A..D as
written, and this only checks that the named scenario file is the one given.
"""

from __future__ import annotations

from pathlib import Path

from robust_pi.io.digest import sha256_file


def scenario_checks(source: dict | None, scenario: str | Path) -> list[tuple[bool, str]]:
    """(ok, text) lines: does the certificate name this scenario file by its hash?"""
    digest = sha256_file(scenario)
    recorded = (source or {}).get("scenario_sha256")
    if recorded is None:
        return [(False, f"system.source records no scenario_sha256, so the certificate is not tied to {scenario}")]
    return [(recorded == digest, f"scenario file {scenario} has sha256 {digest[:16]}... "
                                 f"{'equal to' if recorded == digest else 'different from'} system.source.scenario_sha256"),
            (True, "the closed loop is taken from system.A..D as written (not rebuilt from the scenario)")]
