"""``robust-pi export-c G [--out DIR]``: C header and source of the firmware heading PI (docs/cli.md).

A thin adapter: read the fixed gains or the schedule table of a ``robust-pi/gains@1`` file and the scenario's clamp and
control period (``robust_pi.export.c_inputs``), generate ``robust_pi_heading.h`` and
``robust_pi_heading.c`` (``robust_pi.export.c_source``; float by default, Q16.16 with
``--fixed-point``) and write both at the end (``OutputSet``): bad input leaves no file.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Annotated, Optional

import typer

from robust_pi.cli.options import default_out
from robust_pi.cli.export_quantised import quantised_comment, quantised_result, recheck_for_export
from robust_pi.cli.out_folder import announce
from robust_pi.errors import BadInputError
from robust_pi.io.atomic import OutputSet, dumps_json

RESULT_SCHEMA = "robust-pi/export-c@1"


def register(app: typer.Typer) -> None:
    """Add the ``export-c`` verb to the application."""
    app.command("export-c")(export_c)


def export_c(
    gains: Annotated[Path, typer.Argument(help="robust-pi/gains@1 JSON: fixed kp, ki (kind 'fixed') or a schedule table (kind 'scheduled').")],
    out: Annotated[Path, typer.Option(metavar="DIR", help="Output folder for robust_pi_heading.h and robust_pi_heading.c.")] = default_out("export-c"),
    fixed_point: Annotated[bool, typer.Option("--fixed-point", help="int32 Q16.16 with int64 products instead of float.")] = False,
    scenario: Annotated[Optional[Path], typer.Option(help="Scenario TOML giving the clamp and control period (default: the shipped mecanum-heading-v1).")] = None,
    quiet: Annotated[bool, typer.Option("--quiet", help="No summary.")] = False,
    json_output: Annotated[bool, typer.Option("--json", help="Print the result (files, constants) as JSON on standard output.")] = False,
    formulation: Annotated[Optional[Path], typer.Option(
        help="Formulation the gains were tuned with, for re-checking their certificate with the exported gains "
             "(default: the shipped formulation the gains' provenance names, if its sha256 matches).")] = None,
    simulation: Annotated[Optional[Path], typer.Option(
        "--simulation", metavar="METRICS", help="metrics.json of `robust-pi simulate --gains G`: refuse the gains "
                                                "if that simulation flags a run unstable or oscillating, or is about "
                                                "other gains or another scenario.")] = None,
    allow_mismatch: Annotated[bool, typer.Option(
        "--allow-mismatch", help="Export gains tuned for another scenario, whose named certificate is about other "
                                 "gains, invalid or short of its goal, or that the --simulation flags or is not about "
                                 "(recorded in both files and in --json).")] = False,
) -> None:
    """Write the firmware heading PI (study eq. 8) as C99 for a Cortex-M3.

    The gains file's control period must equal the scenario's. Exit 2 on bad input (file and key
    named), with nothing written; also when the gains were tuned for another scenario or their
    named certificate is about other gains, invalid or short of its goal, or the --simulation
    result flags them or is about other gains (both files named), unless --allow-mismatch,
    which the generated files and --json then record.
    """
    from robust_pi.export.c_inputs import read_export_spec
    from robust_pi.export.c_source import generate_c

    spec = read_export_spec(gains, scenario, allow_mismatch=allow_mismatch, simulation_path=simulation)
    check, words = recheck_for_export(gains, Path(spec.scenario_source), formulation, fixed_point=fixed_point,
                                      allow=allow_mismatch, spec=spec)
    if words is not None:
        spec = replace(spec, overrides=spec.overrides + (words,))
    generated = generate_c(spec, fixed_point=fixed_point)
    files = OutputSet(out)
    for name, text in generated.files.items():
        files.add_text(name, override_comment(spec.overrides) + quantised_comment(check) + text)
    announce(out, files.names(), "export-c")
    try:
        written = files.commit()
    except OSError as exc:
        raise BadInputError(f"cannot write the outputs ({exc.strerror}: {exc.filename})", source=str(out),
                            key="--out") from None
    result = {"schema": RESULT_SCHEMA, "variant": generated.variant.value, "files": sorted(generated.files),
              "kind": "fixed" if spec.schedule is None else "scheduled", "control_period": spec.control_period,
              "heading_limit": spec.heading_limit, "gains_sha256": spec.gains_sha256,
              "scenario": spec.scenario_name, "scenario_sha256": spec.scenario_sha256,
              "overrides": list(spec.overrides),
              "quantised_check": quantised_result(check)}
    if spec.schedule is None:
        result.update(kp=spec.kp, ki=spec.ki)
        gains_text = f"Kp = {spec.kp:.6g} 1/s, Ki = {spec.ki:.6g} 1/s^2"
    else:
        result["shape"] = list(spec.schedule.shape)
        gains_text = f"schedule {spec.schedule.shape[0]} x {spec.schedule.shape[1]} nodes"
    if not json_output:
        for words in spec.overrides:
            typer.echo(f"note: exported despite a mismatch: {words}", err=True)
    if json_output:
        typer.echo(dumps_json(result), nl=False)
    elif not quiet:
        typer.echo(f"wrote {', '.join(str(p) for p in written)} ({generated.variant.value}; {gains_text}, "
                   f"Tc = {spec.control_period:g} s, clamp {spec.heading_limit:g} rad/s)")


def override_comment(overrides: tuple[str, ...]) -> str:
    """A C comment recording every mismatch exported anyway ('' when none): it heads both files."""
    if not overrides:
        return ""
    body = "\n".join(f" * {words.replace('*/', '* /')}" for words in overrides)
    return f"/* EXPORTED DESPITE A MISMATCH (robust-pi export-c --allow-mismatch):\n{body}\n */\n"
