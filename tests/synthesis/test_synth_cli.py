"""``robust-pi hinfstruct``: result document, exit codes 0/1/2/3, no output on bad input."""

import json

import numpy as np
import pytest

from robust_pi.cli.main import run
from robust_pi.errors import NumericalFailure
from robust_pi.synthesis.compleib import compleib_plant

from helpers_synth import DATA


@pytest.fixture()
def plant_file(tmp_path):
    entry = json.loads(DATA.read_text())["AC17"]
    path = tmp_path / "ac17.json"
    path.write_text(json.dumps(compleib_plant(entry).to_json()))
    return path


def test_static_run_writes_verified_result(plant_file, tmp_path, capsys):
    out = tmp_path / "result.json"
    code = run(["hinfstruct", str(plant_file), "--structure", "static", "--seed", "1", "--restarts", "1",
                "--out", str(out), "--json", "--quiet"])
    assert code == 0
    document = json.loads(out.read_text())
    assert document == json.loads(capsys.readouterr().out) | {"seconds": document["seconds"]}
    assert document["schema"] == "robust-pi/hinfstruct-result@1"
    assert document["stable"] and document["spectral_abscissa"] < 0
    assert document["gamma"] == pytest.approx(document["design_gamma"], rel=1e-6)
    assert np.shape(document["gains"]["K"]) == (1, 2)


def test_pi_structure_reports_kp_ki(plant_file, tmp_path):
    out = tmp_path / "pi.json"
    assert run(["hinfstruct", str(plant_file), "--structure", "pi", "--restarts", "1", "--out", str(out), "--quiet"]) == 0
    document = json.loads(out.read_text())
    assert set(document["gains"]) == {"Kp", "Ki"} and document["structure"] == "pi"


def bad(tmp_path, document, name="bad.json"):
    path = tmp_path / name
    path.write_text(json.dumps(document) if not isinstance(document, str) else document)
    return path


@pytest.mark.parametrize("edit, needle", [
    (lambda d: d.pop("A"), "A: missing required key"),
    (lambda d: d.update(gain=2), "gain: unknown key"),
    (lambda d: d.update(B2=[[1.0]]), "B2: shape"),
    (lambda d: d["C1"][0].__setitem__(0, 1e400), "C1[0][0]: inf is not finite"),
    (lambda d: d.update(dt="fast"), "dt: expected null or a positive number"),
])
def test_bad_plant_exits_2_without_output(plant_file, tmp_path, capsys, edit, needle):
    document = json.loads(plant_file.read_text())
    edit(document)
    path = bad(tmp_path, document)
    out = tmp_path / "never.json"
    assert run(["hinfstruct", str(path), "--out", str(out), "--quiet"]) == 2
    assert needle in capsys.readouterr().err and not out.exists()


def test_not_json_and_unknown_structure_exit_2(plant_file, tmp_path, capsys):
    assert run(["hinfstruct", str(bad(tmp_path, "{nope")), "--quiet"]) == 2
    assert "invalid JSON" in capsys.readouterr().err
    assert run(["hinfstruct", str(plant_file), "--structure", "lqg", "--quiet"]) == 2
    assert "unknown structure" in capsys.readouterr().err


def test_unstabilisable_plant_exits_1_with_best_abscissa(tmp_path):
    document = {"schema": "robust-pi/plant@1", "dt": None, "A": [[2.0]], "B1": [[1.0]], "B2": [[0.0]], "C1": [[1.0]],
                "C2": [[1.0]], "D11": [[0.0]], "D12": [[1.0]], "D21": [[0.0]], "D22": [[0.0]]}
    out = tmp_path / "r.json"
    assert run(["hinfstruct", str(bad(tmp_path, document)), "--out", str(out), "--quiet"]) == 1
    result = json.loads(out.read_text())
    assert result["status"] == "not_stabilised" and result["spectral_abscissa"] == pytest.approx(2.0)
    assert result["gamma"] is None and result["stable"] is False


def test_numerical_failure_exits_3_naming_the_step(plant_file, monkeypatch, capsys, tmp_path):
    import robust_pi.synthesis.solve as solve

    def broken(*args, **kwargs):
        raise NumericalFailure("verification", "Hamiltonian and slycot disagree")

    monkeypatch.setattr(solve, "verify", broken)
    out = tmp_path / "r.json"
    assert run(["hinfstruct", str(plant_file), "--restarts", "0", "--out", str(out), "--quiet"]) == 3
    assert "numerical failure in verification" in capsys.readouterr().err and not out.exists()


def test_help_lists_the_options(capsys):
    assert run(["hinfstruct", "--help"]) == 0
    text = capsys.readouterr().out
    for option in ("--structure", "--seed", "--out", "--json", "--quiet"):
        assert option in text


def test_discrete_heading_plant_gets_incremental_pi(tmp_path):
    """dt = T: the PI is the study's Kp + Ki T/(1 - z^-1); from zero gains with the plant's and
    the PI's integrators (a Jordan block at z = 1) and no random restart."""
    import control

    from robust_pi.synthesis.heading import HeadingProblem

    c = HeadingProblem(input_disturbance=True).partitioned()
    sys = control.ss(c.A, np.hstack([c.B1, c.B2]), np.vstack([c.C1, c.C2]), np.block([[c.D11, c.D12], [c.D21, c.D22]]))
    d = control.sample_system(sys, 0.005)
    nx = c.nx
    document = {"schema": "robust-pi/plant@1", "dt": 0.005, "A": d.A.tolist(), "B1": d.B[:, :2].tolist(),
                "B2": d.B[:, 2:].tolist(), "C1": d.C[:2].tolist(), "C2": d.C[2:].tolist(), "D11": d.D[:2, :2].tolist(),
                "D12": d.D[:2, 2:].tolist(), "D21": d.D[2:, :2].tolist(), "D22": d.D[2:, 2:].tolist()}
    assert len(document["A"]) == nx
    out = tmp_path / "r.json"
    assert run(["hinfstruct", str(bad(tmp_path, document, "d.json")), "--structure", "pi", "--restarts", "0",
                "--out", str(out), "--quiet"]) == 0
    result = json.loads(out.read_text())
    assert result["dt"] == 0.005 and result["stability_measure"] == "spectral radius - 1"
    assert result["stable"] and result["spectral_abscissa"] < 0 and result["gains"]["Ki"][0][0] > 0
