"""Formulation loader: the shipped default, and every bad-input case names its key (exit 2)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from robust_pi.cli.main import run
from robust_pi.errors import BadInputError
from robust_pi.formulation.loader import default_formulation_path, load_formulation

REPO = Path(__file__).resolve().parents[2]
DEFAULT = REPO / "formulations" / "robust-pi-v1.toml"
SHIPPED = REPO / "formulations" / "robust-pi-maxkp-v1.toml"


def test_shipped_default_is_byte_identical_to_the_repository_file():
    assert default_formulation_path().read_bytes() == DEFAULT.read_bytes()
    shipped_maxkp = default_formulation_path().parent / SHIPPED.name
    assert shipped_maxkp.read_bytes() == SHIPPED.read_bytes()


def test_default_loads_with_its_documented_values():
    f = load_formulation(DEFAULT)
    assert (f.name, f.kind, f.objective.kind, f.controller.structure) == (
        "robust-pi-v1", "fixed", "robust-performance-mu", "incremental-pi")
    assert f.schedule is None and f.frequency.lo < f.frequency.hi


def _variant(tmp_path: Path, old: str, new: str) -> Path:
    text = DEFAULT.read_text()
    assert old in text
    path = tmp_path / "f.toml"
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize("old,new,key,match", [
    ("performance = { num = [45.0, 90.0], den = [1.0, 5.002, 0.01] }",
     "performance = { num = [1.0, 0.0, 0.0, 4.0], den = [1.0, 5.002, 0.01] }",
     "weights.performance", "non-proper"),
    ("effort = { num = [0.1], den = [1.0] }", "effort = { num = [0.1], den = [1.0, -2.0] }", "weights.effort.den", "unstable"),
    ("min = 0.001", "min = 700.0", "frequency", "empty frequency range"),
    ('kind = "robust-performance-mu"', 'kind = "robust-mu-magic"', "objective.kind", "unknown value"),
    ("[solver]", "[schedule]\ne_breakpoints = [0.0, 0.1]\nde_breakpoints = [0.0, 0.01]\n\n[solver]", "schedule",
     "only allowed"),
    ("restarts = 2", "restarts = \"two\"", "solver.restarts", "expected an integer"),
    ("restarts = 2", "restarts = 2\nbogus = 1", "solver.bogus", "unknown key"),
    ("kp_range = [0.5, 200.0]", "kp_range = [200.0, 0.5]", "controller.kp_range", "empty range"),
])
def test_bad_formulations_name_the_key(tmp_path, old, new, key, match):
    path = _variant(tmp_path, old, new)
    with pytest.raises(BadInputError, match=match) as info:
        load_formulation(path)
    assert info.value.key == key and info.value.source == str(path)


def test_toml_syntax_error_is_bad_input(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("schema = \n")
    with pytest.raises(BadInputError, match="TOML syntax error"):
        load_formulation(path)


def test_cli_exit_2_on_bad_formulation_and_writes_nothing(tmp_path, capsys):
    path = _variant(tmp_path, "min = 0.001", "min = 700.0")
    out = tmp_path / "out"
    assert run(["tune", "--formulation", str(path), "--out", str(out), "--quiet"]) == 2
    assert "frequency" in capsys.readouterr().err
    assert not out.exists()


def test_schedule_grid_is_accepted_only_for_the_scheduled_kind(tmp_path):
    path = _variant(tmp_path, 'kind = "fixed"', 'kind = "scheduled"')
    with pytest.raises(BadInputError, match="needs a schedule grid"):
        load_formulation(path)
    text = path.read_text().replace("[solver]", "[schedule]\ne_breakpoints = [0.0, 0.05, 0.2]\n"
                                    "de_breakpoints = [0.0, 0.01]\n\n[solver]", 1)
    path.write_text(text)
    f = load_formulation(path)
    assert f.schedule.e_breakpoints == (0.0, 0.05, 0.2)
    assert run(["tune", "--formulation", str(path), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    assert not (tmp_path / "o").exists()


def test_identification_section_sets_runs_and_corners(tmp_path):
    f = load_formulation(DEFAULT)
    assert (f.identification.runs, f.identification.corners) == (16, False)
    covering = load_formulation(REPO / "formulations" / "robust-pi-covering-v1.toml")
    assert (covering.identification.runs, covering.identification.corners) == (16, True)
    assert covering.objective.performance == "maximise"
    path = _variant(tmp_path, "[solver]", "[identification]\ncorners = \"yes\"\n\n[solver]")
    with pytest.raises(BadInputError, match="true or false") as info:
        load_formulation(path)
    assert info.value.key == "identification.corners"
    path = _variant(tmp_path, "[solver]", "[identification]\nruns = 0\n\n[solver]")
    with pytest.raises(BadInputError) as info:
        load_formulation(path)
    assert info.value.key == "identification.runs"


def test_identification_pole_map_is_linear_by_default_and_checked(tmp_path):
    assert load_formulation(DEFAULT).identification.pole_map == "linear"
    path = _variant(tmp_path, "[solver]", "[identification]\npole_map = \"rational\"\n\n[solver]")
    assert load_formulation(path).identification.pole_map == "rational"
    path = _variant(tmp_path, "[solver]", "[identification]\npole_map = \"moebius\"\n\n[solver]")
    with pytest.raises(BadInputError, match="linear, rational") as info:
        load_formulation(path)
    assert info.value.key == "identification.pole_map"


def test_identification_misfit_is_rate_additive_by_default_and_checked(tmp_path):
    assert load_formulation(DEFAULT).identification.misfit == "rate-additive"
    covering = load_formulation(REPO / "formulations" / "robust-pi-covering-maxkp-v1.toml").identification
    assert covering.misfit == "relative" and covering.corners and covering.pole_map == "rational"
    path = _variant(tmp_path, "[solver]", "[identification]\nmisfit = \"multiplicative\"\n\n[solver]")
    with pytest.raises(BadInputError, match="rate-additive, relative") as info:
        load_formulation(path)
    assert info.value.key == "identification.misfit"


SCHEDULED = REPO / "formulations" / "scheduled-pi-v1.toml"


def test_shipped_schedule_formulation_is_byte_identical_and_has_node_tables():
    assert (default_formulation_path().parent / SCHEDULED.name).read_bytes() == SCHEDULED.read_bytes()
    f = load_formulation(SCHEDULED)
    s = f.schedule
    assert f.kind == "scheduled" and len(s.kp) == len(s.e_breakpoints) and len(s.ki[0]) == len(s.de_breakpoints)
    # the |Δe_y| axis reaches the clamped turn rate u_max T_c (3 rad/s at 5 ms)
    assert s.de_breakpoints[-1] == pytest.approx(3.0 * 0.005)


@pytest.mark.parametrize("edit, key, message", [
    ("drop a kp row", "schedule.kp", "expected 5 rows"),
    ("short kp row", "schedule.kp[2]", "expected 4 numbers"),
    ("negative ki", "schedule.ki[2][1]", "must be >= 0"),
])
def test_schedule_node_table_errors_name_the_key(tmp_path, edit, key, message):
    text = SCHEDULED.read_text()
    edits = {"drop a kp row": ("kp = [[18.112, 18.112, 18.112, 18.112],\n      [18.112, 18.112, 18.112, 18.112],",
                               "kp = [[18.112, 18.112, 18.112, 18.112],"),
             "short kp row": ("[102.0, 102.0, 51.0, 30.6]", "[102.0, 102.0, 51.0]"),
             "negative ki": ("ki = [[12.5, 12.5, 12.5, 12.5],\n      [12.5, 12.5, 12.5, 12.5],\n      [15.0, 15.0, 15.0, 15.0],",
                             "ki = [[12.5, 12.5, 12.5, 12.5],\n      [12.5, 12.5, 12.5, 12.5],\n      [15.0, -1.0, 15.0, 15.0],")}
    old, new = edits[edit]
    assert old in text
    text = text.replace(old, new, 1)
    path = tmp_path / "f.toml"
    path.write_text(text)
    with pytest.raises(BadInputError, match=rf"{re.escape(key)}: .*{message}"):
        load_formulation(path)


JOINT = REPO / "formulations" / "scheduled-pi-joint-v1.toml"


def test_shipped_joint_schedule_formulation_is_byte_identical_and_asks_for_the_joint_design():
    assert (default_formulation_path().parent / JOINT.name).read_bytes() == JOINT.read_bytes()
    s = load_formulation(JOINT).schedule
    assert s.joint is not None and s.joint.smoothness > 0 and len(s.joint.level) == len(s.e_breakpoints)
    assert len(s.joint.kp_weight) == len(s.e_breakpoints) and len(s.joint.ki_weight[0]) == len(s.de_breakpoints)


@pytest.mark.parametrize("old, new, key, message", [
    ("smoothness = 0.1", "smoothness = -0.1", "schedule.joint.smoothness", "must be >= 0"),
    ("smoothness = 0.1\n", "", "schedule.joint.smoothness", "missing required key"),
    ("map_points = 20", "map_points = 2", "schedule.joint.map_points", r"integer in \[4, 64\]"),
    ("kp_weight = [[1.0, 1.0, 1.0], ", "kp_weight = [", "schedule.joint.kp_weight", "expected 5 rows"),
    ("map_points = 20", "points = 20", "schedule.joint.points", "unknown key"),
    ("level = [[1.0, 1.0, 1.0], ", "level = [[0.0, 1.0, 1.0], ", "schedule.joint.level[0][0]", "must be > 0"),
])
def test_joint_design_errors_name_the_key(tmp_path, old, new, key, message):
    text = JOINT.read_text()
    assert old in text
    path = tmp_path / "f.toml"
    path.write_text(text.replace(old, new, 1))
    with pytest.raises(BadInputError, match=rf"{re.escape(key)}: .*{message}"):
        load_formulation(path)
