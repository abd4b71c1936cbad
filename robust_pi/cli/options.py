"""Command-line parameters that several verbs declare identically (one definition, one help text)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

ScenarioArg = Annotated[Optional[Path], typer.Argument(help="Scenario TOML (default: the shipped mecanum-heading-v1).")]
FormulationOpt = Annotated[Optional[Path], typer.Option(help="Formulation TOML (default: the shipped robust-pi-v1).")]
OutDir = Annotated[Path, typer.Option(help="Output directory.")]
QuietProgress = Annotated[bool, typer.Option("--quiet", help="No progress on standard error.")]
DrawSeed = Annotated[int, typer.Option(help="Seed of the parameter draw and the gyro noise.")]
Workers = Annotated[int, typer.Option(min=1, help="Local worker processes (one job per manoeuvre).")]
Scheduler = Annotated[Optional[str], typer.Option(help="Address of a running Dask distributed scheduler.")]
