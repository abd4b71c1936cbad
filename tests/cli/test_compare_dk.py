"""`robust-pi compare` without --controller: the full-order D-K controller as tune designs it (from the D-K
cache, robust_pi.fullorder.cache), and the large-disturbance figures (the study's Figure 9 pair)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from robust_pi.cli.main import run
from robust_pi.export.controller import controller_document
from robust_pi.fullorder import cache
from robust_pi.scenario import default_scenario_path, load_scenario
from robust_pi.fullorder.design import design_inputs
from robust_pi.validation.compare_figures import LARGE_ALL, LARGE_PAIR

T = 0.005
KP, KI = 6.0, 4.0


def _pi_as_state_space(kp=KP, ki=KI):
    """K(z) = Kp + Ki T z/(z − 1) (value = K e): the incremental PI as a controller@1 document."""
    return controller_document([[1.0]], [[1.0]], [[ki * T]], [[kp + ki * T]], dt=T)


@pytest.fixture(scope="module")
def inputs():
    path = default_scenario_path()
    return design_inputs(load_scenario(path), path)


def _gains(tmp_path):
    path = tmp_path / "gains.json"
    path.write_text(json.dumps({"schema": "robust-pi/gains@1", "kind": "fixed", "kp": KP, "ki": KI}))
    return path


def test_cache_round_trip_and_what_it_refuses(inputs):
    problem, _, key = inputs
    assert cache.store(key, _pi_as_state_space()) is not None
    hit = cache.load(key, problem)
    assert hit is not None and np.array_equal(hit.D, [[KP + KI * T]])
    other = {**key, "seed": key["seed"] + 1}
    assert cache.load(other, problem) is None                        # no entry under another key
    cache.store(other, {**_pi_as_state_space(), "dt": 2 * T})        # another sample time: not this design
    assert cache.load(other, problem) is None
    cache.store(other, _pi_as_state_space(kp=-KP))                   # positive feedback: F_l(G, K) unstable
    assert cache.load(other, problem) is None
    cache.entry_path(other).write_text("{not json")
    assert cache.load(other, problem) is None


def test_key_follows_the_generalised_plant(inputs):
    from dataclasses import replace

    problem, _, key = inputs
    assert cache.cache_key(problem, formulation_sha256=key["formulation_sha256"], seed=key["seed"]) == key
    shifted = replace(problem, omega=problem.omega * 1.001)
    assert cache.cache_key(shifted, formulation_sha256=key["formulation_sha256"], seed=key["seed"]) != key


def test_without_controller_the_cached_design_is_compared_with_the_figure_pair(inputs, tmp_path, capsys):
    """The cached K (here the --gains PI as a state space) runs as full-order-dk: the same figures as the PI."""
    _, _, key = inputs
    cache.store(key, _pi_as_state_space())
    out = tmp_path / "out"
    assert run(["compare", "--manoeuvre", "wheel-unloaded", "--gains", str(_gains(tmp_path)), "--out", str(out)]) == 0
    assert f"full-order D-K controller from the cache ({cache.entry_path(key)})" in capsys.readouterr().err
    doc = json.loads((out / "metrics.json").read_text())
    assert set(doc["controllers"]) == {"traditional", "robust", "scheduled", "full-order-dk"}
    assert doc["unavailable"] == {}
    dk = doc["controllers"]["full-order-dk"]
    assert dk["controller"]["order"] == 1 and "full-order-dk-v1" in dk["controller"]["source"]
    robust = doc["controllers"]["robust"]["manoeuvres"]["wheel-unloaded"]
    assert dk["manoeuvres"]["wheel-unloaded"]["iae_deg_s"] == pytest.approx(robust["iae_deg_s"], rel=1e-6)
    for name in (LARGE_PAIR, LARGE_ALL):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    report = (out / "report.md").read_text()
    assert f"`{LARGE_PAIR}`" in report and f"`{LARGE_ALL}`" in report and "Figure 9" in report


def test_no_large_disturbance_manoeuvre_means_no_such_figure(inputs, tmp_path):
    _, _, key = inputs
    cache.store(key, _pi_as_state_space())
    out = tmp_path / "out"
    assert run(["compare", "--manoeuvre", "strafe-step", "--gains", str(_gains(tmp_path)), "--out", str(out),
                "--quiet"]) == 0
    assert not (out / LARGE_PAIR).exists() and not (out / LARGE_ALL).exists()
    assert "No large-disturbance figures" in (out / "report.md").read_text()


@pytest.mark.slow
def test_cold_compare_designs_the_full_order_controller(tmp_path, monkeypatch):
    """A fresh cache: compare designs K by D-K (order 3 after truncation on the default scenario) and caches it."""
    monkeypatch.setenv("ROBUST_PI_CACHE", str(tmp_path / "cache"))
    out = tmp_path / "out"
    assert run(["compare", "--manoeuvre", "wheel-unloaded", "--gains", str(_gains(tmp_path)), "--out", str(out),
                "--quiet"]) == 0
    dk = json.loads((out / "metrics.json").read_text())["controllers"]["full-order-dk"]
    assert dk["controller"]["order"] == 3 and dk["margins"]["corners_stable"]
    assert list((tmp_path / "cache").glob("dk-*.json"))


def test_a_failed_design_is_listed_as_unavailable_not_replaced(tmp_path, monkeypatch):
    """A numerical failure of the D-K design (exit 3 in tune) leaves compare's other three controllers."""
    import robust_pi.fullorder.design as fod
    from robust_pi.errors import NumericalFailure

    def fail(*args, **kwargs):
        raise NumericalFailure("full-order D-K", "no controller stabilised the true discrete plant")

    monkeypatch.setattr(fod, "designed_controller", fail)
    out = tmp_path / "out"
    assert run(["compare", "--manoeuvre", "strafe-step", "--gains", str(_gains(tmp_path)), "--out", str(out),
                "--quiet"]) == 0
    doc = json.loads((out / "metrics.json").read_text())
    assert set(doc["controllers"]) == {"traditional", "robust", "scheduled"}
    assert "no controller stabilised" in doc["unavailable"]["full-order-dk"]
    assert "**full-order-dk**: not run: the full-order D-K design failed" in (out / "report.md").read_text()
