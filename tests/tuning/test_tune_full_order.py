"""The full-order D-K tune (formulations/full-order-dk-v1.toml): a smaller run on the development
heading loop (fast) and the CLI run on the default scenario (slow).

Both check what the run writes against what it claims: controller.json is the controller the
verdict is about (its continuous block maps to it by Tustin), the certificate, when written, passes
the exact check and names that file by its sha256, μ is labelled a grid bound unless certified, and
the exit code / ``goal_met`` follow the certificate alone."""

from __future__ import annotations

import json
from pathlib import Path

import control
import numpy as np
import pytest

from robust_pi.cli.main import run
from robust_pi.export.controller import read_controller
from robust_pi.formulation.loader import load_formulation
from robust_pi.io.digest import sha256_bytes

REPO = Path(__file__).resolve().parents[2]
FULL = REPO / "formulations" / "full-order-dk-v1.toml"


def _small_formulation(tmp_path: Path) -> Path:
    text = FULL.read_text()
    for old, new in (("points = 30", "points = 8"), ("dk_iterations = 8", "dk_iterations = 1"),
                     ("restarts = 2", "restarts = 0"), ("patience = 2", "patience = 1")):
        assert old in text
        text = text.replace(old, new)
    path = tmp_path / "small.toml"
    path.write_text(text)
    return path


def _dev_problem(formulation):
    """A TuneProblem on the development loop (tuning.dev_heading) with the formulation's weights and grid."""
    from robust_pi.scenario import default_scenario_path, load_scenario
    from dev_heading import dev_loop
    from robust_pi.tuning.freqdata import design_grid
    from robust_pi.tuning.genplant import build_generalised_plant
    from robust_pi.tuning.pipeline import TuneProblem
    from robust_pi.tuning.stability import StabilityTest

    scenario, loop = load_scenario(default_scenario_path()), dev_loop()
    w, f = formulation.weights, formulation.frequency
    return TuneProblem(scenario=scenario, formulation=formulation, loop=loop,
                       gp=build_generalised_plant(loop, w.performance, w.effort, w.uncertainty_scale),
                       stable=StabilityTest.of(loop.corners + (loop.nominal,), loop.period),
                       omega=design_grid(f.lo, f.hi, f.points, loop.period),
                       baseline=(float(scenario.baseline.kp.value), float(scenario.baseline.ki.value)))


def _check_outputs(files: dict, summary: dict, period: float) -> dict:
    """What every full-order run must satisfy; returns controller.json as a dict."""
    from robust_pi.certificate.check.certificate import check_certificate

    for name in ("controller.json", "comparison.json", "report.md", "plots/mu.png", "plots/comparison.png"):
        assert name in files and files[name]
    controller = json.loads(files["controller.json"])
    assert controller["schema"] == "robust-pi/controller@1" and controller["dt"] == period
    assert controller["order"] == summary["order"] == len(controller["A"])
    assert controller["mu_peak"] == pytest.approx(summary["mu_grid"], rel=1e-12)
    A, B, C, D = (np.asarray(controller[k]) for k in "ABCD")
    c = controller["continuous"]
    back = control.c2d(control.ss(*(np.asarray(c[k]) for k in "ABCD")), period, method="tustin")
    for w in (0.1, 10.0):
        z = np.exp(1j * w * period)
        ref = complex(np.squeeze(control.ss(A, B, C, D, period)(z)))
        assert abs(complex(np.squeeze(back(z))) - ref) <= 1e-7 * max(1.0, abs(ref))
    report = files["report.md"].decode().splitlines()
    assert report[2] == f"**{summary['verdict']}**" and report[4] == "## What to flash"
    assert "## What it beats and what it risks" in report and "## The proof" in report
    assert "| controller | μ upper bound, design grid only |" in report
    assert summary["goal_met"] == (summary["mu_certified"] is not None and summary["mu_certified"] <= summary["goal"])
    if summary["mu_certified"] is None:
        assert "certificate.json" not in files and summary["certificate"] is None
    else:
        doc = json.loads(files["certificate.json"])
        assert check_certificate(doc).valid
        assert sha256_bytes(files["controller.json"]) in doc["system"]["source"]["note"]
        assert summary["mu_certified"] >= summary["mu_grid"] * (1 - 1e-9)   # proven level ≥ the grid bound
    comparison = json.loads(files["comparison.json"])
    assert set(comparison["controllers"]) == {"traditional", "robust", "full-order-dk"}
    assert comparison["controllers"]["full-order-dk"]["controller"]["order"] == summary["order"]
    return controller


def test_smaller_full_order_run_on_the_development_loop(tmp_path):
    """Design, grid μ, controller.json, validation and report on the small development loop; the
    every-frequency certification of a high-order loop takes minutes, so it is left to the slow test
    (here ``certify=False``: the verdict must then say that no certificate was attempted)."""
    from robust_pi.fullorder.run import run_on_problem

    path = _small_formulation(tmp_path)
    formulation = load_formulation(path)
    problem = _dev_problem(formulation)
    result = run_on_problem(problem, scenario_sha256="0" * 64, formulation_path=path, seed=0, validation_runs=1,
                            certify=False)
    summary = result.summary
    assert summary["structure"] == "full-order" and summary["dk_iterations"] <= 1
    assert not summary["goal_met"] and "no certification was attempted" in summary["verdict"]
    assert "certification was not attempted" in result.files["report.md"].decode()
    _check_outputs(result.files, summary, problem.gp.period)
    # the reported grid μ is the smaller of two valid upper bounds per frequency, so it is not above the
    # D-K's own verified bound of the kept controller (the D-G LMI alone), nor below zero
    assert 0.0 < summary["mu_grid"] <= min([h for h in summary["dk_history"] if h is not None]
                                           + [result.outcome.dk.mu_peak]) * 1.01
    assert summary["mu_grid"] <= result.outcome.dk.mu_peak * (1 + 1e-6)
    # the design is in the D-K cache, for compare (robust_pi.fullorder.cache)
    from robust_pi.fullorder import cache
    from robust_pi.io.digest import sha256_file

    hit = cache.load(cache.cache_key(problem, formulation_sha256=sha256_file(path), seed=0), problem)
    assert hit is not None and hit.document == json.loads(result.files["controller.json"])


@pytest.mark.slow
def test_tune_full_order_formulation_cli(tmp_path, capsys):
    out = tmp_path / "dk"
    code = run(["tune", "--formulation", str(FULL), "--out", str(out), "--quiet", "--json"])
    summary = json.loads(capsys.readouterr().out)
    files = {p.relative_to(out).as_posix(): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    _check_outputs(files, summary, 0.005)
    assert code == (0 if summary["goal_met"] else 1)
    if summary["certificate"]:
        assert run(["check", str(out / "certificate.json"), "--quiet"]) == (0 if summary["goal_met"] else 1)
    A, B, C, D, dt = read_controller(out / "controller.json")
    assert dt == 0.005 and A.shape == (summary["order"], summary["order"])
    gains = tmp_path / "pi.json"
    gains.write_text(json.dumps({"schema": "robust-pi/gains@1", "kind": "fixed", "kp": summary["pi"]["kp"],
                                 "ki": summary["pi"]["ki"]}))
    assert run(["compare", "--controller", str(out / "controller.json"), "--gains", str(gains), "--manoeuvre",
                "split-friction-launch", "--out", str(tmp_path / "cmp"), "--quiet"]) in (0, 1)
