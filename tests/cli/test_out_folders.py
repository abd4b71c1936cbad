"""``--out``: one default folder per verb, a folder on every verb (certify's old file form still
accepted), and what a verb says about a folder that already holds other files."""

from __future__ import annotations

import inspect
import json
from pathlib import Path
from types import SimpleNamespace

import pytest

from robust_pi.cli import certify_cmd, compare_cmd, export_c_cmd, simulate_cmd, tune_cmd
from robust_pi.cli.certify_cmd import certificate_target
from robust_pi.cli.main import run
from robust_pi.cli.out_folder import require_folder, survey
from robust_pi.errors import BadInputError

GAINS = {"schema": "robust-pi/gains@1", "kind": "fixed", "kp": 15.0, "ki": 19.0, "control_period": 0.005}
EXPECTED_DEFAULTS = {tune_cmd.tune: "robust-pi-tune", certify_cmd.certify: "robust-pi-certify",
                     simulate_cmd.simulate: "robust-pi-simulate", compare_cmd.compare: "robust-pi-compare",
                     export_c_cmd.export_c: "robust-pi-firmware"}


def _gains(folder: Path) -> Path:
    path = folder / "g.json"
    path.write_text(json.dumps(GAINS))
    return path


@pytest.mark.parametrize("verb", list(EXPECTED_DEFAULTS), ids=lambda f: f.__name__)
def test_each_verb_has_its_own_default_folder(verb):
    assert inspect.signature(verb).parameters["out"].default == Path(EXPECTED_DEFAULTS[verb])


def test_simulate_and_export_without_out_write_their_own_folders(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    gains = _gains(tmp_path)
    assert run(["simulate", "--manoeuvre", "strafe-step", "--gains", str(gains), "--quiet"]) == 0
    assert run(["export-c", str(gains), "--quiet"]) == 0
    assert (tmp_path / "robust-pi-simulate" / "metrics.json").is_file()
    assert sorted(p.name for p in (tmp_path / "robust-pi-firmware").iterdir()) == ["robust_pi_heading.c",
                                                                                    "robust_pi_heading.h"]
    assert not (tmp_path / "robust-pi-out").exists()


def test_certify_out_is_a_folder_and_a_json_path_is_the_deprecated_file_form(tmp_path):
    assert certificate_target(tmp_path / "c") == (tmp_path / "c" / "certificate.json", None)
    assert certificate_target(Path("robust-pi-certify"))[0] == Path("robust-pi-certify/certificate.json")
    target, note = certificate_target(tmp_path / "mine.JSON")
    assert target == tmp_path / "mine.JSON" and "deprecated" in note and "--out DIR writes DIR/certificate.json" in note
    folder = tmp_path / "odd.json"
    folder.mkdir()                                   # an existing folder is a folder, whatever its name
    assert certificate_target(folder) == (folder / "certificate.json", None)


def test_out_that_is_a_file_is_refused_before_any_work(tmp_path, capsys):
    blocker = tmp_path / "taken"
    blocker.write_text("x")
    with pytest.raises(BadInputError, match="not a folder"):
        require_folder(blocker)
    require_folder(tmp_path / "new")                 # not there yet: fine
    assert run(["tune", "--out", str(blocker), "--quiet"]) == 2
    assert f"{blocker}: --out: cannot write the outputs" in capsys.readouterr().err
    assert blocker.read_text() == "x"


def test_survey_of_an_empty_or_missing_folder_says_nothing(tmp_path):
    assert survey(tmp_path / "none", ["gains.json"]).notes("tune") == []
    (tmp_path / "gains.json").write_text("{}")
    (tmp_path / ".hidden").write_text("")
    assert survey(tmp_path, ["gains.json"]).notes("tune") == []


def test_survey_names_foreign_files_other_verbs_and_what_is_replaced(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    (tmp_path / "metrics.json").write_text(json.dumps({"schema": "robust-pi/comparison@1", "controllers": {}}))
    (tmp_path / "report.md").write_text("compare's report")
    (tmp_path / "plots").mkdir()
    (tmp_path / "plots" / "heading.png").write_bytes(b"")
    lines = survey(tmp_path, ["gains.json", "report.md", "plots/mu.png"]).notes("tune")
    assert len(lines) == 2
    assert "3 file(s) that tune does not write" in lines[0]
    assert all(name in lines[0] for name in ("notes.txt", "metrics.json", "plots/heading.png"))
    assert "outputs of robust-pi compare (metrics.json, report.md, plots/heading.png)" in lines[1]
    assert "replace report.md" in lines[1] and "./robust-pi-tune" in lines[1]


def test_simulate_outputs_are_recognised_and_own_outputs_are_not_foreign(tmp_path):
    (tmp_path / "metrics.json").write_text(json.dumps({"schema": "robust-pi/metrics@1", "manoeuvres": {}}))
    (tmp_path / "traces.csv").write_text("t_s\n")
    assert "outputs of robust-pi simulate (metrics.json, traces.csv)" in survey(tmp_path, []).notes("tune")[1]
    assert survey(tmp_path, ["metrics.json", "traces.csv"]).notes("simulate") == []


def _fake_tune(files: dict[str, bytes]):
    """run_tune replaced by a stub with the same result shape: the CLI's writing is what is tested."""
    def run_tune(*args, **kwargs):
        return SimpleNamespace(files=files, summary={"verdict": "stub verdict"}, goal_met=True)
    return run_tune


def test_tune_into_a_folder_with_foreign_files_says_so_and_writes_only_its_own(tmp_path, monkeypatch, capsys):
    import robust_pi.tuning.run

    own = {"gains.json": b"{}\n", "gains.csv": b"kp,ki\n", "report.md": b"# tune\n", "plots/mu.png": b"png"}
    monkeypatch.setattr(robust_pi.tuning.run, "run_tune", _fake_tune(own))
    out = tmp_path / "shared"
    out.mkdir()
    (out / "notes.txt").write_text("keep me")
    (out / "certificate.json").write_text("an older run's")
    (out / "robust_pi_heading.h").write_text("/* firmware */")
    assert run(["tune", "--out", str(out), "--quiet"]) == 0
    err = capsys.readouterr().err
    assert "robust-pi: note:" in err and "notes.txt" in err and "left as they are" in err
    assert "certificate.json from an earlier run" in err
    assert "outputs of robust-pi export-c (robust_pi_heading.h)" in err
    assert (out / "notes.txt").read_text() == "keep me" and (out / "certificate.json").read_text() == "an older run's"
    assert all((out / name).read_bytes() == data for name, data in own.items())
    assert sorted(p.name for p in out.iterdir()) == sorted(["notes.txt", "certificate.json", "robust_pi_heading.h",
                                                            "gains.json", "gains.csv", "report.md", "plots"])


def test_tune_into_a_fresh_folder_says_nothing_about_it(tmp_path, monkeypatch, capsys):
    import robust_pi.tuning.run

    monkeypatch.setattr(robust_pi.tuning.run, "run_tune", _fake_tune({"gains.json": b"{}\n"}))
    assert run(["tune", "--out", str(tmp_path / "fresh"), "--quiet"]) == 0
    assert "note:" not in capsys.readouterr().err
    assert run(["tune", "--out", str(tmp_path / "fresh"), "--quiet"]) == 0      # its own earlier output
    assert "note:" not in capsys.readouterr().err
