"""``robust-pi check CERT [--scenario S]``: verify a certificate without any solver (docs/cli.md §check).

A thin adapter over ``robust_pi.certificate.check.check_certificate``. The first line is the
verdict: "VALID: ...; claim: robust for 1.03× the set, goal 1 met", "proof valid; claim: robust
for 0.81× the set, goal 1 NOT met" (a valid proof of a weaker claim than its stated goal), or
"INVALID: ..."; ``--quiet`` prints only that line. Then the claim in plain words (with the gains,
scenario, formulation and performance level it names) and every inequality proven or not.
Exit 0 only when every inequality is proven and the claim meets its stated goal; 1 when an
inequality is not proven or the claim is weaker than its goal; 2 on a malformed file
(BadInputError from the strict reader).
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
    quiet: Annotated[bool, typer.Option("--quiet", help="Print only the verdict (the first line).")] = False,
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
    verdict = report.verdict(tuple(lines), tuple(failures))
    if json_output:
        typer.echo(dumps_json({"schema": "robust-pi/check-result@1", "certificate": str(cert), "valid": valid,
                               "goal": report.goal, "goal_met": report.goal_met, "verdict": verdict,
                               "claim": list(report.claim), "checks": lines, "failures": failures}), nl=False)
    elif quiet:
        typer.echo(verdict)
    else:
        typer.echo("\n".join([verdict, "", *report.claim, "", *lines]))
    if not (valid and report.goal_met):
        raise typer.Exit(1)
