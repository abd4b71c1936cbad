"""``robust-pi check CERT [--scenario S]``: verify a certificate without any solver (CONTRACT.md).

A thin adapter over ``robust_pi.certificate.check.certificate.check_certificate``: prints the claim in plain
words and every inequality proven or not; exit 0 only if all are proven, 1 if any is not, 2 on a
malformed file (BadInputError from the strict reader).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from robust_pi.certificate.check.certificate import check_certificate
from robust_pi.certificate.check.provenance import scenario_checks
from robust_pi.io.atomic import dumps_json
from robust_pi.io.jsonio import load_json


def register(app: typer.Typer) -> None:
    app.command("check")(check)


def check(
    cert: Annotated[Path, typer.Argument(help="robust-pi/certificate@1 JSON file.")],
    scenario: Annotated[Optional[Path], typer.Option(help="Scenario TOML the certificate should name (sha256 compared).")] = None,
    quiet: Annotated[bool, typer.Option("--quiet", help="Print only the verdict line.")] = False,
    json_output: Annotated[bool, typer.Option("--json", help="Print the check result as JSON on standard output.")] = False,
) -> None:
    """Prove every inequality of a certificate in exact rational arithmetic; print what is proven."""
    document = load_json(cert)
    report = check_certificate(document, str(cert))
    lines = list(report.lines)
    failures = list(report.failures)
    if scenario is not None:
        extra = scenario_checks(document["system"].get("source"), scenario)
        lines += [("proven: " if ok else "NOT PROVEN: ") + text for ok, text in extra]
        failures += [text for ok, text in extra if not ok]
    valid = not failures
    verdict = (f"VALID: every inequality proven ({len(lines)} checks)" if valid
               else f"INVALID: {len(failures)} of {len(lines)} checks not proven; first: {failures[0]}")
    if json_output:
        typer.echo(dumps_json({"schema": "robust-pi/check-result@1", "certificate": str(cert), "valid": valid,
                               "claim": list(report.claim), "checks": lines, "failures": failures}), nl=False)
    elif quiet:
        typer.echo(verdict)
    else:
        typer.echo("\n".join([*report.claim, "", *lines, "", verdict]))
    if not valid:
        raise typer.Exit(1)
