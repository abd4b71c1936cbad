"""`export-c --simulation METRICS`: gains that `simulate` flags (a run unstable or oscillating), or a
simulation of other gains or another scenario, are refused with exit 2 naming both files and
nothing written, unless --allow-mismatch, which both generated files and --json then record.
The simulations are real `simulate` runs of one manoeuvre (nominal parameters)."""

import json
from pathlib import Path

import pytest

from robust_pi.cli.main import run

SMOOTH = (15.478231898170776, 19.105354603503585)   # a tuned PI: not flagged on strafe-step
FLAGGED = (0.5, 200.0)                               # integral-dominated: unstable and oscillating there


def _gains(folder: Path, kp: float, ki: float, name: str = "gains.json") -> Path:
    path = folder / name
    path.write_text(json.dumps({"schema": "robust-pi/gains@1", "kind": "fixed", "kp": kp, "ki": ki,
                                "control_period": 0.005}))
    return path


@pytest.fixture(scope="module")
def simulations(tmp_path_factory):
    """gains file -> its simulate metrics.json, for the smooth and the flagged PI."""
    base = tmp_path_factory.mktemp("export-simulation")
    made = {}
    for label, (kp, ki) in (("smooth", SMOOTH), ("flagged", FLAGGED)):
        gains = _gains(base, kp, ki, f"{label}.json")
        out = base / f"sim-{label}"
        code = run(["simulate", "--gains", str(gains), "--manoeuvre", "strafe-step", "--quiet", "--out", str(out)])
        assert code == (1 if label == "flagged" else 0)
        made[label] = (gains, out / "metrics.json")
    return made


def _export(gains: Path, metrics: Path, out: Path, *extra: str) -> int:
    return run(["export-c", str(gains), "--simulation", str(metrics), "--out", str(out), "--quiet", *extra])


def _edited(metrics: Path, edit, folder: Path) -> Path:
    """A copy of the metrics document in ``folder``/metrics.json with ``edit`` applied to it."""
    document = json.loads(metrics.read_text())
    edit(document)
    path = folder / "metrics.json"
    path.write_text(json.dumps(document))
    return path


def test_gains_the_simulation_does_not_flag_are_exported(simulations, tmp_path):
    gains, metrics = simulations["smooth"]
    assert _export(gains, metrics, tmp_path / "fw") == 0
    assert "EXPORTED DESPITE" not in (tmp_path / "fw" / "robust_pi_heading.h").read_text()


def test_flagged_gains_are_refused_naming_both_files(simulations, tmp_path, capsys):
    gains, metrics = simulations["flagged"]
    assert _export(gains, metrics, tmp_path / "fw") == 2
    err = capsys.readouterr().err
    assert str(gains) in err and str(metrics) in err and "flags gains" in err and "--allow-mismatch" in err
    assert "strafe-step: 1 unstable, 1 oscillating" in err and "Traceback" not in err
    assert not (tmp_path / "fw").exists()


def test_flagged_gains_exported_with_the_override_say_so(simulations, tmp_path, capsys):
    gains, metrics = simulations["flagged"]
    assert _export(gains, metrics, tmp_path / "fw", "--allow-mismatch", "--json") == 0
    record = json.loads(capsys.readouterr().out)
    assert any("flags gains" in words for words in record["overrides"])
    for name in ("robust_pi_heading.h", "robust_pi_heading.c"):
        text = (tmp_path / "fw" / name).read_text()
        assert text.startswith("/* EXPORTED DESPITE A MISMATCH") and "metrics.json flags gains" in text
        assert str(tmp_path) not in text            # file names only: the bytes name no folder


def test_a_simulation_of_other_gains_is_refused(simulations, tmp_path, capsys):
    _, metrics = simulations["smooth"]
    other = _gains(tmp_path, SMOOTH[0] * (1 + 2**-40), SMOOTH[1])   # compared exactly, as written
    assert _export(other, metrics, tmp_path / "fw") == 2
    err = capsys.readouterr().err
    assert "about other gains" in err and str(other) in err and str(metrics) in err
    assert not (tmp_path / "fw").exists()


def test_a_simulation_of_another_scenario_is_refused(simulations, tmp_path, capsys):
    gains, metrics = simulations["smooth"]
    moved = _edited(metrics, lambda d: d["simulated"].update(scenario_sha256="ab" * 32), tmp_path)
    assert _export(gains, moved, tmp_path / "fw") == 2
    err = capsys.readouterr().err
    assert "ran scenario" in err and str(moved) in err and str(gains) in err


@pytest.mark.parametrize("edit, words", [
    (lambda d: d.pop("simulated"), "does not record which gains"),
    (lambda d: d["simulated"].update(heading_loop=False), "without the heading loop"),
])
def test_a_simulation_about_no_gains_is_refused(simulations, tmp_path, capsys, edit, words):
    gains, metrics = simulations["smooth"]
    path = _edited(metrics, edit, tmp_path)
    assert _export(gains, path, tmp_path / "fw") == 2
    assert words in capsys.readouterr().err


@pytest.mark.parametrize("edit, key", [
    (lambda d: d.update(schema="robust-pi/comparison@1"), "schema"),
    (lambda d: d["manoeuvres"]["strafe-step"].update(unstable_runs="0"), "manoeuvres.strafe-step.unstable_runs"),
])
def test_a_malformed_simulation_is_bad_input_whatever_the_override(simulations, tmp_path, capsys, edit, key):
    gains, metrics = simulations["smooth"]
    path = _edited(metrics, edit, tmp_path)
    assert _export(gains, path, tmp_path / "fw", "--allow-mismatch") == 2
    err = capsys.readouterr().err
    assert f"{path}: {key}" in err and not (tmp_path / "fw").exists()


def test_a_schedule_cannot_be_tied_to_a_simulation(simulations, tmp_path, capsys):
    _, metrics = simulations["smooth"]
    schedule = tmp_path / "sched.json"
    schedule.write_text(json.dumps({"schema": "robust-pi/gains@1", "kind": "scheduled", "control_period": 0.005,
                                    "axes": {"e_y": [0.0, 0.5], "de_y": [0.0]},
                                    "kp": [[10.0], [12.0]], "ki": [[5.0], [6.0]]}))
    assert _export(schedule, metrics, tmp_path / "fw") == 2
    assert "--simulation" in capsys.readouterr().err and not (tmp_path / "fw").exists()
