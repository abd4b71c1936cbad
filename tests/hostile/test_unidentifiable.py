"""A scenario whose ranges hold a robot that does not turn (traction lost: floor.mu near zero) is bad
input found by the identification itself: exit 2 naming the scenario file, the run (nominal, a
screening corner) and its parameter values, nothing written. These files cannot be in the corpus
(corpus/, refused before any computation): the fault shows only in the step experiments. A fit
failure on a run that did turn stays a numerical failure (exit 3 naming the step).
"""

from __future__ import annotations

import re

import pytest

from robust_pi.cli.main import run
from robust_pi.errors import BadInputError
from robust_pi.scenario import default_scenario_path
from robust_pi.uncertain.identification.fits import RunFit
from robust_pi.uncertain.identification.traction import TURN_GAIN, require_turned

#: one random draw, no corners: the cheapest identification (nominal + 1 draw, each also on the patch)
ONE_RUN = """schema = "robust-pi/formulation@1"
name = "one-run"
kind = "fixed"
[controller]
structure = "incremental-pi"
kp_range = [0.5, 200.0]
ki_range = [0.05, 2000.0]
[weights]
performance = { num = [45.0, 90.0], den = [1.0, 5.002, 0.01] }
effort = { num = [0.1], den = [1.0] }
uncertainty_scale = 1.0
[objective]
kind = "robust-performance-mu"
goal = 1.0
[frequency]
min = 0.001
max = 628.0
points = 30
[solver]
restarts = 0
seed = 0
dk_iterations = 2
tolerance = 1e-3
certificate_eps = 1e-6
[identification]
runs = 1
corners = CORNERS
"""


def _scenario(tmp_path, mu_line: str):
    """The default scenario with its [floor] mu line replaced (the patches' mu lines kept)."""
    text = default_scenario_path().read_text(encoding="utf-8")
    text, n = re.subn(r"^mu = \{.*$", mu_line, text, count=1, flags=re.M)
    assert n == 1
    path = tmp_path / "slippery.toml"
    path.write_text(text, encoding="utf-8")
    return path


def _tune(tmp_path, scenario, corners: bool, capsys):
    formulation = tmp_path / "one-run.toml"
    formulation.write_text(ONE_RUN.replace("CORNERS", "true" if corners else "false"), encoding="utf-8")
    out = tmp_path / "out"
    code = run(["tune", str(scenario), "--formulation", str(formulation), "--out", str(out), "--quiet"])
    captured = capsys.readouterr()
    assert not out.exists()
    assert "Traceback" not in captured.err and captured.out == ""
    return code, captured.err.strip()


def test_traction_lost_everywhere_is_bad_input_naming_run_and_values(tmp_path, capsys):
    scenario = _scenario(tmp_path, 'mu = { nominal = 0.001, range = [0.001, 0.001], unit = "1" }')
    code, message = _tune(tmp_path, scenario, False, capsys)
    assert code == 2, message
    assert "\n" not in message
    assert message.startswith(f"robust-pi: error: {scenario}: the robot did not turn in identification run 'nominal'")
    assert "floor.mu = 0.001" in message and "robot.mass = 4 kg" in message and "try: raise floor.mu" in message
    gain = float(re.search(r"yaw-rate gain k = ([0-9.eE+-]+)", message).group(1))
    assert 0.0 <= gain < TURN_GAIN


def test_a_corner_without_traction_is_named(tmp_path, capsys):
    """Nominal mu turns; the screening run at the low end of floor.mu's range does not."""
    scenario = _scenario(tmp_path, 'mu = { nominal = 0.6, range = [0.001, 0.9], unit = "1" }')
    code, message = _tune(tmp_path, scenario, True, capsys)
    assert code == 2, message
    assert f"{scenario}: the robot did not turn in identification run 'screen floor.mu low'" in message
    assert "floor.mu = 0.001" in message


def test_a_failed_fit_on_a_run_that_turned_stays_a_numerical_failure(tmp_path, capsys, monkeypatch):
    import robust_pi.uncertain.identification.fits as fits

    real = fits.least_squares

    def not_converged(*args, **kwargs):
        result = real(*args, **kwargs)
        result.success, result.message = False, "injected: the bounded least squares did not converge"
        return result

    monkeypatch.setattr(fits, "least_squares", not_converged)
    # the default scenario under another name and bytes: no in-process or disk cache entry answers for it
    scenario = _scenario(tmp_path, 'mu = { nominal = 0.6, range = [0.3, 0.9], unit = "1" }  # a fresh copy')
    code, message = _tune(tmp_path, scenario, False, capsys)
    assert code == 3, message
    assert "numerical failure in heading identification: injected" in message


def _fit(k):
    return RunFit(k=k, tau=0.02, delay=0.005, residual=0.01)


@pytest.mark.parametrize("fits, bad", [((_fit(1.0), _fit(0.5)), None), ((_fit(1.0), _fit(0.09)), 1),
                                       ((_fit(1.0), None), 1), ((_fit(-0.2), _fit(1.0)), 0)])
def test_require_turned_flags_the_first_run_below_the_gain(fits, bad):
    from robust_pi.scenario import load_scenario, nominal_draw

    scenario = load_scenario(default_scenario_path())
    conditions = [nominal_draw(scenario).run(0)] * len(fits)
    labels = ("nominal", "draw 0")
    if bad is None:
        require_turned(scenario, labels, conditions, fits)
        return
    with pytest.raises(BadInputError) as caught:
        require_turned(scenario, labels, conditions, fits)
    assert caught.value.source == scenario.source and f"run '{labels[bad]}'" in str(caught.value)
