"""`robust-pi mu`: results, and exit 2 with no output file for each kind of bad input."""

import json

import numpy as np
import pytest

from robust_pi.cli.main import run

GOOD = {"schema": "robust-pi/mu-problem@1", "blocks": [[1, 0], [1, 0]],
        "matrix": {"re": [[2.0, 2.0], [-1.0, -1.0]], "im": [[0.0, 0.0], [0.0, 0.0]]}}
SYSTEM = {"schema": "robust-pi/mu-problem@1", "blocks": [[1, 1]],
          "system": {"A": [[-1.0, 0.0], [1.0, -2.0]], "B": [[1.0], [0.0]], "C": [[0.0, 3.0]], "D": [[0.0]], "dt": None},
          "frequencies": list(np.logspace(-2, 2, 40))}


def _write(tmp_path, doc, name="p.json"):
    path = tmp_path / name
    path.write_text(doc if isinstance(doc, str) else json.dumps(doc))
    return path


def test_matrix_problem_writes_result(tmp_path, capsys):
    out = tmp_path / "r.json"
    assert run(["mu", str(_write(tmp_path, GOOD)), "--out", str(out), "--quiet", "--json"]) == 0
    doc = json.loads(out.read_text())
    assert doc["schema"] == "robust-pi/mu-result@1"
    assert doc["upper"] == pytest.approx(3.0, rel=1e-6) and doc["lower"] == pytest.approx(3.0, rel=1e-6)
    assert json.loads(capsys.readouterr().out) == doc
    delta = np.array(doc["perturbation"]["re"]) + 1j * np.array(doc["perturbation"]["im"])
    m = np.array(GOOD["matrix"]["re"])
    assert abs(np.linalg.det(np.eye(2) - m @ delta)) < 1e-9


def test_system_problem_has_peak_and_coverage(tmp_path):
    out = tmp_path / "r.json"
    assert run(["mu", str(_write(tmp_path, SYSTEM)), "--out", str(out), "--quiet"]) == 0
    doc = json.loads(out.read_text())
    # M(s) = 3/((s+1)(s+2)): one full block gives |M|, peak |M(0)| = 1.5; peak.upper is the
    # level proven at every frequency, (1 + coverage margin 1e-3) times the largest grid value
    assert doc["peak"]["grid_upper"] == pytest.approx(1.5, rel=1e-9)
    assert 1.5 <= doc["peak"]["upper"] <= 1.5 * (1 + 1e-3) * (1 + 1e-12)
    assert doc["coverage"]["all_frequencies"] is True
    assert doc["coverage"]["kind"] == "every-frequency-in-intervals"


def _bad(**changes):
    doc = json.loads(json.dumps(GOOD))
    for key, value in changes.items():
        if value is None:
            doc.pop(key)
        else:
            doc[key] = value
    return doc


BAD = [
    (_bad(blocks=[[1, 0], [2, 0]]), "shape"),
    (_bad(blocks=[[-2, 2]]), "real full block"),
    (_bad(blocks=[[0, 0], [1, 0]]), "zero-size"),
    (_bad(matrix={"re": [[2.0, float("nan")], [-1.0, -1.0]], "im": [[0, 0], [0, 0]]}), "not finite"),
    (_bad(matrix={"re": [[2.0, 2.0], [-1.0, -1.0]], "im": [[0, float("inf")], [0, 0]]}), "not finite"),
    (_bad(matrix={"re": [[2.0, 2.0], [-1.0]], "im": [[0, 0], [0, 0]]}), "ragged"),
    (_bad(matrix={"re": [[2.0, 2.0], [-1.0, -1.0]], "im": [[0, 0]]}), "shape"),
    (_bad(matrix={"re": [[2.0, "x"], [-1.0, -1.0]], "im": [[0, 0], [0, 0]]}), "str"),
    (_bad(schema="robust-pi/mu-problem@7"), "unknown schema version"),
    (_bad(extra=1), "unknown key"),
    (_bad(matrix=None), "exactly one"),
    ({"schema": "robust-pi/mu-problem@1"}, "missing required key"),
    (_bad(frequencies=[1.0]), "needs a 'system'"),
]


@pytest.mark.parametrize("doc, match", BAD)
def test_bad_input_exits_2_without_output(tmp_path, capsys, doc, match):
    text = json.dumps(doc)  # NaN / Infinity literals, as Python's json writes and reads them
    out = tmp_path / "r.json"
    assert run(["mu", str(_write(tmp_path, text)), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert match in err and "p.json" in err
    assert not out.exists()


def test_bad_system_shapes_and_frequencies(tmp_path, capsys):
    doc = json.loads(json.dumps(SYSTEM))
    doc["blocks"] = [[1, 0], [1, 0]]
    assert run(["mu", str(_write(tmp_path, doc)), "--out", str(tmp_path / "r.json")]) == 2
    assert "system" in capsys.readouterr().err
    doc = json.loads(json.dumps(SYSTEM))
    doc["frequencies"] = [1.0, -2.0]
    assert run(["mu", str(_write(tmp_path, doc)), "--out", str(tmp_path / "r.json")]) == 2
    assert "frequencies" in capsys.readouterr().err
    assert not (tmp_path / "r.json").exists()


def test_invalid_json_exits_2(tmp_path, capsys):
    assert run(["mu", str(_write(tmp_path, "{not json")), "--out", str(tmp_path / "r.json")]) == 2
    assert "invalid JSON" in capsys.readouterr().err


def test_solver_failure_exits_3_without_output(tmp_path, monkeypatch, capsys):
    """The LMI path (the default mixed path is solver-free, so select the LMI one)."""
    import functools

    from robust_pi.cli import mu_cmd
    from robust_pi.errors import NumericalFailure
    from robust_pi.mu import lmi

    monkeypatch.setattr(mu_cmd, "MuOptions", functools.partial(mu_cmd.MuOptions, mixed="lmi"))

    def fail(self, m, beta):
        raise NumericalFailure("mixed mu upper bound (D-G LMI)", "Clarabel status 'optimal_inaccurate'")

    monkeypatch.setattr(lmi.DGProblem, "solve", fail)
    doc = _bad(blocks=[[-1, 0], [1, 0]], matrix={"re": [[1.0, 2.0], [0.5, 1.0]], "im": [[0.3, 0.0], [1.0, 0.2]]})
    out = tmp_path / "r.json"
    assert run(["mu", str(_write(tmp_path, doc)), "--out", str(out)]) == 3
    assert "optimal_inaccurate" in capsys.readouterr().err
    assert not out.exists()


def test_discrete_mixed_system_problem(tmp_path, capsys):
    from robust_pi.mu.examples import heading_loop

    system, structure = heading_loop(dt=0.01)
    doc = {"schema": "robust-pi/mu-problem@1", "blocks": structure.to_blk(),
           "system": {"A": system.a.tolist(), "B": system.b.tolist(), "C": system.c.tolist(), "D": system.d.tolist(),
                      "dt": 0.01},
           "frequencies": list(np.logspace(-2, np.log10(300.0), 40))}
    assert run(["mu", str(_write(tmp_path, doc)), "--json", "--quiet", "--seed", "3"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["dt"] == 0.01 and result["nominally_stable"] is True
    assert result["peak"]["lower"] <= result["peak"]["upper"]
    assert result["coverage"]["kind"] == "every-frequency-in-intervals"
    assert result["coverage"]["intervals"][-1]["high"] == pytest.approx(np.pi / 0.01)


INTEGRATOR = {"schema": "robust-pi/mu-problem@1", "blocks": [[1, 1]],
              "system": {"A": [[0.0, 1.0], [0.0, -1.0]], "B": [[0.0], [1.0]], "C": [[1.0, 0.0]], "D": [[0.0]],
                         "dt": None},
              "frequencies": list(np.logspace(-1, 1, 20))}


def test_system_without_an_all_frequency_bound_exits_1_and_names_the_unproven_intervals(tmp_path, capsys):
    """M(s) = 1/(s(s+1)) is unbounded at w = 0: no interval is proven, so no peak upper bound is
    reported (CONTRACT: exit 1), the result is still written and lists what is unproven."""
    out = tmp_path / "r.json"
    assert run(["mu", str(_write(tmp_path, INTEGRATOR)), "--out", str(out)]) == 1
    doc = json.loads(out.read_text())
    assert "upper" not in doc["peak"] and doc["peak"]["grid_upper"] > 0
    assert doc["coverage"]["kind"] == "grid-points-only" and not doc["coverage"]["all_frequencies"]
    assert doc["coverage"]["unproven_intervals"][0]["low"] == 0.0
    err = capsys.readouterr().err
    assert err.startswith("no peak upper bound") and "Warning" not in err


def test_system_problem_stderr_is_one_summary_line(tmp_path, capsys):
    from robust_pi.mu.examples import heading_loop

    system, structure = heading_loop(dt=0.005)
    doc = {"schema": "robust-pi/mu-problem@1", "blocks": structure.to_blk(),
           "system": {"A": system.a.tolist(), "B": system.b.tolist(), "C": system.c.tolist(), "D": system.d.tolist(),
                      "dt": 0.005}}
    assert run(["mu", str(_write(tmp_path, doc)), "--out", str(tmp_path / "r.json")]) == 0
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("peak mu upper") and "at every frequency" in err
