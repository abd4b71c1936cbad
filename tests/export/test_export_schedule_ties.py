"""export-c of a schedule whose named certificate summary (robust-pi/schedule-certificate@1) is about cells
certified for another scenario, or about other gains than the table's, is refused: exit 2 naming both files,
nothing written; ``--allow-mismatch`` exports and records why. A malformed summary is bad input whatever the
override; a summary of this scenario and these gains passes (robust_pi.export.schedule_ties)."""

from __future__ import annotations

import json

import pytest

from robust_pi.cli.main import run
from robust_pi.io.digest import sha256_file
from robust_pi.scenario import default_scenario_path, load_scenario

from helpers_schedule import KI, KP, schedule_doc, write_doc

FOREIGN = "f" * 64


def _own() -> dict:
    path = default_scenario_path()
    return {"scenario": load_scenario(path).name, "scenario_sha256": sha256_file(path)}


def _summary(provenance: dict, kp=KP, ki=KI) -> dict:
    """A summary with one entry per node (every node its own pair)."""
    nodes = [{"kp": kp[i][j], "ki": ki[i][j], "nodes": [[i, j]], "mu_grid": 0.5, "proven": False, "beta": None,
              "reason": "test", "certificate": None} for i in range(len(kp)) for j in range(len(kp[0]))]
    return {"schema": "robust-pi/schedule-certificate@1", "scope": "frozen-point guarantees only", "goal": 1.0,
            "summary": "0 of 12 nodes", "nodes": nodes, "sector": {}, "provenance": provenance}


def _files(tmp_path, summary) -> tuple:
    gains = write_doc(tmp_path, schedule_doc(certificate="schedule-certificate.json", provenance=_own()))
    named = tmp_path / "schedule-certificate.json"
    named.write_text(summary if isinstance(summary, str) else json.dumps(summary))
    return gains, named


def _export(gains, out, *flags) -> int:
    return run(["export-c", str(gains), "--out", str(out), "--quiet", *flags])


def test_summary_of_this_scenario_and_these_gains_passes(tmp_path, capsys):
    gains, _ = _files(tmp_path, _summary(_own()))
    assert run(["export-c", str(gains), "--out", str(tmp_path / "fw"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["overrides"] == []


@pytest.mark.parametrize("case, words", [
    ("scenario", "were certified for scenario some-other-scenario (sha256 " + FOREIGN),
    ("gains", "is about other gains: node (1, 2)"),
    ("shape", "covers 11 of the table's 12 nodes"),
])
def test_summary_of_other_cells_is_refused_naming_both_files(tmp_path, capsys, case, words):
    if case == "scenario":
        summary = _summary({"scenario": "some-other-scenario", "scenario_sha256": FOREIGN})
    elif case == "gains":
        kp = [row[:] for row in KP]
        kp[1][2] *= 1.0 + 2.0 ** -50
        summary = _summary(_own(), kp=kp)
    else:
        summary = _summary(_own())
        summary["nodes"] = summary["nodes"][:-1]
    gains, named = _files(tmp_path, summary)
    out = tmp_path / "fw"
    for fixed in ((), ("--fixed-point",)):
        assert _export(gains, out, *fixed) == 2
        err = capsys.readouterr().err
        assert f"{gains}: certificate:" in err and str(named) in err and words in err and "Traceback" not in err
        assert not out.exists()
    assert run(["export-c", str(gains), "--out", str(out), "--json", "--allow-mismatch"]) == 0
    overrides = json.loads(capsys.readouterr().out)["overrides"]
    assert len(overrides) == 1 and words.split(" (sha256")[0] in overrides[0]
    assert (out / "robust_pi_heading.h").read_text().startswith("/* EXPORTED DESPITE A MISMATCH")


@pytest.mark.parametrize("summary, key", [
    ("{not json", None),
    ({"schema": "robust-pi/certificate@1"}, "schema"),
    ({"schema": "robust-pi/schedule-certificate@1", "nodes": {"kp": 1}}, "nodes"),
    ({"schema": "robust-pi/schedule-certificate@1", "nodes": [{"kp": 1.0}]}, "nodes[0]"),
])
def test_malformed_summary_is_bad_input_whatever_the_override(tmp_path, capsys, summary, key):
    gains, named = _files(tmp_path, summary)
    for flags in ((), ("--allow-mismatch",)):
        assert _export(gains, tmp_path / "fw", *flags) == 2
        err = capsys.readouterr().err
        assert str(named) in err and "Traceback" not in err
        if key is not None:
            assert f"{named}: {key}:" in err
        assert not (tmp_path / "fw").exists()
