"""Identification on the nonlinear slip plant, and the envelope test on fresh runs (issue 2 item 5)."""

import json

import numpy as np
import pytest

from robust_pi.scenario import default_scenario_path, load_scenario
from robust_pi.uncertain.identification.identify import (build_uncertain_plant, calibrate, fit_run, identify_heading_ranges,
                                          inlier_rows, step_shape)
from robust_pi.uncertain.weighting.cover import CoverStatus
from robust_pi.uncertain.identification.membership import membership_ratios
from robust_pi.uncertain.proofs.sampled import sampled_response
from robust_pi.uncertain.proofs.sampled_claim import sampled_result

RUNS = 6


@pytest.fixture(scope="module")
def scenario():
    return load_scenario(default_scenario_path())


@pytest.fixture(scope="module")
def ranges(scenario):
    return identify_heading_ranges(scenario, runs=RUNS, seed=0, corners=True)


@pytest.fixture(scope="module")
def calibration(ranges):
    return calibrate(ranges)


def test_fit_recovers_a_synthetic_model():
    """The exact sampled response of k e^{-sT}/(s(tau s+1)) is fitted back to 1e-6."""
    Tc, k, tau, T = 0.005, 0.93, 0.021, 0.0037
    y = k * step_shape(np.arange(260) * Tc, tau, T)
    fit = fit_run(y, Tc, 0.3)
    assert (fit.k, fit.tau, fit.delay) == pytest.approx((k, tau, T), rel=1e-6)
    assert fit.residual < 1e-8


def test_identified_ranges(ranges):
    corners = len(ranges.corners)
    assert 2 <= corners <= 8
    runs = 2 * (RUNS + 1 + corners)  # nominal + corners + draws, each also with the FL wheel on the low-mu patch
    assert len(ranges.fits) == runs and ranges.data.y.shape[0] == runs
    assert ranges.data.patch_mu == pytest.approx(0.05)
    assert ranges.data.low_mu.sum() == RUNS + 1 + corners
    assert ranges.data.labels[0] == "nominal" and ranges.data.labels[1].startswith("corner ")
    assert ranges.k[0] <= ranges.nominal.k <= ranges.k[1]
    assert 0.7 < ranges.k[0] < ranges.k[1] < 1.2            # slip efficiency x gyro scale (+-3 %)
    assert 0.001 < ranges.tau[0] < ranges.tau[1] < 0.2      # wheel-loop lag, s
    assert 0.0 <= ranges.delay[0] <= ranges.delay[1] < 0.02  # latency + hold, s
    assert ranges.frequency.G.shape == (runs, 8)
    _check_outliers(ranges)


def _check_outliers(ranges):
    """Runs the first-order class does not describe are few and physically explained: a wheel on the
    low-mu patch at its traction limit (docs/math.md §heading-plant: a validation item, not linear uncertainty)."""
    assert len(ranges.outliers) <= len(ranges.fits) // 4
    corner = [ranges.data.labels[i].startswith("corner ") for i in range(len(ranges.fits))]
    assert all(ranges.data.low_mu[i] or corner[i] for i in ranges.outliers)   # only at the box's edges
    assert ranges.class_fits == (not ranges.outliers)
    inliers = [i for i in range(len(ranges.fits)) if i not in ranges.outliers]
    assert max(ranges.step_fits[i].residual for i in inliers) <= 0.1
    assert max(ranges.fits[i].residual for i in inliers) <= 0.25
    assert len(ranges.step_fits) == len(ranges.fits)


def test_calibrated_plant_holds_the_identification_runs(calibration):
    assert np.all(calibration.ratios <= 1 / 1.1)
    plant = calibration.plant
    assert plant.cover.proven and calibration.discrete.cover.proven
    assert calibration.discrete.cover.sampled_data_ratio < 1.0


def test_sampled_data_cover_is_proven_for_the_identified_plant(calibration):
    """The rigorous sampled-data cover (sampled_proof.py) holds on all of [0, pi/Tc]."""
    cover, Tc = calibration.discrete.cover, calibration.discrete.Tc
    assert cover.sampled_data_status is CoverStatus.PROVEN and cover.fully_proven
    assert cover.sampled_data_witness is None
    pieces = cover.sampled_data_pieces
    assert all(p.proven for p in pieces) and pieces[0].lo == 0.0 and pieces[-1].hi >= np.pi / Tc
    assert all(a.hi == b.lo for a, b in zip(pieces, pieces[1:]))


def test_sampled_data_proof_rejects_a_weight_5pc_too_small(calibration):
    """W_d scaled to 95 % of the smallest grid-admissible size: refuted, and the witness is checked
    independently with the matrix-exponential sampled model (sampled.py)."""
    d = calibration.discrete
    plant = d.continuous
    smaller = d.weight.scaled(0.95 * d.cover.sampled_data_ratio)
    result = sampled_result(d, smaller)
    assert not result.proven and result.witness is not None
    w, tau, tau_x, T = result.witness
    assert 0.0 <= w <= np.pi / d.Tc and plant.tau.lo <= tau <= plant.tau.hi and tau_x == 0.0
    assert plant.delay_lo - 1e-15 <= T <= plant.delay_hi + 1e-15
    true = sampled_response(tau, tau_x, T, d.Tc, np.array([w]))[0]
    a, c = d.curve(d.delta_for_tau(tau))
    z = np.exp(1j * w * d.Tc)
    model = d.Tc * ((1 - c) * z + (c - a)) / ((z - 1) * (z - a)) * z ** (-d.delay_samples)
    error = abs(true / model - 1)
    assert error + (1 + error) * plant.creep > abs(smaller.response(np.array([w]))[0])


def test_fresh_runs_lie_inside_the_uncertain_plant(scenario, calibration):
    """Held-out runs (another seed: other parameter draws and gyro noise) are in the family:
    rho <= 1 means some (k, tau) in the ranges and |Delta_c| <= 1 reproduce the measured response
    at every measured frequency (1.5 to 201 rad/s). The sine estimates carry quantisation error,
    which the calibration's 10 % headroom is there to absorb."""
    fresh = identify_heading_ranges(scenario, runs=RUNS, seed=1, corners=False)
    _check_outliers(fresh)
    rows = inlier_rows(fresh)
    ratios = membership_ratios(calibration.discrete, fresh.frequency.omega, fresh.frequency.G[rows])
    assert np.all(ratios <= 1.0), ratios


def test_build_uncertain_plant_matches_calibration(scenario, ranges, calibration):
    plant = build_uncertain_plant(scenario, ranges)
    assert plant.weight == calibration.plant.weight
    assert plant.blocks == [[-1, 0], [-1, 0], [1, 1]]


@pytest.mark.slow
@pytest.mark.parametrize("name", ["mecanum-heading-v1", "mecanum-heading-lowfriction-v1", "mecanum-heading-heavy-v1",
                                  "mecanum-heading-weakmotor-v1"])
def test_every_shipped_scenario_identifies_and_holds_fresh_runs(name):
    from pathlib import Path

    scenario = load_scenario(Path(__file__).parents[3] / "scenarios" / f"{name}.toml")
    ranges = identify_heading_ranges(scenario, runs=16, seed=0, corners=True)
    calibration = calibrate(ranges)
    fresh = identify_heading_ranges(scenario, runs=16, seed=1, corners=False)
    _check_outliers(fresh)
    G = fresh.frequency.G[inlier_rows(fresh)]
    assert np.all(membership_ratios(calibration.discrete, fresh.frequency.omega, G) <= 1.0)


def test_identification_document_is_deterministic_json(ranges, calibration):
    from robust_pi.io.atomic import dumps_json
    from robust_pi.uncertain.summary import identification_document

    text = dumps_json(identification_document(ranges, calibration))
    assert text == dumps_json(identification_document(ranges, calibration))
    doc = json.loads(text)
    assert doc["schema"] == "robust-pi/uncertain-plant@1"
    assert doc["continuous"]["cover"]["status"] == "proven"
    assert doc["discrete"]["blocks"] == [[-1, 0], [-2, 0], [1, 1]]
    assert len(doc["identification"]["runs"]) == len(ranges.fits)


def test_plant_file_round_trip_and_rejections(tmp_path, ranges, calibration):
    import copy

    from robust_pi.errors import BadInputError
    from robust_pi.io.atomic import atomic_write_json
    from robust_pi.uncertain.plant_file import load_uncertain_plant, plant_from_document
    from robust_pi.uncertain.summary import identification_document

    doc = json.loads(json.dumps(identification_document(ranges, calibration)))
    cover = doc["discrete"]["cover"]
    assert cover["sampled_data_status"] == "proven" and cover["fully_proven"] is True
    assert all(p["proven"] for p in cover["sampled_data_pieces"]) and "tau in [" in cover["sampled_data_region"]
    path = atomic_write_json(tmp_path / "plant.json", doc)
    plant = load_uncertain_plant(path)
    assert plant.weight == calibration.plant.weight and plant.cover.proven
    assert (plant.k, plant.tau) == (calibration.plant.k, calibration.plant.tau)
    small = copy.deepcopy(doc)
    for name in ("b1", "b0"):
        small["continuous"]["weight"][name] *= 0.9
    with pytest.raises(BadInputError, match="continuous.weight: the weight does not cover"):
        plant_from_document(small, "plant.json")
    extra = copy.deepcopy(doc)
    extra["continuous"]["colour"] = "red"
    with pytest.raises(BadInputError, match="continuous.colour: unknown key"):
        plant_from_document(extra, "plant.json")
    bad = copy.deepcopy(doc)
    bad["continuous"]["parameters"][0]["nominal"] = "high"
    with pytest.raises(BadInputError, match=r"continuous.parameters\[0\].nominal: expected a finite number"):
        plant_from_document(bad, "plant.json")


#: the heavy / slow-wheel corner of mecanum-heading-v1 (mass, inertias, motor, battery, floor and
#: gyro scale all at their slow or high-gain end): the plant random draws used to miss
HEAVY_CORNER = {"robot.mass": 6.0, "robot.inertia": 0.10, "robot.wheel_inertia": 5e-4, "motor.back_emf": 0.25,
                "motor.resistance": 10.0, "motor.efficiency": 0.6, "motor.battery_voltage": 10.5, "floor.mu": 0.3,
                "floor.slip_velocity": 0.05, "sensors.gyro_scale_error": 0.03}


def _held_out_corners(scenario, count: int, seed: int):
    """The heavy corner and ``count`` random vertices of the whole box (every range at one end)."""
    from types import MappingProxyType

    from robust_pi.scenario import nominal_draw
    from robust_pi.scenario.sampling import ParameterDraw

    rng = np.random.default_rng(seed)
    params = scenario.parameters()
    base = nominal_draw(scenario)
    rows = [dict({p: float(v[0]) for p, v in base.values.items()}, **HEAVY_CORNER)]
    for _ in range(count):
        rows.append({p: (q.hi if rng.random() < 0.5 else q.lo) for p, q in params.items()})
    draw = ParameterDraw(n=len(rows), values=MappingProxyType({p: np.array([r[p] for r in rows]) for p in params}))
    return draw, ("heavy corner",) + tuple(f"vertex {i}" for i in range(count))


def test_held_out_corners_lie_inside_the_uncertain_plant(scenario, ranges, calibration):
    """Box vertices that identification did not fit (the heavy corner, random vertices of all ranges),
    measured on the nonlinear plant: every one the first-order class describes is a member of the
    uncertain plant (rho <= 1 at every measured frequency); the heavy corner must be one of them."""
    from robust_pi.uncertain.identification.experiments import plain_set
    from robust_pi.uncertain.identification.identify import fit_plants

    draw, labels = _held_out_corners(scenario, 6, seed=11)
    held = fit_plants(scenario, plain_set(draw, labels), seed=3)
    assert 0 not in held.outliers
    heavy = held.fits[0]
    assert heavy.tau > 0.08 and heavy.k > 1.05          # slow and high-gain: it is the corner it claims to be
    rows = np.array([i for i in range(draw.n) if i not in held.outliers])
    ratios = membership_ratios(calibration.discrete, held.frequency.omega, held.frequency.G[rows])
    assert np.all(ratios <= 1.0), dict(zip([labels[i] for i in rows], ratios))


def test_identification_evidence_names_every_plant_and_every_left_out_one(ranges):
    from robust_pi.uncertain.summary import identification_evidence

    evidence = identification_evidence(ranges)
    assert evidence["plants"] == len(ranges.fits) and evidence["random_draws"] == RUNS
    assert len(evidence["corners"]) == len(ranges.corners) and evidence["corners"][0]["values"]
    assert [f["label"] for f in evidence["fits"]] == list(ranges.data.labels)
    assert [e["label"] for e in evidence["left_out"]] == [ranges.data.labels[i] for i in ranges.outliers]
    assert all("residual" in e["reason"] and e["parameters"] for e in evidence["left_out"])
    assert evidence["in_set"] == len(ranges.fits) - len(ranges.outliers)
    assert evidence["ranges"]["tau"][1] > 0.08          # the slow corner is in the set
