"""robust-pi-covering-maxkp-v1 and -v2 (covering set, rational pole map, the class misfit as a relative block; v2
with the delay's error in a frequency-dependent relative block W_r and a high-pass rate-additive W_d, proven
together): tune -> check exits 0, the certificate's set is that one, every identified run is in it, and held-out
corner plants (the heavy corner among them) are members of it (issue 9 items 1, 6; slow: identification with
corners and the sampled-data proofs, minutes cold)."""

from __future__ import annotations

import json
from pathlib import Path
from types import MappingProxyType

import numpy as np
import pytest

from robust_pi.cli.main import run

REPO = Path(__file__).resolve().parents[2]
#: misfit form -> the formulation that certifies over its set
FORMULATIONS = {"relative": REPO / "formulations" / "robust-pi-covering-maxkp-v1.toml",
                "relative-delay": REPO / "formulations" / "robust-pi-covering-maxkp-v2.toml"}
HEAVY_CORNER = {"robot.mass": 6.0, "robot.inertia": 0.10, "robot.wheel_inertia": 5e-4, "motor.back_emf": 0.25,
                "motor.resistance": 10.0, "motor.efficiency": 0.6, "motor.battery_voltage": 10.5, "floor.mu": 0.3,
                "floor.slip_velocity": 0.05, "sensors.gyro_scale_error": 0.03}


@pytest.mark.slow
@pytest.mark.parametrize("form", list(FORMULATIONS))
def test_covering_maxkp_formulation_tunes_and_its_certificate_checks(tmp_path, form):
    out = tmp_path / "tuned"
    assert run(["tune", "--formulation", str(FORMULATIONS[form]), "--out", str(out), "--quiet"]) == 0
    cert = out / "certificate.json"
    assert run(["check", str(cert), "--quiet"]) == 0
    gains = json.loads((out / "gains.json").read_text())
    assert gains["margin"] >= 1.0
    source = json.loads(cert.read_text())["system"]["source"]
    plant = source["uncertain_plant"]
    assert plant["pole_map"]["kind"] == "rational" and plant["relative"]["form"] == form
    if form == "relative-delay":
        assert len(plant["relative"]["weight"]["den"]) == 1 and plant["cover"]["fully_proven"]
    assert plant["blocks"] == [[-1, 0], [-4, 0], [1, 1], [1, 1]]
    evidence = source["identification_evidence"]
    assert len(evidence["corners"]) == 8
    for left in evidence["left_out"]:
        assert left["reason"]


@pytest.fixture(scope="module")
def identified():
    """(scenario, identified discrete plant, the identified runs' measured responses) as tune builds them."""
    from robust_pi.io.digest import sha256_file
    from robust_pi.scenario import default_scenario_path, load_scenario
    from robust_pi.tuning.pipeline import identified_responses
    from robust_pi.uncertain.cache import identified_discrete_plant

    path = default_scenario_path()
    scenario = load_scenario(path)
    disc, _, _ = identified_discrete_plant(scenario, scenario_sha256=sha256_file(path), runs=16, seed=0, corners=True)
    return scenario, disc, identified_responses(scenario, runs=16, seed=0, corners=True)


@pytest.fixture(scope="module")
def held_out(identified):
    """The heavy corner and 6 random vertices of the scenario's box, fitted on the nonlinear plant: (labels, fits)."""
    from robust_pi.scenario import nominal_draw
    from robust_pi.scenario.sampling import ParameterDraw
    from robust_pi.uncertain.identification.experiments import plain_set
    from robust_pi.uncertain.identification.identify import fit_plants

    scenario = identified[0]
    rng = np.random.default_rng(11)
    params = scenario.parameters()
    base = nominal_draw(scenario)
    rows = [dict({p: float(v[0]) for p, v in base.values.items()}, **HEAVY_CORNER)]
    rows += [{p: (q.hi if rng.random() < 0.5 else q.lo) for p, q in params.items()} for _ in range(6)]
    draw = ParameterDraw(n=len(rows), values=MappingProxyType({p: np.array([r[p] for r in rows]) for p in params}))
    labels = ("heavy corner",) + tuple(f"vertex {i}" for i in range(6))
    return labels, fit_plants(scenario, plain_set(draw, labels), seed=3)


@pytest.mark.slow
@pytest.mark.parametrize("form", list(FORMULATIONS))
def test_identified_runs_and_held_out_corners_are_members_of_the_split_set(identified, held_out, form):
    """Every identified run is in the set (rho <= 1/1.1, the class misfit calibrated for it: c = 0.15 leaves the
    run "draw 6" out), and so are the heavy corner and random box vertices fitted on the nonlinear plant: every
    one the first-order class describes (rho <= 1 at every measured frequency)."""
    from robust_pi.tuning.split_misfit import SplitMisfitPlant, membership_ratios

    _, disc, measured = identified
    split = SplitMisfitPlant.of(disc, rational=True, form=form, measured=measured)
    assert split.misfit > 0.15
    assert np.all(membership_ratios(split, *measured) <= 1.0 / 1.1)        # every identified run, with headroom
    labels, held = held_out
    assert 0 not in held.outliers
    assert held.fits[0].tau > 0.08 and held.fits[0].k > 1.05     # the slow, high-gain corner
    kept = np.array([i for i in range(len(labels)) if i not in held.outliers])
    ratios = membership_ratios(split, held.frequency.omega, held.frequency.G[kept])
    assert np.all(ratios <= 1.0), dict(zip([labels[i] for i in kept], ratios))
