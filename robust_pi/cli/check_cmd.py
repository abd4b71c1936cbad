"""``robust-pi check CERT [--scenario S]``: verify a certificate without any solver (docs/cli.md §check).

A thin adapter over ``robust_pi.certificate.check.check_certificate``. The first line is the
verdict: "VALID: ...; claim: robust for 1.03× the set, goal 1 met", "proof valid; claim: robust
for 0.81× the set, goal 1 NOT met" (a valid proof of a weaker claim than its stated goal), or
"INVALID: ..."; ``--quiet`` prints only that line. Then the claim in plain words (with the gains,
scenario, formulation and performance level it names) and every inequality proven or not.
With ``--scenario S`` the scenario file's sha256 is compared with system.source.scenario_sha256:
a different file is refused, exit 2 naming both files (a certificate recording no sha256 is
"NOT PROVEN" to be about S, exit 1). With ``--gains G`` the certificate's system.controller must be
exactly G's Kp, Ki (and its control period, when G states one), else exit 2 naming both files
(robust_pi.io.belonging). Exit 0 only when every inequality is proven and the claim meets its stated goal; 1 when an
inequality is not proven or the claim is weaker than its goal; 2 on a malformed file
(BadInputError from the strict reader) or files that do not belong together.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from robust_pi.certificate.check.certificate import check_certificate
from robust_pi.certificate.check.provenance import scenario_checks
from robust_pi.errors import BadInputError
from robust_pi.io.atomic import dumps_json
from robust_pi.io.jsonio import load_json


def register(app: typer.Typer) -> None:
    app.command("check")(check)


def check(
    cert: Annotated[Path, typer.Argument(help="robust-pi/certificate@1 JSON file.")],
    scenario: Annotated[Optional[Path], typer.Option(help="Scenario TOML the certificate should name (sha256 compared; "
                                                          "a different one is exit 2).")] = None,
    gains: Annotated[Optional[Path], typer.Option(help="robust-pi/gains@1 file (kind 'fixed') the certificate should prove: "
                                                       "system.controller must equal its Kp, Ki (and control period) "
                                                       "exactly, else exit 2.")] = None,
    quiet: Annotated[bool, typer.Option("--quiet", help="Print only the verdict (the first line).")] = False,
    json_output: Annotated[bool, typer.Option("--json", help="Print the check result as JSON on standard output.")] = False,
) -> None:
    """Prove every inequality of a certificate in exact rational arithmetic; print what is proven."""
    document = load_json(cert)
    report = check_certificate(document, str(cert))
    lines = list(report.lines)
    failures = list(report.failures)
    if gains is not None:
        lines.append("proven: " + _same_gains(document, cert, gains))
    if scenario is not None:
        extra = scenario_checks(document["system"].get("source"), scenario)
        _refuse_other_scenario(document["system"].get("source"), cert, scenario)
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


def _refuse_other_scenario(source: dict | None, cert: Path, scenario: Path) -> None:
    """Exit 2 naming both files when the certificate records another scenario's sha256."""
    from robust_pi.io.digest import sha256_file

    recorded = (source or {}).get("scenario_sha256")
    digest = sha256_file(scenario)
    if recorded is not None and recorded != digest:
        named = (source or {}).get("scenario", "(unnamed)")
        raise BadInputError(f"certificate {cert} is about scenario {named} (sha256 {recorded}), not {scenario} "
                            f"(sha256 {digest})", source=str(cert), key="system.source.scenario_sha256")


def _same_gains(document: dict, cert: Path, gains: Path) -> str:
    """The line saying the certificate proves exactly G's gains; ``BadInputError`` (exit 2) otherwise."""
    from robust_pi.certificate.check.schema import certificate_from_json
    from robust_pi.export.gains_reader import read_gains
    from robust_pi.io.belonging import controller_mismatch

    given = load_json(gains)
    period = given.get("control_period") if isinstance(given, dict) else None
    own = period if isinstance(period, (int, float)) and not isinstance(period, bool) and period > 0 else 1.0
    fixed = read_gains(gains, control_period=own)   # validates every key; the period is compared below
    controller = certificate_from_json(document, str(cert)).system.controller
    words = controller_mismatch(controller, fixed.kp, fixed.ki, fixed.control_period, certificate=cert, gains=gains)
    if words is not None:
        raise BadInputError(words, source=str(cert), key="system.controller")
    return f"system.controller is exactly the gains of {gains} (Kp = {fixed.kp!r}, Ki = {fixed.ki!r})"
