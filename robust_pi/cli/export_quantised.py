"""``export-c``'s re-check of the named certificate with the gains the generated C really runs.

For fixed gains whose gains file names a certificate (which ``read_export_spec`` has already
checked: valid, about these gains, goal met or overridden), rebuild the certified loop from the
scenario and the formulation the gains record (provenance name and sha256; the shipped
formulation of that name, or ``--formulation``) and prove the certificate's own inequalities for
the loop with float32 or Q16.16 gains (robust_pi.tuning.quantised). Not valid, or a certificate
about another loop than the one the scenario and formulation build: refused like any other
mismatch (exit 2 naming both files) unless --allow-mismatch. Nothing to re-check (no
certificate): None. No formulation to rebuild the loop with (none given, none shipped under the
recorded name and sha256): not re-checked, and the output says so (``NotRechecked``).

For a schedule whose gains file names its schedule-certificate@1 summary (as ``tune`` writes it),
every distinct node gain pair the summary lists as proven has its frozen-point certificate (the
file the summary names, relative to the summary) re-checked on the loop with the node gains the
generated table stores (``recheck_schedule_quantised``); a pair not proven is listed with the
summary's reason. Any certified node that fails: refused as above (exit 2) unless --allow-mismatch.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from robust_pi.errors import BadInputError
from robust_pi.io.belonging import named_certificate, refuse_unless
from robust_pi.io.digest import sha256_file
from robust_pi.io.jsonio import load_json


@dataclass(frozen=True)
class NotRechecked:
    """Why the certificate was not re-checked with the exported gains."""

    reason: str


def recheck_for_export(gains_path: Path, scenario_path: Path, formulation_path: Path | None, *,
                       fixed_point: bool, allow: bool, spec=None):
    """(QuantisedCheck, ScheduleQuantisedCheck, NotRechecked or None; override words or None) for ``export-c`` (module
    docstring); ``spec`` the ExportSpec (its schedule's exported node table, for a schedule)."""
    from robust_pi.tuning.quantised import recheck_quantised

    document = load_json(gains_path)
    certificate = named_certificate(gains_path)
    if document.get("kind") not in ("fixed", "scheduled") or certificate is None:
        return None, None
    provenance = document.get("provenance") or {}
    formulation_path = formulation_path or _shipped_formulation(provenance)
    if formulation_path is None:
        return NotRechecked(f"the gains name no shipped formulation with the recorded sha256 "
                            f"({provenance.get('formulation')!r}); give it with --formulation"), None
    problem = _problem(scenario_path, formulation_path, provenance)
    representation = "q16.16" if fixed_point else "float32"
    if document["kind"] == "scheduled":
        return _recheck_schedule(problem, gains_path, certificate, spec, representation, allow)
    try:
        check = recheck_quantised(problem, load_json(certificate), representation, source=str(certificate))
    except BadInputError as exc:          # a certificate about another loop
        words = f"certificate {certificate} named by gains {gains_path} cannot be re-checked with the exported gains: {exc}"
        return NotRechecked(str(exc)), refuse_unless(words, allow, source=str(gains_path), key="certificate")
    words = None
    if not check.report.valid:
        words = (f"certificate {certificate} named by gains {gains_path} does not prove the loop with the "
                 f"{representation} gains the C runs ({check.report.failures[0]})")
    return check, refuse_unless(words, allow, source=str(gains_path), key="certificate")


def _problem(scenario_path: Path, formulation_path: Path, provenance: dict):
    from robust_pi.formulation.loader import load_formulation
    from robust_pi.scenario import load_scenario
    from robust_pi.tuning.pipeline import build_problem

    return build_problem(load_scenario(scenario_path), load_formulation(formulation_path),
                         seed=int(provenance.get("seed", 0)), scenario_sha256=sha256_file(scenario_path))


def _recheck_schedule(problem, gains_path: Path, summary_path: Path, spec, representation: str, allow: bool):
    """The schedule branch of ``recheck_for_export`` (module docstring)."""
    from robust_pi.tuning.quantised import recheck_schedule_quantised

    pairs = _summary_pairs(summary_path)
    exported = _exported_nodes(spec, representation)
    try:
        _tie_to_table(pairs, spec.schedule, str(summary_path))
        check = recheck_schedule_quantised(problem, pairs, exported, representation)
    except BadInputError as exc:          # a summary or certificate about another table, loop or gains
        words = (f"the node certificates of schedule certificate {summary_path} named by gains {gains_path} cannot "
                 f"be re-checked with the exported gains: {exc}")
        return NotRechecked(str(exc)), refuse_unless(words, allow, source=str(gains_path), key="certificate")
    words = None
    if not check.valid:
        bad = check.failed()[0]
        words = (f"certificate {bad.certificate} of nodes {[list(n) for n in bad.nodes]} (schedule certificate "
                 f"{summary_path} named by gains {gains_path}) does not prove the loop with the {representation} "
                 f"node gains the C runs ({bad.report.failures[0]})")
    return check, refuse_unless(words, allow, source=str(gains_path), key="certificate")


def _summary_pairs(summary_path: Path):
    """(nodes, table gains, certificate document or None, its source, reason) per pair of a
    schedule-certificate@1 summary; BadInputError naming the summary and key for a malformed one (bad
    input whatever --allow-mismatch)."""
    from robust_pi.schedule_design.certificate_doc import SCHEMA

    source = str(summary_path)
    summary = load_json(summary_path)
    if not isinstance(summary, dict) or summary.get("schema") != SCHEMA:
        raise BadInputError(f"expected schema {SCHEMA!r}", source=source, key="schema")
    entries = summary.get("nodes")
    if not isinstance(entries, list):
        raise BadInputError("expected a list of node pairs", source=source, key="nodes")
    pairs = []
    for k, entry in enumerate(entries):
        where = f"nodes[{k}]"
        try:
            nodes = [(int(i), int(j)) for i, j in entry["nodes"]]
            pair, proven = (float(entry["kp"]), float(entry["ki"])), bool(entry["proven"])
        except (KeyError, TypeError, ValueError):
            raise BadInputError("expected nodes, kp, ki and proven", source=source, key=where) from None
        if not proven:
            pairs.append((nodes, pair, None, f"{source}: {where}", entry.get("reason") or "not proven"))
            continue
        name = entry.get("certificate")
        path = summary_path.parent / name if isinstance(name, str) else None
        if path is None or not path.is_file():
            raise BadInputError(f"the certificate of a proven node pair is missing ({name!r})", source=source,
                                key=f"{where}.certificate")
        pairs.append((nodes, pair, load_json(path), str(path), None))
    return pairs


def _tie_to_table(pairs, table, source: str) -> None:
    """BadInputError unless the summary's pairs are exactly the table's: each listed node holds the pair's
    gains, and every node of the table is listed once."""
    seen = []
    for k, (nodes, pair, *_rest) in enumerate(pairs):
        for i, j in nodes:
            if not (0 <= i < table.kp.shape[0] and 0 <= j < table.kp.shape[1]) or \
                    (float(table.kp[i, j]), float(table.ki[i, j])) != pair:
                raise BadInputError(f"node {[i, j]} is not Kp = {pair[0]!r}, Ki = {pair[1]!r} in the gains' table",
                                    source=source, key=f"nodes[{k}].nodes")
            seen.append((i, j))
    every = [(i, j) for i in range(table.kp.shape[0]) for j in range(table.kp.shape[1])]
    if sorted(seen) != every:
        raise BadInputError(f"the summary lists the nodes {sorted(seen)}, the gains' table has {len(every)} nodes "
                            "(each once)", source=source, key="nodes")


def _exported_nodes(spec, representation: str):
    """(i, j) -> (Kp, Ki) as the generated table stores them (robust_pi.export.c_schedule), Ki = (Ki T) / T."""
    from robust_pi.export.c_fixed import ONE
    from robust_pi.export.c_schedule import fixed_table, float_table

    T = spec.control_period
    if representation == "q16.16":
        q = fixed_table(spec)
        return lambda i, j: (q.kp[i][j] / ONE, q.ki_t[i][j] / ONE / T)
    f = float_table(spec)
    return lambda i, j: (float(f.kp[i][j]), float(f.ki_t[i][j]) / T)


def _shipped_formulation(provenance: dict) -> Path | None:
    """The shipped formulation the provenance names, if its sha256 is the recorded one."""
    from robust_pi.formulation.loader import default_formulation_path

    name, digest = provenance.get("formulation"), provenance.get("formulation_sha256")
    if not isinstance(name, str):
        return None
    path = default_formulation_path().parent / f"{name}.toml"
    return path if path.is_file() and sha256_file(path) == digest else None


def quantised_comment(check) -> str:
    """A C comment stating what the re-check proved ('' when nothing was re-checked)."""
    from robust_pi.tuning.quantised import ScheduleQuantisedCheck

    if check is None:
        return ""
    if isinstance(check, NotRechecked):
        return f"/* Certificate NOT re-checked with the gains this file runs: {check.reason.replace('*/', '* /')}. */\n"
    if isinstance(check, ScheduleQuantisedCheck):
        lines = [f" * nodes {[list(n) for n in c.nodes]}: Kp = {c.kp!r} 1/s, Ki = {c.ki!r} 1/s^2: "
                 + (f"{'valid' if c.report.valid else 'NOT valid'} ({len(c.report.lines)} inequalities)"
                    if c.report is not None else f"no certificate ({c.reason})") for c in check.nodes]
        return (f"/* Frozen-point node certificates re-checked in exact arithmetic for the {check.representation} "
                f"node gains this file runs\n * (between nodes no certificate holds):\n"
                + "\n".join(line.replace("*/", "* /") for line in lines) + " */\n")
    verdict = f"valid ({len(check.report.lines)} inequalities proven)" if check.report.valid else "NOT valid"
    return (f"/* Certificate re-checked in exact arithmetic for the {check.representation} gains this file runs\n"
            f" * (Kp = {check.kp!r} 1/s, Ki = {check.ki!r} 1/s^2): {verdict}. */\n")


def quantised_result(check) -> dict | None:
    """The ``quantised_check`` entry of export-c's --json result (None: nothing to re-check)."""
    if check is None:
        return None
    from robust_pi.tuning.quantised import ScheduleQuantisedCheck

    if isinstance(check, NotRechecked):
        return {"rechecked": False, "reason": check.reason}
    if isinstance(check, ScheduleQuantisedCheck):
        return {"rechecked": True, "kind": "scheduled", "representation": check.representation,
                "valid": check.valid, "nodes": [_node_result(c) for c in check.nodes]}
    return {"rechecked": True, "representation": check.representation, "kp": check.kp, "ki": check.ki,
            "valid": check.report.valid, "checks": len(check.report.lines)}


def _node_result(c) -> dict:
    base = {"nodes": [list(n) for n in c.nodes], "table_kp": c.table[0], "table_ki": c.table[1], "kp": c.kp,
            "ki": c.ki}
    if c.report is None:
        return {**base, "rechecked": False, "reason": c.reason}
    return {**base, "rechecked": True, "certificate": c.certificate, "valid": c.report.valid,
            "checks": len(c.report.lines)}
