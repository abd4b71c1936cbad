"""Bad logs and bad heading models: exit 2, the message names the file, line and column; nothing written."""

from __future__ import annotations

import json

import numpy as np
import pytest
from linear_log import prbs, simulate_yaw

from robust_pi.cli.main import run

TC = 0.005


def good_rows(n=200):
    u = prbs(np.random.default_rng(0), n, TC, 0.3, rest=0.1)
    y = np.degrees(simulate_yaw(u, TC, 1.0, 0.03, 0.005))
    return [[f"{i * TC:.6f}", f"{a:.6g}", f"{b:.6g}"] for i, (a, b) in enumerate(zip(u, y))]


def write(path, header, rows):
    path.write_text("\n".join([",".join(header)] + [",".join(r) for r in rows]) + "\n")


def edit(rows, i, j, value):
    rows = [list(r) for r in rows]
    rows[i][j] = value
    return rows


HEADER = ["t_s", "correction_rad_s", "yaw_deg"]
CASES = {
    "missing column": (["t_s", "correction_rad_s", "yaw"], good_rows(), ["line 1", "yaw_deg"]),
    "non-numeric": (HEADER, edit(good_rows(), 10, 1, "abc"), ["line 12", "correction_rad_s", "'abc'"]),
    "nan": (HEADER, edit(good_rows(), 20, 2, "nan"), ["line 22", "yaw_deg", "finite"]),
    "time goes back": (HEADER, edit(good_rows(), 30, 0, "0.1"), ["line 32", "t_s", "does not increase"]),
    "too short": (HEADER, good_rows(50), ["line 2", "at least 0.5 s"]),
    "wrong period": (HEADER, [[f"{i * 0.01:.6f}", r[1], r[2]] for i, r in enumerate(good_rows())],
                     ["line 3", "t_s", "control period is 5 ms"]),
    "missed sample": (HEADER, good_rows()[:40] + good_rows()[41:], ["line 42", "t_s", "10 ms"]),
    "no excitation": (HEADER, [[r[0], "0", "0"] for r in good_rows()], ["no excitation"]),
    "ragged": (HEADER, edit(good_rows(), 5, 2, "1,2"), ["line 7", "4 fields"]),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_log_exit_2(tmp_path, capsys, case):
    header, rows, words = CASES[case]
    log = tmp_path / "bad.csv"
    write(log, header, rows)
    out = tmp_path / "out"
    assert run(["identify", str(log), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert str(log) in err
    for w in words:
        assert w in err, (w, err)
    assert not out.exists()


def test_good_rows_pass(tmp_path):
    log = tmp_path / "good.csv"
    write(log, HEADER, good_rows())
    assert run(["identify", str(log), "--out", str(tmp_path / "out"), "--quiet"]) == 0


def model_doc(**change):
    doc = {"schema": "robust-pi/heading-model@1", "k": {"nominal": 1.0, "range": [0.9, 1.1]},
           "tau_s": {"nominal": 0.03, "range": [0.02, 0.04]}, "delay_s": {"nominal": 0.005, "range": [0.0, 0.01]},
           "period_s": 0.005, "residual": 0.05, "source": {"log": "x.csv", "sha256": "0" * 64, "runs": 1}}
    doc.update(change)
    return doc


@pytest.mark.parametrize("change, words", [
    ({"period_s": 0.01}, ["period_s", "10 ms"]),
    ({"k": {"nominal": 1.2, "range": [0.9, 1.1]}}, ["k", "lo <= nominal <= hi"]),
    ({"residual": 0.9}, ["residual", "does not describe"]),
    ({"source": {"log": "x.csv", "sha256": "zz", "runs": 1}}, ["source.sha256"]),
    ({"tau_s": {"nominal": 0.03}}, ["tau_s", "range"]),
])
def test_bad_model_exit_2(tmp_path, capsys, change, words):
    path = tmp_path / "plant.json"
    path.write_text(json.dumps(model_doc(**change)))
    out = tmp_path / "out"
    assert run(["tune", "--plant", str(path), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert str(path) in err
    for w in words:
        assert w in err, (w, err)
    assert not out.exists()
