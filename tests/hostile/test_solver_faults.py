"""Solver faults through the verbs that use the solver: exit 3 with a message naming the step, and
never a result, certificate or gains table that claims success.

The faults are injected by monkeypatching the library the step calls: cvxpy's ``Problem.solve``
(Clarabel returns an inaccurate or infeasible status, or raises ``SolverError``), LAPACK's
generalised Hermitian eigensolver (``scipy.linalg.eigh`` raises), CasADi's ``Function.__call__``
(the closed-loop evaluation raises, as CasADi does on an evaluation error, or returns NaN), and
slycot's ``ab13dd`` (raises ``SlycotError``). ``tune`` and ``certify`` identify the plant first
(minutes on a cold cache), so their cases are marked slow.
"""

from __future__ import annotations

import contextlib
import functools
import io
import json

import casadi as ca
import cvxpy as cp
import numpy as np
import pytest
import scipy.linalg
import slycot

from robust_pi.cli import mu_cmd
from robust_pi.cli.main import run
from robust_pi.mu.bounds import MuOptions
from robust_pi.scenario import default_scenario_path

#: A 2x2 matrix with a real scalar block and a complex one: its upper bound needs the D-G step.
MIXED = {"schema": "robust-pi/mu-problem@1", "blocks": [[-1, 0], [1, 1]],
         "matrix": {"re": [[0.5, 0.2], [0.1, 0.4]], "im": [[0.0, 0.1], [0.3, 0.0]]}}
#: A stable two-state partitioned plant on which hinfstruct finds a PI (exit 0 without faults).
PLANT = {"schema": "robust-pi/plant@1", "dt": None, "A": [[-1.0, 1.0], [0.0, -2.0]], "B1": [[1.0], [0.0]],
         "B2": [[0.0], [1.0]], "C1": [[1.0, 0.0]], "C2": [[1.0, 0.0]], "D11": [[0.0]], "D12": [[0.1]],
         "D21": [[0.1]], "D22": [[0.0]]}


def _write(path, document):
    path.write_text(json.dumps(document), encoding="utf-8")
    return path


def _clarabel(monkeypatch, outcome: str) -> None:
    """Every Clarabel solve ends with status ``outcome`` (or raises, for "solver_error")."""
    original = cp.Problem.solve

    def solve(self, *args, **kwargs):
        if kwargs.get("solver", args[0] if args else None) != cp.CLARABEL:
            return original(self, *args, **kwargs)
        if outcome == "solver_error":
            raise cp.error.SolverError("Solver 'CLARABEL' failed. Try another solver.")
        self._status = outcome
        return None

    monkeypatch.setattr(cp.Problem, "solve", solve)


def _one_line_failure(capsys, step: str) -> str:
    err = capsys.readouterr().err
    assert "Traceback" not in err
    line = err.strip()
    assert "\n" not in line and line.startswith(f"robust-pi: error: numerical failure in {step}"), line
    return line


@pytest.fixture
def mixed_problem(tmp_path):
    return _write(tmp_path / "mixed.json", MIXED)


@pytest.fixture
def plant(tmp_path):
    return _write(tmp_path / "plant.json", PLANT)


def test_fault_free_runs_succeed(mixed_problem, plant, tmp_path):
    """The fault cases below start from inputs that succeed without a fault."""
    assert run(["mu", str(mixed_problem), "--quiet", "--out", str(tmp_path / "mu.json")]) == 0
    assert run(["hinfstruct", str(plant), "--structure", "pi", "--quiet", "--out", str(tmp_path / "h.json")]) == 0
    assert json.loads((tmp_path / "h.json").read_text())["status"] == "success"


@pytest.mark.parametrize("outcome", [cp.OPTIMAL_INACCURATE, cp.INFEASIBLE_INACCURATE, "solver_error"])
def test_mu_dg_lmi_without_optimal_status_exits_3(monkeypatch, mixed_problem, tmp_path, capsys, outcome):
    """``mu`` with the cvxpy + Clarabel D-G search (MuOptions(mixed="lmi")): no status but optimal is used."""
    monkeypatch.setattr(mu_cmd, "MuOptions", functools.partial(MuOptions, mixed="lmi"))
    _clarabel(monkeypatch, outcome)
    out = tmp_path / "out" / "mu.json"
    assert run(["mu", str(mixed_problem), "--quiet", "--out", str(out)]) == 3
    line = _one_line_failure(capsys, "mixed mu upper bound (D-G LMI)")
    assert ("solver error" if outcome == "solver_error" else outcome) in line
    assert not (tmp_path / "out").exists()


def test_mu_eigensolver_failure_exits_3(monkeypatch, mixed_problem, tmp_path, capsys):
    """LAPACK fails on the pencil that certifies the upper bound: no bound is reported."""
    def eigh(*args, **kwargs):
        raise np.linalg.LinAlgError("the leading minor of order 1 of B is not positive definite")

    monkeypatch.setattr(scipy.linalg, "eigh", eigh)
    out = tmp_path / "out" / "mu.json"
    assert run(["mu", str(mixed_problem), "--quiet", "--out", str(out)]) == 3
    _one_line_failure(capsys, "mu upper bound check")
    assert not (tmp_path / "out").exists()


def _casadi_closed_loop(monkeypatch, fault: str) -> None:
    original = ca.Function.__call__

    def call(self, *args, **kwargs):
        if self.name() != "closed_loop":
            return original(self, *args, **kwargs)
        if fault == "raise":
            raise RuntimeError("Error in Function::call for 'closed_loop' [SXFunction] at .../function.cpp:1401:\n"
                               "Evaluation failed")
        return [ca.DM.nan(*value.shape) for value in original(self, *args, **kwargs)]

    monkeypatch.setattr(ca.Function, "__call__", call)


@pytest.mark.parametrize("fault", ["raise", "nan"])
def test_hinfstruct_casadi_failure_exits_3(monkeypatch, plant, tmp_path, capsys, fault):
    _casadi_closed_loop(monkeypatch, fault)
    out = tmp_path / "out" / "result.json"
    assert run(["hinfstruct", str(plant), "--structure", "pi", "--quiet", "--out", str(out)]) == 3
    _one_line_failure(capsys, "fixed-structure H-inf synthesis")
    assert not (tmp_path / "out").exists()


def _slycot_ab13dd_raises(monkeypatch) -> None:
    def ab13dd(*args, **kwargs):
        raise slycot.exceptions.SlycotError("ab13dd: the computation of the H-infinity norm did not converge", 2)

    monkeypatch.setattr(slycot, "ab13dd", ab13dd)


def test_hinfstruct_slycot_failure_claims_no_success(monkeypatch, plant, tmp_path, capsys):
    """Whatever the exit code, a result written with a failing norm routine claims no verified gamma."""
    _slycot_ab13dd_raises(monkeypatch)
    out = tmp_path / "result.json"
    code = run(["hinfstruct", str(plant), "--structure", "pi", "--quiet", "--out", str(out)])
    assert code != 0 and "Traceback" not in capsys.readouterr().err
    if out.exists():
        document = json.loads(out.read_text())
        assert document["status"] != "success" and document["gamma"] is None


def test_hinfstruct_slycot_failure_exits_3(monkeypatch, plant, tmp_path, capsys):
    _slycot_ab13dd_raises(monkeypatch)
    out = tmp_path / "out" / "result.json"
    assert run(["hinfstruct", str(plant), "--structure", "pi", "--quiet", "--out", str(out)]) == 3
    _one_line_failure(capsys, "H-infinity norm evaluation (slycot ab13dd)")
    assert not (tmp_path / "out").exists()


@pytest.fixture
def tuned_gains(tmp_path):
    """Gains of the default tune run (tests/certificate/data/README.md)."""
    return _write(tmp_path / "gains.json", {"schema": "robust-pi/gains@1", "kind": "fixed", "kp": 19.1289,
                                            "ki": 15.9548, "control_period": 0.005})


@pytest.mark.slow
def test_certify_with_inaccurate_clarabel_exits_3_and_writes_nothing(monkeypatch, tuned_gains, tmp_path, capsys):
    _clarabel(monkeypatch, cp.OPTIMAL_INACCURATE)
    out = tmp_path / "out" / "certificate.json"
    code = run(["certify", str(default_scenario_path()), "--gains", str(tuned_gains), "--out", str(out), "--quiet"])
    assert code == 3
    line = _one_line_failure(capsys, "certify (every level tried)")
    assert "KYP LMI solve" in line and "optimal_inaccurate" in line
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_certify_with_infeasible_clarabel_writes_no_certificate(monkeypatch, tuned_gains, tmp_path, capsys):
    """An infeasible status at every level is no certificate: exit 1 (not proven) or 3, nothing written."""
    _clarabel(monkeypatch, cp.INFEASIBLE)
    out = tmp_path / "out" / "certificate.json"
    code = run(["certify", str(default_scenario_path()), "--gains", str(tuned_gains), "--out", str(out), "--quiet"])
    assert code in (1, 3) and "Traceback" not in capsys.readouterr().err
    assert not out.exists()


@pytest.fixture(scope="module")
def tune_with_inaccurate_clarabel(tmp_path_factory):
    """One ``tune`` run in which every Clarabel solve is 'optimal_inaccurate': (exit code, stderr, out)."""
    out = tmp_path_factory.mktemp("tune-fault") / "out"
    with pytest.MonkeyPatch.context() as monkeypatch:
        _clarabel(monkeypatch, cp.OPTIMAL_INACCURATE)
        errors = io.StringIO()
        with contextlib.redirect_stderr(errors):
            code = run(["tune", "--out", str(out), "--quiet"])
    return code, errors.getvalue(), out


@pytest.mark.slow
def test_tune_with_inaccurate_clarabel_states_no_certified_level(tune_with_inaccurate_clarabel):
    code, err, out = tune_with_inaccurate_clarabel
    assert code in (1, 3) and "Traceback" not in err
    assert not (out / "certificate.json").exists()
    if (out / "gains.json").exists():
        assert "margin" not in json.loads((out / "gains.json").read_text())
        assert "No certificate" in (out / "report.md").read_text()


@pytest.mark.slow
def test_tune_with_inaccurate_clarabel_names_no_missing_certificate(tune_with_inaccurate_clarabel):
    _, _, out = tune_with_inaccurate_clarabel
    named = json.loads((out / "gains.json").read_text()).get("certificate") if (out / "gains.json").exists() else None
    assert named is None or (out / named).exists()


@pytest.mark.slow
def test_tune_with_inaccurate_clarabel_exits_3(tune_with_inaccurate_clarabel):
    code, err, out = tune_with_inaccurate_clarabel
    assert code == 3 and err.strip().startswith("robust-pi: error: numerical failure in ")
    assert not out.exists()
