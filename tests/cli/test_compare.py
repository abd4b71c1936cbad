"""`robust-pi compare`: controllers side by side (robust-pi/comparison@1), and its bad input."""

from __future__ import annotations

import json

import pytest

from robust_pi.cli.main import run
from robust_pi.scenario import default_scenario_path, load_scenario

T = 0.005
KP, KI = 6.0, 4.0
LAUNCH = "split-friction-launch"


def _gains(tmp_path):
    path = tmp_path / "gains.json"
    path.write_text(json.dumps({"schema": "robust-pi/gains@1", "kind": "fixed", "kp": KP, "ki": KI}))
    return path


def _pi_controller(tmp_path, dt=T, name="controller.json"):
    """The same PI as --gains written as a state space K(z) = Kp + Ki T z/(z − 1) (value = K e)."""
    path = tmp_path / name
    path.write_text(json.dumps({"schema": "robust-pi/controller@1", "kind": "state-space", "dt": dt,
                                "A": [[1.0]], "B": [[1.0]], "C": [[KI * T]], "D": [[KP + KI * T]]}))
    return path


def test_compare_writes_every_controller_and_says_which_are_not_run(tmp_path):
    out = tmp_path / "out"
    code = run(["compare", "--manoeuvre", LAUNCH, "--gains", str(_gains(tmp_path)), "--controller",
                str(_pi_controller(tmp_path)), "--out", str(out), "--quiet"])
    assert code == 0
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["schema"] == "robust-pi/comparison@1"
    assert set(doc["controllers"]) == {"traditional", "robust", "scheduled", "full-order-dk"}
    assert doc["unavailable"] == {}
    shipped = doc["controllers"]["scheduled"]["controller"]
    assert shipped["kind"] == "scheduled" and "scheduled-pi-v1" in shipped["source"] and len(shipped["kp"]) == 5
    base = load_scenario(default_scenario_path()).baseline
    assert doc["controllers"]["traditional"]["controller"]["kp"] == pytest.approx(base.kp.value)
    assert doc["controllers"]["robust"]["controller"] == {"kind": "pi", "kp": KP, "ki": KI,
                                                         "source": f"gains file {tmp_path / 'gains.json'}"}
    robust, ss = (doc["controllers"][c]["manoeuvres"][LAUNCH] for c in ("robust", "full-order-dk"))
    # the PI written as a state space runs the same firmware loop: the same figures (rounding aside)
    for key in ("peak_heading_deg", "final_heading_deg", "iae_deg_s", "lateral_drift_m"):
        assert ss[key] == pytest.approx(robust[key], rel=1e-6, abs=1e-9)
    # a weak PI (6, 4) holds the launch less tightly than the SIMC baseline: the comparison tells them apart
    assert robust["peak_heading_deg"] > doc["controllers"]["traditional"]["manoeuvres"][LAUNCH]["peak_heading_deg"]
    # linear margins on the identified box: the PI and its state-space form are one controller
    mr, ms = (doc["controllers"][c]["margins"] for c in ("robust", "full-order-dk"))
    assert mr["corners_stable"] and ms["corners_stable"]
    assert ms["peak_sensitivity"] == pytest.approx(mr["peak_sensitivity"], rel=1e-9)
    assert ms["phase_margin_deg"] == pytest.approx(mr["phase_margin_deg"], rel=1e-9)
    assert doc["controllers"]["traditional"]["margins"]["peak_sensitivity"] > 1.0
    report = (out / "report.md").read_text()
    assert "**scheduled**: gain-scheduled incremental PI" in report and f"## {LAUNCH}" in report
    assert "| full-order-dk |" in report and "| scheduled |" in report
    assert "## Linear margins on the identified plant" in report
    assert (out / "plots" / "heading.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_same_seed_gives_identical_files(tmp_path, capsys):
    args = ["compare", "--manoeuvre", "heading-step", "--gains", str(_gains(tmp_path)), "--controller",
            str(_pi_controller(tmp_path)), "--quiet", "--json"]
    assert run([*args, "--out", str(tmp_path / "a")]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert run([*args, "--out", str(tmp_path / "b")]) == 0
    for name in ("metrics.json", "report.md", "plots/heading.png"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
    assert printed == json.loads((tmp_path / "a" / "metrics.json").read_text())
    assert set(printed["controllers"]) == {"traditional", "robust", "scheduled", "full-order-dk"}


@pytest.mark.parametrize("make, key", [
    (lambda p: ["--controller", str(_pi_controller(p, dt=0.01))], "dt"),
    (lambda p: ["--controller", str(p / "missing.json")], "missing.json"),
    (lambda p: ["--manoeuvre", "no-such-manoeuvre"], "no-such-manoeuvre"),
])
def test_bad_input_exits_2_without_output(tmp_path, capsys, make, key):
    out = tmp_path / "out"
    code = run(["compare", "--gains", str(_gains(tmp_path)), "--out", str(out), "--quiet", *make(tmp_path)])
    assert code == 2 and not out.exists()
    assert key in capsys.readouterr().err


def test_bad_gains_file_is_named(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"schema": "robust-pi/gains@1", "kind": "fixed", "kp": -1.0, "ki": 0.0}))
    assert run(["compare", "--gains", str(bad), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "kp" in err and not (tmp_path / "o").exists()


def test_monte_carlo_runs_use_the_same_draws_for_every_controller(tmp_path):
    out = tmp_path / "out"
    assert run(["compare", "--manoeuvre", "strafe-step", "--runs", "3", "--seed", "5", "--gains", str(_gains(tmp_path)),
                "--controller", str(_pi_controller(tmp_path)), "--out", str(out), "--quiet"]) == 0
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["runs"] == 3 and doc["seed"] == 5
    robust, ss = (doc["controllers"][c]["manoeuvres"]["strafe-step"] for c in ("robust", "full-order-dk"))
    assert robust["runs"] == ss["runs"] == 3
    assert ss["iae_deg_s"] == pytest.approx(robust["iae_deg_s"], rel=1e-6)   # same draws: same worst case
    assert "3 parameter draws" in (out / "report.md").read_text()


@pytest.mark.slow
def test_without_gains_the_robust_pi_is_designed_here(tmp_path):
    out = tmp_path / "out"
    assert run(["compare", "--manoeuvre", "weak-motor", "--controller", str(_pi_controller(tmp_path)), "--out",
                str(out), "--quiet"]) == 0
    robust = json.loads((out / "metrics.json").read_text())["controllers"]["robust"]["controller"]
    assert robust["kind"] == "pi" and robust["kp"] > 0 and "D-K design" in robust["source"]


def test_a_schedule_file_is_compared_and_equal_nodes_give_the_fixed_pi(tmp_path):
    """--schedule runs the given table; a table whose nodes all hold the --gains PI gives its figures exactly."""
    from robust_pi.export.gains import schedule_document

    path = tmp_path / "schedule.json"
    path.write_text(json.dumps(schedule_document(e_breakpoints=[0.0, 0.1], de_breakpoints=[0.0, 0.01],
                                                 kp=[[KP, KP]] * 2, ki=[[KI, KI]] * 2, period=T)))
    out = tmp_path / "out"
    assert run(["compare", "--manoeuvre", LAUNCH, "--gains", str(_gains(tmp_path)), "--schedule", str(path),
                "--controller", str(_pi_controller(tmp_path)),
                "--out", str(out), "--quiet"]) == 0
    doc = json.loads((out / "metrics.json").read_text())
    scheduled, robust = (doc["controllers"][c] for c in ("scheduled", "robust"))
    assert scheduled["manoeuvres"] == robust["manoeuvres"]
    assert scheduled["controller"]["source"] == f"schedule file {path}"
    assert scheduled["margins"]["peak_sensitivity"] == pytest.approx(robust["margins"]["peak_sensitivity"], rel=1e-12)


def test_bad_schedule_file_exits_2_naming_the_key(tmp_path, capsys):
    path = tmp_path / "schedule.json"
    path.write_text(json.dumps({"schema": "robust-pi/gains@1", "kind": "scheduled", "control_period": T,
                                "axes": {"e_y": [0.0, 0.1], "de_y": []}, "kp": [[1.0], [1.0]], "ki": [[1.0], [1.0]]}))
    out = tmp_path / "out"
    assert run(["compare", "--gains", str(_gains(tmp_path)), "--schedule", str(path), "--out", str(out), "--quiet"]) == 2
    assert f"{path}: axes.de_y" in capsys.readouterr().err and not out.exists()
