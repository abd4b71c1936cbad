"""identify on logs of the project's nonlinear slip plant (the engine), open and closed loop.

Open loop: the engine's open-loop yaw experiment driven by a +-0.25 rad/s PRBS (steps of 0.5
rad/s, the size of identify.py's step experiment) at parameter sets drawn from the scenario; the
reference is fits.fit_run on the same set's 0.5 rad/s step experiment (what tune identifies on
the slip plant). The plant is not in the class (quantisation, slip, the speed PI's creep), so the
two fits agree only to the class's accuracy: k within 3 %, tau within 10 % or 2 ms, T within
2 ms (a sample is 5 ms; on these three draws the two fits differ by at most 1.5 %, 1.2 ms and
0.9 ms).
Closed loop: simulate's heading-step (90 deg) drives the heading PI into its clamp.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from linear_log import write_minimal

from robust_pi.cli.main import run
from robust_pi.model.experiments import open_loop_yaw_experiment
from robust_pi.model.params import FloorMap
from robust_pi.scenario import default_scenario_path, load_scenario, sample
from robust_pi.scenario.mapping import engine_inputs
from robust_pi.uncertain.identification.experiments import StepOptions, plain_set, run_step_experiments
from robust_pi.uncertain.identification.identify import WINDOW, fit_run
from robust_pi.uncertain.identification.log import read_log
from robust_pi.uncertain.identification.log_identify import identify_log

SCENARIO = load_scenario(default_scenario_path())
CRUISE = 0.3
START = 0.6     # s, after the launch transient; the log starts here, at rest in yaw


def engine_logs(draw, seconds=6.0, amplitude=0.25, seed=0):
    inputs = engine_inputs(SCENARIO, kp=0.0, ki=0.0, heading_enabled=False, draw=draw)
    Tc = float(inputs.firmware.t_c)
    n, k0 = int(round(seconds / Tc)), int(round(START / Tc))
    rng = np.random.default_rng(seed)
    u = np.zeros(n)
    hold = int(round(0.1 / Tc))
    u[k0 + 20:n - 100] = np.repeat(rng.choice([-amplitude, amplitude], size=n // hold + 1), hold)[: n - 120 - k0]
    traj = open_loop_yaw_experiment(inputs.plant, inputs.firmware, inputs.sensors, FloorMap(), cruise_vx=CRUISE,
                                    u_sequence=u, duration=seconds, seed=seed, batch=draw.n)
    return Tc, [(traj.heading_output[i, k0:], traj.psi_measured[i, k0:]) for i in range(draw.n)]


def test_open_loop_engine_logs_match_the_step_fit(tmp_path):
    draw = sample(SCENARIO, np.random.default_rng(3), 3)
    Tc, runs = engine_logs(draw)
    steps = run_step_experiments(SCENARIO, plain_set(draw, tuple(f"draw {i}" for i in range(draw.n))), seed=0,
                                 options=StepOptions(cruise_vx=CRUISE))
    path = tmp_path / "log.csv"
    write_minimal(path, runs, Tc)
    ident = identify_log(read_log(path, Tc), SCENARIO)
    assert ident.linear
    for i, fit in enumerate(ident.runs):
        ref = fit_run(steps.y[i], Tc, WINDOW)
        got = fit.fit
        assert got.k == pytest.approx(ref.k, rel=0.03), (i, got, ref)
        assert abs(got.tau - ref.tau) <= max(0.1 * ref.tau, 0.002), (i, got, ref)
        assert abs(got.delay - ref.delay) <= 0.002, (i, got, ref)
    m = ident.model
    assert m.residual == pytest.approx(max(f.run_residuals[0] for f in ident.runs))
    assert m.residual < 0.1   # the class describes each run (identify.py's RESIDUAL_LIMIT)
    assert m.k.lo <= min(f.fit.k for f in ident.runs) and m.k.hi >= max(f.fit.k for f in ident.runs)


@pytest.fixture(scope="module")
def heading_step_traces(tmp_path_factory):
    out = tmp_path_factory.mktemp("sim")
    assert run(["simulate", "--manoeuvre", "heading-step", "--out", str(out), "--quiet"]) == 0
    return out / "traces.csv"


def test_closed_loop_clamp_warns(heading_step_traces, tmp_path, capsys):
    out = tmp_path / "id"
    assert run(["identify", str(heading_step_traces), "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert "leaves the linear regime" in err and "heading clamp" in err
    doc = json.loads((out / "plant.json").read_text())
    assert doc["linear_regime"]["linear"] is False
    assert doc["amplitude"][0]["clamp_samples"] > 0
    assert doc["amplitude"][0]["peak_rad_s"] == pytest.approx(SCENARIO.firmware.heading_limit.value)
    assert "leaves the linear regime" in (out / "report.md").read_text()


@pytest.mark.slow
def test_identify_tune_check(heading_step_traces, tmp_path):
    """identify -> tune --plant -> check: exit 0 each, the certificate names the log's sha256 (18 s with warm caches, about 45 s cold)."""
    ident, tuned = tmp_path / "id", tmp_path / "tune"
    assert run(["identify", str(heading_step_traces), "--out", str(ident), "--quiet"]) == 0
    assert run(["tune", "--plant", str(ident / "plant.json"), "--out", str(tuned), "--quiet"]) == 0
    assert run(["check", str(tuned / "certificate.json")]) == 0
    sha = json.loads((ident / "plant.json").read_text())["source"]["sha256"]
    assert sha in (tuned / "certificate.json").read_text()
