"""Write the hostile-input corpus (tests/hostile/corpus/) and its MANIFEST.toml from valid documents.

Run ``python tests/hostile/make_corpus.py`` from the repository root after changing a case; the
files and the manifest are committed, so the test reads only them. Every case is one valid input
file of the tool (a mu problem, a partitioned plant, a scenario, a formulation, a gains table, a
state-space controller, a certificate) with one hostile change, the command line that reads it,
and what the error message must say: ``{file}: <key path>: <reason>`` (exit 2). A case that the
tool does not yet refuse cleanly carries ``known_failure = "reason"`` (the test then xfails,
strictly).
"""

from __future__ import annotations

import json
import re
import shutil
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CORPUS = Path(__file__).resolve().parent / "corpus"
SCENARIO = (ROOT / "scenarios" / "mecanum-heading-v1.toml").read_text(encoding="utf-8")
FORMULATION = (ROOT / "formulations" / "robust-pi-v1.toml").read_text(encoding="utf-8")
CERTIFICATE = json.loads((ROOT / "tests" / "certificate" / "data" / "heading-dev-cert.json").read_text())

MU_MATRIX = {"schema": "robust-pi/mu-problem@1", "blocks": [[1, 1], [1, 1]],
             "matrix": {"re": [[0.5, 0.2], [0.1, 0.4]], "im": [[0.0, 0.1], [0.0, 0.0]]}}
MU_SYSTEM = {"schema": "robust-pi/mu-problem@1", "blocks": [[1, 1]],
             "system": {"A": [[-1.0, 0.5], [0.0, -2.0]], "B": [[1.0], [1.0]], "C": [[1.0, 0.0]], "D": [[0.0]],
                        "dt": None},
             "frequencies": [0.1, 1.0, 10.0]}
PLANT = {"schema": "robust-pi/plant@1", "dt": None, "A": [[-1.0]], "B1": [[1.0]], "B2": [[1.0]], "C1": [[1.0]],
         "C2": [[1.0]], "D11": [[0.0]], "D12": [[1.0]], "D21": [[1.0]], "D22": [[0.0]]}
GAINS = {"schema": "robust-pi/gains@1", "kind": "fixed", "kp": 5.0, "ki": 5.0, "control_period": 0.005}
CONTROLLER = {"schema": "robust-pi/controller@1", "kind": "state-space", "dt": 0.005, "A": [[0.9]], "B": [[1.0]],
              "C": [[0.5]], "D": [[2.0]], "input": "e", "output": "value", "order": 1}

#: How each kind of file is given to the tool (``{file}`` the corpus file, ``{out}`` a fresh folder).
VERBS = {
    "mu": ["mu", "{file}", "--out", "{out}/result.json", "--quiet"],
    "plant": ["hinfstruct", "{file}", "--structure", "pi", "--out", "{out}/result.json", "--quiet"],
    "scenario": ["simulate", "{file}", "--manoeuvre", "strafe-step", "--out", "{out}", "--quiet"],
    "formulation": ["tune", "--formulation", "{file}", "--out", "{out}", "--quiet"],
    "gains": ["export-c", "{file}", "--out", "{out}", "--quiet"],
    "controller": ["compare", "--controller", "{file}", "--manoeuvre", "strafe-step", "--out", "{out}", "--quiet"],
    "certificate": ["check", "{file}", "--quiet"],
}


@dataclass(frozen=True)
class Case:
    """One hostile file: its name under corpus/<kind>/, its bytes, the key and reason expected."""

    kind: str
    name: str
    content: bytes
    key: str | None          #: key path the message must name (None: a file-level error, e.g. syntax)
    reason: str              #: regex of the reason that follows the key
    what: str                #: one line: what is hostile about the file
    known_failure: str | None = None
    args: tuple[str, ...] | None = None   #: another command line than VERBS[kind]


def js(document) -> bytes:
    """JSON text (NaN and inf become the literals Python's json emits); large documents on one line."""
    text = json.dumps(document, indent=1)
    return ((text if len(text) < 4000 else json.dumps(document)) + "\n").encode()


def edit(document: dict, path: tuple, value) -> dict:
    """A deep copy of ``document`` with the entry at ``path`` set (``DELETE`` removes it)."""
    doc = json.loads(json.dumps(document))
    node = doc
    for step in path[:-1]:
        node = node[step]
    if value is DELETE:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return doc


DELETE = object()


def once(text: str, old: str, new: str) -> bytes:
    """Replace exactly one occurrence of ``old`` (a case cannot silently change nothing)."""
    assert text.count(old) == 1, f"{old!r} occurs {text.count(old)} times"
    return text.replace(old, new).encode()


NAN = float("nan")
INF = float("inf")
NOT_JSON_NUMBER = r"is not finite: NaN, Infinity and numbers beyond 1\.8e308 are not JSON numbers"
TWICE = r"key given more than once"


def mu_cases() -> list[Case]:
    m = MU_MATRIX
    s = MU_SYSTEM
    return [
        Case("mu", "empty.json", b"", None, r"invalid JSON at line 1 column 1", "empty file"),
        Case("mu", "trailing-comma.json", js(m)[:-3] + b",}\n", None, r"invalid JSON at line \d+ column \d+",
             "syntax error: a trailing comma"),
        Case("mu", "top-level-list.json", b"[1, 2, 3]\n", None, r"expected a JSON object at the top level",
             "a list instead of an object"),
        Case("mu", "nan-literal.json", js(edit(m, ("matrix", "re", 0, 1), NAN)), r"matrix.re[0][1]",
             NOT_JSON_NUMBER, "NaN literal (Python's json accepts it, RFC 8259 does not)"),
        Case("mu", "infinity-literal.json", js(edit(s, ("system", "A", 1, 1), -INF)), "system.A[1][1]",
             NOT_JSON_NUMBER, "-Infinity literal in the state matrix"),
        Case("mu", "overflow-1e309.json", js(m).replace(b"0.4", b"1e309"), "matrix.re[1][1]", NOT_JSON_NUMBER,
             "a number beyond the largest double (parsed as inf)"),
        Case("mu", "ragged-matrix.json", js(edit(m, ("matrix", "re", 1), [0.1])), "matrix.re",
             r"ragged matrix: row lengths \[1, 2\]", "ragged rows"),
        Case("mu", "re-im-shapes.json", js(edit(m, ("matrix", "im"), [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])),
             "matrix", r"re has shape \(2, 2\) but im has shape \(2, 3\)", "re and im of different shapes"),
        Case("mu", "matrix-vs-blocks.json", js(edit(m, ("blocks",), [[1, 1], [1, 1], [1, 1]])), "matrix",
             r"3|shape|rows", "a 2x2 matrix for three 1x1 blocks"),
        Case("mu", "string-entry.json", js(edit(m, ("matrix", "re", 0, 0), "0.5")), "matrix.re",
             r"entry \[0\]\[0\] is str, expected a number", "a number written as a string"),
        Case("mu", "bool-entry.json", js(edit(m, ("matrix", "im", 1, 1), True)), "matrix.im",
             r"entry \[1\]\[1\] is bool, expected a number", "a boolean as a matrix entry"),
        Case("mu", "unknown-key.json", js(edit(m, ("matrx",), m["matrix"])), "matrx", r"unknown key",
             "misspelt key"),
        Case("mu", "schema-v2.json", js(edit(m, ("schema",), "robust-pi/mu-problem@2")), "schema",
             r"unknown schema version '2'", "a schema version this tool does not know"),
        Case("mu", "blocks-wrong-type.json", js(edit(m, ("blocks",), "complex")), "blocks", r"expected|list",
             "blocks given as a string"),
        Case("mu", "duplicate-key.json", js(m).replace(b'"matrix": {', b'"matrix": {"re": [[9]], "im": [[9]]}, "matrix": {'),
             "matrix", TWICE, "the same key twice in one object (the last would silently win)"),
        Case("mu", "system-shapes.json", js(edit(s, ("system", "B"), [[1.0], [1.0], [1.0]])), "system.B",
             r"inconsistent shapes", "B with more rows than A"),
        Case("mu", "negative-frequency.json", js(edit(s, ("frequencies", 1), -1.0)), "frequencies",
             r"entry \[1\] must be a finite number >= 0", "a negative frequency"),
        Case("mu", "huge-frequency-discrete.json",
             js(edit(edit(s, ("system", "dt"), 0.01), ("frequencies", 2), 1e308)), "frequencies",
             r"entry \[2\] = 1e\+308 exceeds pi/dt", "a frequency of 1e308 rad/s beyond Nyquist"),
        Case("mu", "tiny-dt-negative.json", js(edit(s, ("system", "dt"), -1e-308)), "system.dt",
             r"dt must be null or a positive number", "a negative sample time of -1e-308 s"),
    ]


def plant_cases() -> list[Case]:
    p = PLANT
    return [
        Case("plant", "missing-D22.json", js(edit(p, ("D22",), DELETE)), "D22", r"missing required key",
             "D22 left out (an implicit zero hides dimension errors)"),
        Case("plant", "B1-rows.json", js(edit(p, ("B1",), [[1.0], [2.0]])), "B1", r"shape \(2, 1\), expected \(1, 1\)", "B1 with 2 rows for 1 state"),
        Case("plant", "nan-literal.json", js(edit(p, ("A", 0, 0), NAN)), "A[0][0]", NOT_JSON_NUMBER,
             "NaN literal in A"),
        Case("plant", "dt-negative.json", js(edit(p, ("dt",), -0.01)), "dt",
             r"expected null or a positive number of seconds", "negative sample time"),
        Case("plant", "dt-string.json", js(edit(p, ("dt",), "0.01 s")), "dt",
             r"expected null or a positive number of seconds", "sample time with a unit in a string"),
        Case("plant", "unknown-key.json", js(edit(p, ("D33",), [[0.0]])), "D33", r"unknown key", "a tenth matrix"),
        Case("plant", "wrong-kind.json", js(edit(p, ("schema",), "robust-pi/mu-problem@1")), "schema",
             r"expected 'robust-pi/plant@N', got 'robust-pi/mu-problem@1'", "a mu problem's schema tag"),
        Case("plant", "names-not-list.json", js(edit(p, ("w_names",), "w")), "w_names", r"expected a list of strings",
             "signal names as one string"),
        Case("plant", "duplicate-key.json", js(p).replace(b'"A": [', b'"A": [[-5.0]], "A": ['), "A", TWICE,
             "A given twice"),
        Case("plant", "dt-overflow.json", js(p).replace(b'"dt": null', b'"dt": 1e309'), "dt", NOT_JSON_NUMBER,
             "a sample time beyond the largest double (parsed as inf)"),
    ]


def scenario_cases() -> list[Case]:
    sc = SCENARIO
    return [
        Case("scenario", "empty.toml", b"", "schema", r"missing required key", "empty file"),
        Case("scenario", "duplicate-key.toml",
             once(sc, 'mass = { nominal = 4.0,', 'mass = { nominal = 5.0, range = [3.0, 6.0], unit = "kg" }\n'
                  'mass = { nominal = 4.0,'), None,
             r"TOML syntax error: Cannot overwrite a value \(at line 19, column \d+\)",
             "robot.mass given twice (TOML forbids it)"),
        Case("scenario", "nan-mass.toml", once(sc, "mass = { nominal = 4.0,", "mass = { nominal = nan,"),
             "robot.mass.nominal", r"expected a finite number, got nan", "nan (a TOML float literal) as the mass"),
        Case("scenario", "inf-inertia.toml", once(sc, "inertia = { nominal = 0.055, range = [0.03, 0.10]",
                                                  "inertia = { nominal = 0.055, range = [0.03, inf]"),
             "robot.inertia.range[1]", r"expected a finite number, got inf", "inf as the upper end of a range"),
        Case("scenario", "huge-mass.toml",
             once(sc, "mass = { nominal = 4.0, range = [3.0, 6.0]", "mass = { nominal = 1e308, range = [3.0, 1e308]"),
             "robot.mass.nominal", r"", "a mass of 1e308 kg"),
        Case("scenario", "tiny-period.toml", once(sc, 'control_period = { value = 5.0, unit = "ms" }',
                                                  'control_period = { value = 1e-308, unit = "ms" }'),
             "firmware.control_period.value", r"must lie in", "a control period of 1e-308 ms"),
        Case("scenario", "unknown-unit.toml", once(sc, 'half_track = { nominal = 0.095, range = [0.093, 0.097], unit = "m" }',
                                                   'half_track = { nominal = 0.095, range = [0.093, 0.097], unit = "furlong" }'),
             "robot.half_track.unit", r"unit 'furlong' does not measure 'm'", "a unit the tool does not know"),
        Case("scenario", "schema-v9.toml", once(sc, 'schema = "robust-pi/scenario@1"', 'schema = "robust-pi/scenario@9"'),
             "schema", r"expected 'robust-pi/scenario@1', got 'robust-pi/scenario@9'",
             "a schema version this tool does not know"),
        Case("scenario", "range-as-string.toml", once(sc, "range = [3.0, 6.0]", 'range = "3..6"'),
             "robot.mass.range", r"expected a list of numbers, got a string", "a range written as a string"),
        Case("scenario", "curve-lengths.toml", once(sc, 'vy = { t = [0.0, 0.1], value = [0.0, 0.3]',
                                                    'vy = { t = [0.0, 0.1], value = [0.0]'),
             "manoeuvres.strafe-step.vy.value", r"expected 2 numbers, got 1", "a curve with 2 times and 1 value"),
        Case("scenario", "not-utf8.toml", b"schema = \"robust-pi/scenario@1\"\nname = \"\xff\xfe\"\n", None,
             r"not UTF-8 text", "bytes that are not UTF-8"),
        Case("scenario", "syntax.toml", once(sc, "[motor]", "[motor"), None, r"TOML syntax error",
             "an unclosed table header"),
        Case("scenario", "formulation-as-scenario.toml", FORMULATION.encode(), "schema",
             r"this is a formulation file", "the shipped formulation given where a scenario is expected"),
    ]


def formulation_cases() -> list[Case]:
    f = FORMULATION
    return [
        Case("formulation", "empty.toml", b"", "schema", r"missing required key", "empty file"),
        Case("formulation", "scenario-as-formulation.toml", SCENARIO.encode(), "schema",
             r"this is a scenario file", "the shipped scenario given where a formulation is expected"),
        Case("formulation", "duplicate-table.toml", f"{f}\n[solver]\nseed = 1\n".encode(), None,
             r"TOML syntax error", "[solver] twice (TOML forbids it)"),
        Case("formulation", "points-string.toml", once(f, "points = 30", 'points = "30"'), "frequency.points",
             r"expected an integer", "an integer written as a string"),
        Case("formulation", "nan-goal.toml", once(f, "goal = 1.0", "goal = nan"), "objective.goal",
             r"expected a finite number", "nan as the goal"),
        Case("formulation", "kp-range-short.toml", once(f, "kp_range = [0.5, 200.0]", "kp_range = [0.5]"),
             "controller.kp_range", r"expected \[lo, hi\]", "a range with one end"),
        Case("formulation", "unknown-weight.toml", once(f, "uncertainty_scale = 1.0",
                                                        "uncertainty_scale = 1.0\nnoise = { num = [1.0], den = [1.0] }"),
             "weights.noise", r"unknown key", "a weight the formulation does not have"),
        Case("formulation", "schema-v2.toml", once(f, 'schema = "robust-pi/formulation@1"',
                                                   'schema = "robust-pi/formulation@2"'), "schema",
             r"expected 'robust-pi/formulation@1', got 'robust-pi/formulation@2'",
             "a schema version this tool does not know"),
        Case("formulation", "huge-frequency.toml", once(f, "max = 628.0", "max = 1e308"), "frequency.max", r"Nyquist|pi/T",
             "a design grid up to 1e308 rad/s (beyond the control period's Nyquist frequency)"),
        Case("formulation", "tiny-tolerance.toml", once(f, "tolerance = 1e-3", "tolerance = 1e-308"),
             "solver.tolerance", r"double precision cannot reach", "a solver tolerance of 1e-308 (below double precision)"),
    ]


def gains_cases() -> list[Case]:
    g = GAINS
    return [
        Case("gains", "empty.json", b"", None, r"invalid JSON at line 1 column 1", "empty file"),
        Case("gains", "not-utf8.json", b'{"schema": "robust-pi/gains@1", "kind": "fixed\xe9"}\n', None,
             r"not UTF-8 text \(byte 46\)", "Latin-1 text, not UTF-8"),
        Case("gains", "nan-kp.json", js(edit(g, ("kp",), NAN)), "kp", NOT_JSON_NUMBER, "NaN literal as Kp"),
        Case("gains", "kp-string.json", js(edit(g, ("kp",), "5.0")), "kp", r"expected a number, got a string",
             "Kp written as a string"),
        Case("gains", "huge-kp.json", js(edit(g, ("kp",), 1e308)), "kp", r"does not fit a single-precision float",
             "Kp = 1e308 1/s: no float32 firmware constant can hold it"),
        Case("gains", "unknown-key.json", js(edit(g, ("kd",), 0.1)), "kd", r"unknown key", "a derivative gain"),
        Case("gains", "scheduled.json", js(edit(g, ("kind",), "scheduled")), "axes", r"missing required key",
             "fixed gains relabelled as a schedule: no breakpoint axes"),
        Case("gains", "period-mismatch.json", js(edit(g, ("control_period",), 0.01)), "control_period",
             r"gains are for T = 0.01 s but the scenario's control period is 0.005 s", "gains for another period"),
        Case("gains", "duplicate-key.json", js(g).replace(b'"kp": 5.0', b'"kp": 500.0, "kp": 5.0'), "kp", TWICE,
             "Kp given twice"),
        Case("gains", "controller-as-gains.json", js(CONTROLLER), "schema",
             r"expected 'robust-pi/gains@N', got 'robust-pi/controller@1'", "a controller file given as gains"),
        Case("gains", "provenance-key.json", js(edit(g, ("provenance",), {"author": "x"})), "provenance.author",
             r"unknown key", "an unknown provenance field"),
        Case("gains", "negative-ki.json", js(edit(g, ("ki",), -1e-308)), "ki", r"must be >= 0",
             "a tiny negative Ki"),
    ]


def controller_cases() -> list[Case]:
    c = CONTROLLER
    return [
        Case("controller", "ragged-A.json", js(edit(edit(c, ("A",), [[0.9, 0.0], [0.1]]), ("order",), 2)), "A",
             r"ragged matrix", "ragged A"),
        Case("controller", "B-shape.json", js(edit(c, ("B",), [[1.0, 2.0]])), "B", r"B must be 1 x 1",
             "B with two inputs"),
        Case("controller", "kind.json", js(edit(c, ("kind",), "transfer-function")), "kind",
             r"unknown controller kind", "a transfer function where a state space is expected"),
        Case("controller", "dt-infinity.json", js(edit(c, ("dt",), INF)), "dt", NOT_JSON_NUMBER,
             "Infinity as the control period"),
        Case("controller", "dt-zero.json", js(edit(c, ("dt",), 0)), "dt", r"positive", "a zero control period"),
        Case("controller", "schema-v3.json", js(edit(c, ("schema",), "robust-pi/controller@3")), "schema",
             r"unknown schema version '3'", "a schema version this tool does not know"),
    ]


def certificate_cases() -> list[Case]:
    cert = CERTIFICATE
    whole = js(cert)
    return [
        Case("certificate", "truncated.json", whole[: len(whole) // 2], None, r"invalid JSON at line \d+",
             "a file cut in the middle (an interrupted copy)"),
        Case("certificate", "nan-scaling.json", js(edit(cert, ("proof", "pieces", 0, "D", 0, "re", 0, 0), NAN)),
             "proof.pieces[0].D[0].re[0][0]", NOT_JSON_NUMBER, "NaN literal in a D scaling"),
        Case("certificate", "schema-v2.json", js(edit(cert, ("schema",), "robust-pi/certificate@2")), "schema",
             r"unknown schema version '2'", "a schema version this tool does not know"),
        Case("certificate", "unknown-key.json", js(edit(cert, ("signature",), "trust me")), "signature",
             r"unknown key", "an extra top-level key"),
        Case("certificate", "missing-proof.json", js(edit(cert, ("proof",), DELETE)), "proof",
             r"missing required key", "no proof"),
        Case("certificate", "ragged-A.json", js(edit(cert, ("system", "A", 2), [0.0, 1.0])), "system.A",
             r"ragged", "a ragged closed-loop A"),
        Case("certificate", "claim-kind.json", js(edit(cert, ("claim", "kind"), "robust-happiness")), "claim.kind",
             r"expected one of \['robust-stability', 'robust-performance'\]", "a claim kind the checker does not know"),
        Case("certificate", "margin-string.json", js(edit(cert, ("claim", "margin"), "1.57")), "claim.margin",
             r"expected a number, got a string \('1\.57'\)", "the margin as a string"),
        Case("certificate", "blocks-vs-B.json", js(edit(edit(cert, ("claim", "uncertainty", "blocks"), [[-1, 0], [1, 1]]),
                                                      ("claim", "uncertainty", "names"), ["k", "unmodelled"])),
             "system.B", r"expected shape \(5, 2\) \(from A and the blocks\), got \(5, 3\)", "two blocks for a three-channel closed loop"),
        Case("certificate", "negative-beta.json", js(edit(cert, ("claim", "beta"), -1e-308)), "claim.beta", r"",
             "a negative level beta"),
        Case("certificate", "gains-as-certificate.json", js(GAINS), "schema", r"robust-pi/gains@1",
             "a gains file given as a certificate"),
    ]


def all_cases() -> list[Case]:
    return (mu_cases() + plant_cases() + scenario_cases() + formulation_cases() + gains_cases() + controller_cases()
            + certificate_cases())


def manifest(cases: list[Case]) -> str:
    """MANIFEST.toml text: one [[case]] table per file, in the order above."""
    lines = ["# Hostile-input corpus: generated by tests/hostile/make_corpus.py (edit that, then re-run it).",
             "# {file} is the corpus file, {out} a fresh folder that must not exist after the run.",
             "# match: a regex the one-line error message must match (it names the file and the key path).", ""]
    for case in cases:
        args = list(case.args or VERBS[case.kind])
        prefix = r"^robust-pi: error: \{file\}: "
        match = prefix + (re.escape(case.key) + ": " if case.key else "") + (f".*{case.reason}" if case.reason else "")
        lines += ["[[case]]", f"file = {_toml(f'{case.kind}/{case.name}')}", f"kind = {_toml(case.kind)}",
                  f"what = {_toml(case.what)}", f"args = [{', '.join(_toml(a) for a in args)}]", "exit = 2",
                  f"key = {_toml(case.key or '')}", f"match = {_toml(match)}"]
        if case.known_failure:
            lines.append(f"known_failure = {_toml(case.known_failure)}")
        lines.append("")
    return "\n".join(lines)


def _toml(text: str) -> str:
    return json.dumps(text, ensure_ascii=False)   # a JSON string is a valid TOML basic string


def main() -> None:
    cases = all_cases()
    names = [f"{c.kind}/{c.name}" for c in cases]
    assert len(set(names)) == len(names), "two cases share a file name"
    if CORPUS.exists():
        shutil.rmtree(CORPUS)
    for case in cases:
        path = CORPUS / case.kind / case.name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(case.content)
    (CORPUS / "MANIFEST.toml").write_text(manifest(cases), encoding="utf-8")
    print(f"wrote {len(cases)} cases to {CORPUS}")


if __name__ == "__main__":
    main()
