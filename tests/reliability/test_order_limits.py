"""A 200-state system for `mu` and a 200-state plant for `hinfstruct`: refused at once (exit 2,
the estimate and the flag to raise) when the lower time estimate exceeds --max-minutes. The
per-unit cost is patched here so the test does not time a 400x400 eigenproblem."""

import json

import numpy as np
import pytest

from robust_pi.cli.main import run
from robust_pi.io import limits
from robust_pi.mu import cost as mu_cost
from robust_pi.synthesis import cost as synth_cost

N = 200


def _stable(n, rng):
    a = rng.standard_normal((n, n)) / np.sqrt(n)
    return a - (np.max(np.linalg.eigvals(a).real) + 1.0) * np.eye(n)


@pytest.fixture()
def big(tmp_path):
    rng = np.random.default_rng(3)
    a = _stable(N, rng)
    mu = {"schema": "robust-pi/mu-problem@1", "blocks": [[1, 1], [1, 1]],
          "system": {"A": a.tolist(), "B": rng.standard_normal((N, 2)).tolist(), "C": rng.standard_normal((2, N)).tolist(),
                     "D": np.zeros((2, 2)).tolist(), "dt": None}}
    plant = {"schema": "robust-pi/plant@1", "dt": None, "A": a.tolist(), "B1": rng.standard_normal((N, 1)).tolist(),
             "B2": rng.standard_normal((N, 1)).tolist(), "C1": rng.standard_normal((1, N)).tolist(),
             "C2": rng.standard_normal((1, N)).tolist(), "D11": [[0.0]], "D12": [[0.1]], "D21": [[0.1]], "D22": [[0.0]]}
    paths = tmp_path / "mu.json", tmp_path / "plant.json"
    paths[0].write_text(json.dumps(mu))
    paths[1].write_text(json.dumps(plant))
    return paths


@pytest.fixture()
def unit_second(monkeypatch):
    monkeypatch.setattr(mu_cost, "eig_seconds", lambda order: 1.0)
    monkeypatch.setattr(synth_cost, "eig_seconds", lambda order: 1.0)


def test_mu_of_a_200_state_system_over_budget_is_refused(big, tmp_path, capsys, unit_second):
    out = tmp_path / "r.json"
    assert run(["mu", str(big[0]), "--max-minutes", "1", "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    # default grid 200 points + 200 insertions, 1 s each: 400 s > 60 s
    assert "order 400" in err and "estimated 6.7 min" in err and "--max-minutes" in err and "system.A" in err
    assert not out.exists() and "Traceback" not in err


def test_hinfstruct_of_a_200_state_plant_over_budget_is_refused(big, tmp_path, capsys, unit_second):
    out = tmp_path / "r.json"
    assert run(["hinfstruct", str(big[1]), "--restarts", "0", "--max-minutes", "0.5", "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "order 400" in err and "estimated 50 s" in err and "--max-minutes" in err  # (0 + 1)·20 + 30 units
    assert not out.exists() and "Traceback" not in err


def test_estimates_scale_with_the_counted_units():
    assert mu_cost.sweep_estimate(10, 40, 200, unit=0.5).seconds == pytest.approx(120.0)
    assert synth_cost.hinfstruct_estimate(10, 3, unit=0.1).seconds == pytest.approx(11.0)


def test_measured_unit_is_positive_and_grows_with_order():
    small, large = limits.eig_seconds(8), limits.eig_seconds(160)
    assert 0.0 < small and small < large
