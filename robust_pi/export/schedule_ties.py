"""Does a schedule's certificate summary belong to the schedule and the scenario it is exported for?

A gains@1 document of kind ``"scheduled"`` written by ``tune`` names its summary
``robust-pi/schedule-certificate@1`` (key ``certificate``, docs/formats.md §schedule-certificate). The
summary's node certificates were computed for the scenario of its ``provenance`` (name and sha256)
and for the gain pairs of its ``nodes`` entries. ``export-c`` of such a schedule for another scenario,
or with a summary whose node pairs are not exactly the table's gains, would ship firmware whose
cells' certificates are about another loop: refused (exit 2, naming both files), unless
``--allow-mismatch`` (robust_pi.io.belonging), in which case the words are recorded. A summary that
is not a readable schedule-certificate@1 document is bad input whatever the override; a schedule
that names no summary, or one that does not exist, has no tie to check.
"""

from __future__ import annotations

from pathlib import Path

from robust_pi.errors import BadInputError
from robust_pi.io.belonging import ScenarioFile, describe_scenario, named_certificate, other_scenario, refuse_unless
from robust_pi.io.jsonio import check_schema, load_json


def schedule_ties(gains_path: str | Path, table, scenario: ScenarioFile, allow_mismatch: bool) -> list[str | None]:
    """The override words (None: no mismatch) of the named summary's ties (module docstring)."""
    summary_path = named_certificate(gains_path)
    if summary_path is None:
        return []
    source = str(summary_path)
    summary = load_json(summary_path)
    if not isinstance(summary, dict):
        raise BadInputError("expected a JSON object", source=source)
    check_schema(summary, "schedule-certificate", (1,), source)
    words = [_scenario_words(summary, summary_path, gains_path, scenario),
             _gains_words(summary, summary_path, gains_path, table)]
    return [refuse_unless(w, allow_mismatch, source=str(gains_path), key="certificate") for w in words]


def _scenario_words(summary: dict, summary_path: Path, gains_path, scenario: ScenarioFile) -> str | None:
    """Words when the summary's provenance names another scenario (robust_pi.io.belonging.other_scenario)."""
    other = other_scenario(summary.get("provenance"), scenario)
    if other is None:
        return None
    return (f"the schedule's cells in {summary_path} (named by gains {gains_path}) were certified for scenario "
            f"{other}, not {describe_scenario(scenario)}")


def _gains_words(summary: dict, summary_path: Path, gains_path, table) -> str | None:
    """Words when the summary's node entries are not exactly the table's (Kp, Ki) at every node."""
    entries = summary.get("nodes")
    source = str(summary_path)
    if not isinstance(entries, list):
        raise BadInputError("expected a list of node entries", source=source, key="nodes")
    rows, cols = table.kp.shape
    seen = set()
    for n, entry in enumerate(entries):
        try:
            kp, ki, nodes = float(entry["kp"]), float(entry["ki"]), [tuple(int(x) for x in node) for node in entry["nodes"]]
        except (KeyError, TypeError, ValueError):
            raise BadInputError("expected kp, ki and nodes [[i, j], ...]", source=source, key=f"nodes[{n}]") from None
        for i, j in nodes:
            if not (0 <= i < rows and 0 <= j < cols):
                return (f"{summary_path} (named by gains {gains_path}) is about a table of another shape: node "
                        f"({i}, {j}) is outside the {rows} x {cols} table")
            if (kp, ki) != (float(table.kp[i, j]), float(table.ki[i, j])):
                return (f"{summary_path} (named by gains {gains_path}) is about other gains: node ({i}, {j}) has "
                        f"Kp {kp!r}, Ki {ki!r} there, the table Kp {float(table.kp[i, j])!r}, Ki {float(table.ki[i, j])!r}")
            seen.add((i, j))
    if len(seen) != rows * cols:
        return (f"{summary_path} (named by gains {gains_path}) covers {len(seen)} of the table's {rows * cols} "
                f"nodes: it is about another table")
    return None
