"""``robust-pi mu PROBLEM``: mu upper and lower bounds of a matrix, or of a system over frequency.

A thin adapter over ``robust_pi.mu``: read a robust-pi/mu-problem@1 file (problem.py), compute
``mu_bounds`` or ``mu_sweep``, write the robust-pi/mu-result@1 document atomically (only after
everything succeeded) and/or print it. A system whose peak upper bound is not proven at every
frequency exits 1 (the result lists the unproven intervals). A system whose sweep is estimated
(robust_pi.mu.cost, a lower estimate) to take longer than ``--max-minutes`` is refused before it
starts (exit 2, with the estimate); since that estimate is a lower one, the computation also runs
under a wall-clock limit of ``--max-minutes`` (robust_pi.io.limits.wall_clock_limit: stopped with
exit 2, nothing written). Bad input exits 2, numerical failure exits 3 (main.py).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from robust_pi.io.atomic import atomic_write_json, dumps_json
from robust_pi.io.limits import wall_clock_limit
from robust_pi.mu.bounds import MuOptions, mu_bounds
from robust_pi.mu.problem import load_mu_problem
from robust_pi.mu.sweep import SweepOptions, mu_sweep
from robust_pi.mu.sweep_result import MuSweep


def register(app: typer.Typer) -> None:
    app.command("mu")(mu)


def mu(
    problem: Annotated[Path, typer.Argument(help="robust-pi/mu-problem@1 JSON (matrix, or system + frequencies).")],
    out: Annotated[Optional[Path], typer.Option(help="Write the robust-pi/mu-result@1 document here.")] = None,
    seed: Annotated[int, typer.Option(help="Seed of the lower-bound restarts.")] = 0,
    quiet: Annotated[bool, typer.Option("--quiet", help="No summary on standard error.")] = False,
    json_output: Annotated[bool, typer.Option("--json", help="Print the result document on standard output.")] = False,
    max_minutes: Annotated[float, typer.Option("--max-minutes", min=0.0, help="Wall-clock budget: a system whose estimated sweep time (a lower estimate from measured eigenproblem costs) is longer is refused before it starts, and a computation still running when the budget is spent is stopped (exit 2 either way, nothing written); raise it to run longer.")] = 10.0,
) -> None:
    """Structured singular value bounds with the scalings and the perturbation that prove them."""
    loaded = load_mu_problem(problem)
    options = MuOptions(seed=seed)
    if loaded.matrix is None:
        _refuse_if_too_long(loaded, max_minutes, problem)
    with wall_clock_limit(60.0 * max_minutes, override=f"--max-minutes (now {max_minutes:g})", source=str(problem),
                          key="--max-minutes", what=f"{max_minutes:g} min"):
        if loaded.matrix is not None:
            result = mu_bounds(loaded.matrix, loaded.structure, options)
            summary = f"mu upper {result.upper:.6g} ({result.upper_method}), lower {result.lower:.6g}"
        else:
            result = mu_sweep(loaded.system, loaded.structure, loaded.frequencies, SweepOptions(mu=options))
            summary = _sweep_summary(result)
    document = result.to_json()
    if out is not None:
        atomic_write_json(out, document)
    if json_output:
        typer.echo(dumps_json(document), nl=False)
    if not quiet:
        typer.echo(summary, err=True)
    if loaded.matrix is None and result.peak_upper is None:
        raise typer.Exit(1)


def _refuse_if_too_long(loaded, max_minutes: float, problem: Path) -> None:
    """Exit 2 before the sweep when its lower time estimate (robust_pi.mu.cost) exceeds the budget."""
    from robust_pi.io.limits import refuse_beyond
    from robust_pi.mu.cost import sweep_estimate

    states = loaded.system.a.shape[0]
    points = SweepOptions().points if loaded.frequencies is None else len(loaded.frequencies)
    estimate = sweep_estimate(states, points, SweepOptions().max_insertions)
    refuse_beyond(estimate, within_budget=estimate.seconds <= 60.0 * max_minutes,
                  override=f"--max-minutes (now {max_minutes:g})", source=str(problem), key="system.A")


def _sweep_summary(result: MuSweep) -> str:
    """One line: the all-frequency peak bound, or why there is none (exit 1)."""
    lower = f"peak mu lower {result.peak_lower:.6g}"
    if result.peak_upper is not None:
        return (f"peak mu upper {result.peak_upper:.6g} at every frequency (largest grid value "
                f"{result.peak.upper:.6g} at {result.peak.frequency:.6g} rad/s), {lower}; coverage: all frequencies")
    unproven = ", ".join(f"[{i.low:.6g}, {i.high:.6g}]" for i in result.unproven[:5])
    more = f" and {len(result.unproven) - 5} more" if len(result.unproven) > 5 else ""
    return (f"no peak upper bound: mu is not proven below any level on {len(result.unproven)} frequency "
            f"interval(s) (rad/s) {unproven}{more}; {lower}; largest grid value {result.peak.upper:.6g} "
            f"at {result.peak.frequency:.6g} rad/s")
