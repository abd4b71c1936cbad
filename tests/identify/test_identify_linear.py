"""identify on logs of the linear model with drawn parameters, gyro-like noise and a bias drift.

Tolerances: the yaw noise (0.005 deg per sample, about the MPU6050's 0.005 deg/s/sqrt(Hz) noise
density integrated at 200 Hz, times 10) and the T grid of the simulator (Tc/50 = 0.1 ms) are the
only errors, and 8 s of +-0.4 rad/s PRBS give standard errors of about 0.1 % in k, 0.1 ms in tau
and T (log_fit's sigma); the bounds below are a few times those, so a wrong delay convention
(one sample = 5 ms) or a biased gain fails them.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from linear_log import prbs, simulate_yaw, write_minimal

from robust_pi.cli.main import run
from robust_pi.scenario import default_scenario_path, load_scenario
from robust_pi.uncertain.identification.log import read_log
from robust_pi.uncertain.identification.log_identify import identify_log

SCENARIO = load_scenario(default_scenario_path())
TC = SCENARIO.firmware.control_period.value
NOISE_DEG = 0.005
BIAS_DEG_S = 0.3


def draw(rng):
    return dict(k=rng.uniform(0.7, 1.2), tau=rng.uniform(0.01, 0.1), delay=rng.uniform(0.0, 0.02))


def noisy_log(rng, p, seconds=8.0, amplitude=0.4):
    n = int(round(seconds / TC))
    u = prbs(rng, n, TC, amplitude)
    yaw = simulate_yaw(u, TC, **p) + np.radians(BIAS_DEG_S * np.arange(n) * TC + rng.normal(0, NOISE_DEG, n))
    return u, yaw


def ident_log_yaw(path):
    return read_log(path, TC).runs[0].yaw


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_one_run_recovered(tmp_path, seed):
    rng = np.random.default_rng(seed)
    p = draw(rng)
    path = tmp_path / "log.csv"
    write_minimal(path, [noisy_log(rng, p)], TC)
    ident = identify_log(read_log(path, TC), SCENARIO)
    f = ident.joint.fit
    assert f.k == pytest.approx(p["k"], rel=0.01)
    assert f.tau == pytest.approx(p["tau"], abs=1e-3)
    assert f.delay == pytest.approx(p["delay"], abs=1e-3)
    m = ident.model
    assert m.k.lo <= p["k"] <= m.k.hi or abs(f.k - p["k"]) < 4 * ident.joint.sigma[0]
    # no class misfit: the residual is the noise's, sqrt(2) sigma_yaw / Tc relative to the rate's RMS
    rate = np.diff(ident_log_yaw(path)) / TC
    noise_only = np.sqrt(2) * np.radians(NOISE_DEG) / TC / np.std(rate)
    assert m.residual == pytest.approx(noise_only, rel=0.1)
    assert ident.linear


def test_runs_make_the_range(tmp_path):
    """Two runs of two parameter sets: the range holds both, the nominal lies between."""
    rng = np.random.default_rng(7)
    sets = [draw(rng), draw(rng)]
    path = tmp_path / "log.csv"
    write_minimal(path, [noisy_log(rng, p) for p in sets], TC)
    ident = identify_log(read_log(path, TC), SCENARIO)
    m = ident.model
    assert len(ident.runs) == 2 and m.runs == 2
    for name, r in (("k", m.k), ("tau", m.tau), ("delay", m.delay)):
        truth = sorted(p[name] for p in sets)
        assert r.lo <= truth[0] + 1e-3 * max(1.0, truth[0]) and r.hi >= truth[1] - 1e-3 * max(1.0, truth[1]), name
        assert r.lo <= r.nominal <= r.hi
    for fit, p in zip(ident.runs, sets):
        assert fit.fit.k == pytest.approx(p["k"], rel=0.01)
        assert fit.fit.tau == pytest.approx(p["tau"], abs=1e-3)


def test_cli_writes_model_and_report(tmp_path):
    rng = np.random.default_rng(11)
    p = draw(rng)
    log = tmp_path / "log.csv"
    write_minimal(log, [noisy_log(rng, p)], TC)
    out = tmp_path / "out"
    assert run(["identify", str(log), "--out", str(out), "--quiet"]) == 0
    doc = json.loads((out / "plant.json").read_text())
    assert doc["schema"] == "robust-pi/heading-model@1"
    assert doc["period_s"] == TC
    assert doc["source"]["runs"] == 1 and len(doc["source"]["sha256"]) == 64
    assert doc["k"]["nominal"] == pytest.approx(p["k"], rel=0.01)
    assert doc["linear_regime"]["linear"] is True
    assert (out / "fit.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    report = (out / "report.md").read_text()
    assert "fit.png" in report
    # the default scenario's slip plant: 63 % rise time within 1 ms of the scenario's nominal tau
    # (the tolerance of tests/scenario/test_baseline_model.py), printed beside the log's fit
    section = report.split("## Against the scenario's slip plant")[1].split("##")[0]
    rise = float(section.split("63 % rise time ")[1].split(" ms")[0])
    nominal_tau = float(section.split("nominal model k = 1, tau = ")[1].split(" ms")[0])
    assert abs(rise - nominal_tau) <= 1.0
    assert f"tau = {doc['tau_s']['nominal'] * 1e3:.4g} ms" in section


def test_large_amplitude_warns(tmp_path, capsys):
    """A linear log whose correction exceeds the scenario's torque limit is flagged (the model is linear, the robot would not be)."""
    rng = np.random.default_rng(5)
    p = dict(k=1.0, tau=0.05, delay=0.005)
    log = tmp_path / "log.csv"
    write_minimal(log, [noisy_log(rng, p, amplitude=2.0)], TC)
    out = tmp_path / "out"
    assert run(["identify", str(log), "--out", str(out)]) == 0
    assert "leaves the linear regime" in capsys.readouterr().err
    doc = json.loads((out / "plant.json").read_text())
    assert doc["linear_regime"]["linear"] is False
    assert "torque / traction" in doc["amplitude"][0]["beyond"]


def test_limits_follow_the_scenario():
    """The PWM-kick limit is pwm_limit r_lo / (speed_kp (a + b)_hi); the heavy corner accelerates less."""
    from robust_pi.uncertain.identification.linear_regime import thresholds

    lim = thresholds(SCENARIO, 1.0, 0.02)
    fw, p = SCENARIO.firmware, SCENARIO.parameters()
    lever = p["robot.half_track"].hi + p["robot.half_wheelbase"].hi
    assert lim.pwm_step == pytest.approx(fw.pwm_limit.value * p["robot.wheel_radius"].lo / (fw.speed_kp.value * lever))
    assert lim.clamp == fw.heading_limit.value
    assert 0 < lim.alpha_heavy < lim.alpha_max
    assert thresholds(SCENARIO, 1.0, 0.04).torque_step == pytest.approx(2 * lim.torque_step)
