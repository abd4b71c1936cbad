"""Does a ``simulate`` result belong to these gains, and does it flag them? (docs/formats.md §metrics)

``robust-pi simulate`` writes ``metrics.json`` (``robust-pi/metrics@1``) with, per manoeuvre, the
counts of runs flagged unstable or in sustained oscillation, and under ``simulated`` what it
simulated: the scenario's name and sha256, the heading gains (the exact floats), whether the
heading loop was on, the runs and the seed. ``export-c --simulation METRICS`` ties the exported
gains to that file like the other ties of robust_pi.io.belonging: each of these is a mismatch
(exit 2 naming both files unless ``--allow-mismatch``, which the output then records):

* the file names no ``simulated`` gains (written before simulate recorded them), or ran without
  the heading loop: it is about no gains;
* its gains are not exactly the exported ones, or its scenario (sha256) is not the export's;
* some manoeuvre has a flagged run: the gains failed the nonlinear simulation.

A file that is not a readable metrics@1 document is bad input whatever the override.
"""

from __future__ import annotations

from pathlib import Path

from robust_pi.errors import BadInputError
from robust_pi.io.belonging import ScenarioFile
from robust_pi.io.jsonio import check_schema, load_json


def simulation_mismatches(metrics_path: str | Path, *, kp: float, ki: float, scenario: ScenarioFile,
                          gains_path: str | Path) -> list[str]:
    """Words of every mismatch between the gains (kp, ki for ``scenario``) and the simulate result."""
    source = str(metrics_path)
    document = load_json(metrics_path)
    check_schema(document, "metrics", (1,), source)
    counts = _flag_counts(document, source)
    simulated = document.get("simulated")
    if not isinstance(simulated, dict):
        return [f"simulation {metrics_path} does not record which gains it simulated (no 'simulated'), so it "
                f"cannot be tied to gains {gains_path}"]
    if simulated.get("heading_loop") is not True:
        return [f"simulation {metrics_path} ran without the heading loop, so it is about no gains ({gains_path})"]
    words = []
    wrong = [f"{name} {simulated.get(key)!r} vs {ours!r}" for name, key, ours in (("Kp", "kp", kp), ("Ki", "ki", ki))
             if simulated.get(key) != ours]
    if wrong:
        words.append(f"simulation {metrics_path} is about other gains than {gains_path} ({', '.join(wrong)})")
    if simulated.get("scenario_sha256") != scenario.sha256:
        words.append(f"simulation {metrics_path} ran scenario {simulated.get('scenario')!r} (sha256 "
                     f"{simulated.get('scenario_sha256')}), not {scenario.path} ({scenario.name}, sha256 "
                     f"{scenario.sha256})")
    flagged = {name: c for name, c in counts.items() if c[0] or c[1]}
    if flagged:
        listing = "; ".join(f"{name}: {u} unstable, {o} oscillating" for name, (u, o) in flagged.items())
        words.append(f"simulation {metrics_path} flags gains {gains_path} (of {simulated.get('runs')} runs, {listing})")
    return words


def _flag_counts(document: dict, source: str) -> dict[str, tuple[int, int]]:
    """Manoeuvre -> (unstable_runs, oscillating_runs), each a non-negative integer."""
    manoeuvres = document.get("manoeuvres")
    if not isinstance(manoeuvres, dict) or not manoeuvres:
        raise BadInputError("expected an object of manoeuvres", source=source, key="manoeuvres")
    counts = {}
    for name, figures in manoeuvres.items():
        if not isinstance(figures, dict):
            raise BadInputError("expected an object", source=source, key=f"manoeuvres.{name}")
        pair = []
        for key in ("unstable_runs", "oscillating_runs"):
            value = figures.get(key)
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise BadInputError(f"expected a count (integer >= 0), got {value!r}", source=source,
                                    key=f"manoeuvres.{name}.{key}")
            pair.append(value)
        counts[name] = (pair[0], pair[1])
    return counts
