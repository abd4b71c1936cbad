"""`tune` reports a nominally unstable design as "nominally unstable" with the closed-loop poles
(exit 1, nothing written), as `certify` does, instead of a mu bound.

The design step is replaced by one that returns given gains, on a plant whose nominal loop is
known in closed form: the heading integrator G(z) = T / (z - 1) closed by the incremental PI
u = -(Kp + Ki T / (1 - z^-1)) e. Its characteristic polynomial is
z^2 - (2 - (Kp + Ki T) T) z + (1 - Kp T), so Kp T > 2 puts a pole outside the unit circle."""

from __future__ import annotations

from types import SimpleNamespace

import control
import numpy as np
import pytest

from robust_pi.errors import NegativeVerdict
from robust_pi.scenario import default_scenario_path
from robust_pi.tuning import run as tune_run
from robust_pi.tuning.nominal import nominal_poles

T = 0.005


def _problem():
    plant = control.ss([[1.0]], [[T]], [[1.0]], [[0.0]], T)      # heading integrator, one sample
    return SimpleNamespace(loop=SimpleNamespace(nominal=plant, period=T), plant_cache=None, baseline=(28.57, 204.1))


@pytest.mark.parametrize("kp, ki", [(5.0, 5.0), (100.0, 50.0), (500.0, 10.0)])
def test_nominal_poles_are_the_roots_of_the_closed_form_polynomial(kp, ki):
    expected = np.roots([1.0, -(2.0 - (kp + ki * T) * T), 1.0 - kp * T])
    got = nominal_poles(_problem(), kp, ki)
    assert np.allclose(np.sort_complex(got), np.sort_complex(expected), rtol=0, atol=1e-9)


def test_tune_refuses_a_nominally_unstable_design_with_its_poles(monkeypatch):
    kp, ki = 500.0, 10.0                       # Kp T = 2.5 > 2
    problem = _problem()
    monkeypatch.setattr(tune_run, "build_problem", lambda *a, **k: problem)
    monkeypatch.setattr(tune_run, "design_problem", lambda p, **k: (p, SimpleNamespace(kp=kp, ki=ki), None))
    monkeypatch.setattr(tune_run, "certificate_file", lambda *a, **k: pytest.fail("certified unstable gains"))
    with pytest.raises(NegativeVerdict) as caught:
        tune_run.run_tune(SimpleNamespace(name="s"), SimpleNamespace(name="f"), scenario_path=default_scenario_path(),
                          formulation_path=default_scenario_path(), seed=0)
    words = str(caught.value)
    largest = max(abs(nominal_poles(problem, kp, ki)))
    assert largest > 1.0
    assert "nominally unstable" in words and "Closed-loop poles:" in words and f"{largest:.6g}" in words
    assert caught.value.exit_code == 1
