"""Quadratic stability of the scheduled loop over the hull of the table's gains (robust_pi.schedule_design.hull):
the incremental realisation has the frozen PI loop's poles (plus one at 0), the shipped joint table is proven for
the nominal identified plant and re-checks exactly, and a table with a frozen-unstable node cannot be."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dev_heading import dev_loop
from robust_pi.formulation.loader import load_formulation
from robust_pi.io.digest import sha256_file
from robust_pi.scenario import default_scenario_path, load_scenario
from robust_pi.tuning.pipeline import build_problem
from robust_pi.certificate.check.quadratic import prove_quadratic_stability
from robust_pi.schedule_design.hull import IMPLIED, hull_certificate, hull_words, incremental_loop_matrix
from robust_pi.tuning.genplant import lower_lft, pi_controller

REPO = Path(__file__).resolve().parents[2]


def test_frozen_incremental_loop_has_the_pi_loop_poles_and_one_at_zero():
    loop = dev_loop()
    plant, (kp, ki) = loop.nominal, (4.0, 3.0)
    frozen = lower_lft(plant, pi_controller(kp, ki, loop.period), n_meas=1, n_ctrl=1)
    expected = np.sort_complex(np.append(np.linalg.eigvals(np.asarray(frozen.A, float)), 0.0))
    got = np.sort_complex(np.linalg.eigvals(incremental_loop_matrix(plant, kp, ki, loop.period)))
    assert np.allclose(got, expected, atol=1e-9)


def _shipped_loop():
    form = load_formulation(REPO / "formulations" / "scheduled-pi-joint-v1.toml")
    path = default_scenario_path()
    return build_problem(load_scenario(path), form, seed=0, scenario_sha256=sha256_file(path)).loop, form.schedule


def test_the_joint_table_is_proven_for_the_nominal_plant_and_a_table_with_an_unstable_node_is_not():
    loop, schedule = _shipped_loop()
    hull = hull_certificate(loop, np.array(schedule.kp), np.array(schedule.ki))
    nominal = hull["attempts"][0]
    assert nominal["proven"], nominal["reason"]
    vertices = [incremental_loop_matrix(loop.nominal, a, b, loop.period) for a, b in hull["gain_pairs"]]
    assert len(vertices) == 5                               # the distinct node pairs of the table
    assert prove_quadratic_stability(vertices, np.array(nominal["lyapunov_matrix"]), discrete=True).valid
    assert "proven" in hull_words(hull) and "not for the identified uncertain set" in hull_words(hull)
    wild = hull_certificate(loop, np.array([[20.0], [400.0]]), np.array([[10.0], [3000.0]]))
    rho = max(abs(np.linalg.eigvals(incremental_loop_matrix(loop.nominal, 400.0, 3000.0, loop.period))))
    assert rho > 1.0                                        # the premise: that node is unstable when frozen
    assert not any(a["proven"] for a in wild["attempts"]) and wild["attempts"][0]["lyapunov_matrix"] is None
    assert wild["attempts"][1]["reason"] == IMPLIED          # the larger LMI holds the failed one: not solved
    assert hull_words(wild).startswith("no common quadratic Lyapunov function")
