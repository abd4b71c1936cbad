"""Command-line parameters that several verbs declare identically (one definition, one help text)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from robust_pi.cli.verb_help import DEFAULT_OUT
from robust_pi.errors import BadInputError
from robust_pi.scenario.registry import CONTRACT_MANOEUVRES

ScenarioArg = Annotated[Optional[Path], typer.Argument(help="Scenario TOML (default: the shipped mecanum-heading-v1).")]
FormulationOpt = Annotated[Optional[Path], typer.Option(help="Formulation TOML (default: the shipped robust-pi-v1).")]
OutDir = Annotated[Path, typer.Option(metavar="DIR", help="Output folder (created if needed; each verb has its own default).")]
QuietProgress = Annotated[bool, typer.Option("--quiet", help="No progress on standard error.")]
DrawSeed = Annotated[int, typer.Option(help="Seed of the parameter draw and the gyro noise.")]
Workers = Annotated[int, typer.Option(min=1, help="Local worker processes (one job per manoeuvre).")]
ManoeuvreOpt = Annotated[Optional[str], typer.Option(
    metavar="NAME",
    help=f"Run only this manoeuvre (default: all of the scenario's). Every shipped scenario has "
         f"{', '.join(CONTRACT_MANOEUVRES)}; a scenario of your own may name others.")]
Scheduler = Annotated[Optional[str], typer.Option(help="Address of a running Dask distributed scheduler.")]


def default_out(verb: str) -> Path:
    """The default ``--out`` folder of ``verb`` (verb_help.DEFAULT_OUT: one per verb)."""
    return DEFAULT_OUT[verb]


def chosen_manoeuvres(loaded, name: str | None, scenario_path) -> tuple[str, ...]:
    """The manoeuvres to run: all of the scenario's, or the one named by ``--manoeuvre``.

    An unknown name is a usage error (exit 2) that lists the scenario's names."""
    if name is None:
        return loaded.manoeuvre_names
    if name not in loaded.manoeuvre_names:
        raise BadInputError(f"unknown manoeuvre {name!r}; the scenario's manoeuvres are: "
                            f"{', '.join(loaded.manoeuvre_names)}", source=str(scenario_path), key="--manoeuvre")
    return (name,)
