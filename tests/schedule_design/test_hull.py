"""Quadratic stability of the scheduled loop over the hull of the table's gains (robust_pi.schedule_design.hull):
the incremental realisation has the frozen PI loop's poles (plus one at 0); on the development model a small
table of its own is proven for every plant of the real-parameter box and re-checks exactly, a doctored P does
not; the identified plant's vertex cover contains the loop at random plants and gains; a table whose switched
loop is unstable at a corner is refused with that counterexample; the joint table is proven for the nominal plant."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import scipy.optimize

from dev_heading import dev_loop
from robust_pi.certificate.check.exact import round_significant
from robust_pi.certificate.check.quadratic import prove_quadratic_stability
from robust_pi.formulation.loader import load_formulation
from robust_pi.io.digest import sha256_file
from robust_pi.scenario import default_scenario_path, load_scenario
from robust_pi.schedule_design.hull import (extreme_pairs, hull_attempt, hull_certificate, hull_words,
                                           incremental_loop_matrix, recheck)
from robust_pi.schedule_design.parameter_box import box_vertices, plant_at
from robust_pi.tuning.genplant import lower_lft, pi_controller
from robust_pi.tuning.pipeline import build_problem

REPO = Path(__file__).resolve().parents[2]
SMALL_KP = np.array([[4.0, 6.0], [8.0, 5.0]])     # a table of the tests' own (1/s, 1/s^2)
SMALL_KI = np.array([[3.0, 3.0], [6.0, 1.0]])


def test_frozen_incremental_loop_has_the_pi_loop_poles_and_one_at_zero():
    loop = dev_loop()
    plant, (kp, ki) = loop.nominal, (4.0, 3.0)
    frozen = lower_lft(plant, pi_controller(kp, ki, loop.period), n_meas=1, n_ctrl=1)
    expected = np.sort_complex(np.append(np.linalg.eigvals(np.asarray(frozen.A, float)), 0.0))
    got = np.sort_complex(np.linalg.eigvals(incremental_loop_matrix(plant, kp, ki, loop.period)))
    assert np.allclose(got, expected, atol=1e-9)


def test_a_small_table_is_proven_over_the_parameter_box_and_a_doctored_p_is_not():
    hull = hull_certificate(dev_loop(), SMALL_KP, SMALL_KI)
    box = hull["attempts"][-1]
    assert box["proven"], box["reason"]
    assert box["cover"]["degrees"] == [1, 1] and box["cover"]["plant_vertices"] == 4
    assert len(box["vertex_matrices"]) == 4 * len(hull["hull_vertices"])   # plant vertices x the hull's gain vertices
    assert [6.0, 3.0] in hull["gain_pairs"] and [6.0, 3.0] not in hull["hull_vertices"]   # inside the triangle
    assert recheck(box)
    assert "every plant of the identified real-parameter box" in hull_words(hull)
    assert "not for the unmodelled-dynamics block" in hull_words(hull)
    P = np.array(box["lyapunov_matrix"])
    vertices = [np.array(v) for v in box["vertex_matrices"]]
    half = np.diag([1.0, 0.5] + [1.0] * (len(P) - 2))    # the yaw state's weight halved: no longer a proof
    assert not prove_quadratic_stability(vertices, half @ P @ half, discrete=True).valid
    assert not recheck({**box, "lyapunov_matrix": round_significant(P, 4).tolist()})   # P kept to 4 bits
    assert not recheck({**box, "lyapunov_matrix": (-P).tolist()})


def _identified_loop():
    form = load_formulation(REPO / "formulations" / "scheduled-pi-joint-v1.toml")
    path = default_scenario_path()
    return build_problem(load_scenario(path), form, seed=0, scenario_sha256=sha256_file(path)).loop, form.schedule


def test_the_vertex_cover_of_the_identified_plant_contains_the_loop_at_random_plants_and_gains():
    loop, _ = _identified_loop()
    pairs = [(15.0, 10.0), (40.0, 12.0), (20.0, 60.0)]
    law = lambda p, kp, ki: incremental_loop_matrix(p, kp, ki, loop.period)  # noqa: E731
    cover, vertices = box_vertices(loop, law, pairs)
    assert 2 in cover.degrees                              # a repeated real block: quadratic, so lifted
    flat = np.array([v.ravel() for row in vertices for v in row])
    rng = np.random.default_rng(1)
    for _ in range(5):
        delta = rng.uniform(-1, 1, len(cover.names))
        g = rng.dirichlet(np.ones(len(pairs)))
        kp, ki = g @ np.array(pairs)
        target = law(plant_at(loop, delta), kp, ki).ravel()
        # convex weights λ ≥ 0, Σλ = 1, Σ λ_v A_v = A_cl(δ, g): a feasible LP
        lp = scipy.optimize.linprog(np.zeros(len(flat)), A_eq=np.vstack([flat.T, np.ones(len(flat))]),
                                    b_eq=np.append(target, 1.0), bounds=(0, None), method="highs")
        assert lp.status == 0, (delta, kp, ki)


def test_an_unstable_switched_table_is_refused_with_its_counterexample_and_the_joint_table_is_nominally_proven():
    loop, schedule = _identified_loop()
    bad = hull_certificate(loop, np.array([[20.0], [60.0]]), np.array([[250.0], [10.0]]))
    box = bad["attempts"][-1]
    assert not box["proven"] and box["lyapunov_matrix"] is None
    found = box["diagnosis"]["unstable_switching_at_corners"]
    assert found and all(c["spectral_radius"] > 1.0 for c in found)
    c = found[0]                                            # the counterexample holds: re-multiply it
    plant = plant_at(loop, c["delta"])
    M = (np.linalg.matrix_power(incremental_loop_matrix(plant, *c["pairs"][0], loop.period), c["dwell"][0])
         @ np.linalg.matrix_power(incremental_loop_matrix(plant, *c["pairs"][1], loop.period), c["dwell"][1]))
    assert max(abs(np.linalg.eigvals(M))) > 1.0
    assert "is unstable" in hull_words(bad)
    pairs = extreme_pairs(sorted(set(zip(np.ravel(schedule.kp), np.ravel(schedule.ki)))))
    nominal = hull_attempt([incremental_loop_matrix(loop.nominal, a, b, loop.period) for a, b in pairs])
    assert nominal["proven"], nominal["reason"]
    assert recheck(nominal)
