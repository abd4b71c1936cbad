"""``robust-pi hinfstruct PLANT --structure static|pi|pid``: fixed-structure H∞ synthesis.

A thin adapter over ``robust_pi.synthesis.hinfstruct``: read a ``robust-pi/plant@1`` file
(strict: bad input exits 2 with no output), tune the block, write a
``robust-pi/hinfstruct-result@1`` document (docs/formats.md §hinfstruct-result). Exit 1 (after writing) when no
stabilising controller of that structure was found (the document carries the best spectral
abscissa); exit 3 on a numerical failure (the message names the step), including an evaluation
that raised inside CasADi or LAPACK (e.g. on a NaN). A plant whose synthesis is estimated
(robust_pi.synthesis.cost, a lower estimate) to take longer than ``--max-minutes`` is refused
before it starts (exit 2, with the estimate), and one still running after ``--max-minutes`` of
wall-clock time is stopped (exit 2, nothing written; robust_pi.io.limits.wall_clock_limit).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import typer

from robust_pi.errors import NumericalFailure, RobustPiError
from robust_pi.io.atomic import atomic_write_json, dumps_json
from robust_pi.io.limits import refuse_beyond, wall_clock_limit
from robust_pi.synthesis.cost import hinfstruct_estimate
from robust_pi.synthesis.blocks import make_block
from robust_pi.synthesis.plant_io import load_plant
from robust_pi.synthesis.solve import HinfstructResult, SynthesisStatus, hinfstruct

STRUCTURES = ("static", "pi", "pid")


def register(app: typer.Typer) -> None:
    app.command("hinfstruct")(hinfstruct_verb)


def hinfstruct_verb(
    plant: Annotated[Path, typer.Argument(help="robust-pi/plant@1 JSON (partitioned plant w,u -> z,y).")],
    structure: Annotated[str, typer.Option(help="Controller structure: static, pi or pid.")] = "static",
    seed: Annotated[int, typer.Option(help="Seed of the random restarts.")] = 0,
    restarts: Annotated[int, typer.Option(min=0, help="Random starts in addition to the zero-gain start.")] = 3,
    out: Annotated[Optional[Path], typer.Option(
        metavar="RESULT", help="Write the robust-pi/hinfstruct-result@1 document to this file (a file, not a "
                               "folder; nothing is written without --out).")] = None,
    quiet: Annotated[bool, typer.Option("--quiet", help="No summary on standard error.")] = False,
    json_output: Annotated[bool, typer.Option("--json", help="Print the result document on standard output.")] = False,
    max_minutes: Annotated[float, typer.Option("--max-minutes", min=0.0, help="Wall-clock budget: a plant whose estimated synthesis time (a lower estimate from measured eigenproblem costs) is longer is refused before it starts, and a synthesis still running when the budget is spent is stopped (exit 2 either way, nothing written); raise it to run longer.")] = 10.0,
) -> None:
    """Minimise the closed-loop H∞ norm w -> z over a static, PI or PID controller u = K y."""
    loaded = load_plant(plant)
    estimate = hinfstruct_estimate(loaded.nx, restarts)
    refuse_beyond(estimate, within_budget=estimate.seconds <= 60.0 * max_minutes,
                  override=f"--max-minutes (now {max_minutes:g})", source=str(plant), key="A")
    block = make_block(structure, nu=loaded.nu, ny=loaded.ny, dt=loaded.dt)
    if not quiet:
        typer.echo(f"hinfstruct: {plant} (nx={loaded.nx}, nu={loaded.nu}, ny={loaded.ny}, dt={loaded.dt}), "
                   f"structure {structure}, {restarts + 1} starts, seed {seed}", err=True)
    with wall_clock_limit(60.0 * max_minutes, override=f"--max-minutes (now {max_minutes:g})", source=str(plant),
                          key="--max-minutes", what=f"{max_minutes:g} min"):
        result = _synthesise(loaded, block, seed=seed, restarts=restarts)
    document = result_document(result, structure=structure, plant_path=str(plant), dt=loaded.dt)
    if out is not None:
        atomic_write_json(out, document)
    if json_output:
        typer.echo(dumps_json(document), nl=False)
    if not quiet:
        typer.echo(_summary(result), err=True)
    if result.status is not SynthesisStatus.SUCCESS:
        raise typer.Exit(1)


def _synthesise(loaded, block, *, seed: int, restarts: int) -> HinfstructResult:
    """``hinfstruct`` with an evaluation fault (CasADi's RuntimeError, LAPACK on NaN) as exit 3."""
    try:
        return hinfstruct([loaded], block, seed=seed, restarts=restarts)
    except RobustPiError:
        raise
    except (RuntimeError, np.linalg.LinAlgError, FloatingPointError) as exc:
        if isinstance(exc, (NotImplementedError, RecursionError)):
            raise
        lines = str(exc).strip().splitlines()
        raise NumericalFailure("fixed-structure H-inf synthesis (closed-loop evaluation)",
                               f"{type(exc).__name__}: {lines[0] if lines else 'no message'}",
                               "rescale the plant or try another --seed") from None


def result_document(result: HinfstructResult, *, structure: str, plant_path: str, dt: float | None) -> dict:
    """The ``robust-pi/hinfstruct-result@1`` document (non-finite numbers become null)."""
    return {
        "schema": "robust-pi/hinfstruct-result@1",
        "status": result.status.value,
        "message": result.message,
        "structure": structure,
        "plant": plant_path,
        "dt": dt,
        "gamma": _finite(result.gamma),
        "design_gamma": _finite(result.design_gamma),
        "gains": result.gains,
        "stable": result.stable,
        "spectral_abscissa": _finite(result.spectral_abscissa),
        "stability_measure": "max Re(eig)" if dt is None else "spectral radius - 1",
        "iterations": result.iterations,
        "evaluations": result.evaluations,
        "seconds": round(result.seconds, 3),
        "seed": result.seed,
        "restarts": result.restarts,
        "start_values": [_finite(v) for v in result.start_values],
        "norm_fallbacks": result.norm_fallbacks,
        "verification": "gamma: own Bruinsma-Steinbuch Hamiltonian iteration, cross-checked with slycot ab13dd "
                        "(rel. 1e-6), the larger reported; stability: eigenvalues of the closed loop rebuilt in numpy",
    }


def _finite(value: float):
    return float(value) if np.isfinite(value) else None


def _summary(result: HinfstructResult) -> str:
    if result.status is SynthesisStatus.SUCCESS:
        return (f"gamma = {result.gamma:.6g} (verified; design {result.design_gamma:.6g}), spectral abscissa "
                f"{result.spectral_abscissa:.4g}, gains {result.gains}, {result.seconds:.2f} s")
    return f"{result.status.value}: {result.message}"
