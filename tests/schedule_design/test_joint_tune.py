"""The joint design as ``tune`` runs it (robust_pi.schedule_design.joint_run) on the default scenario (slow): the
model-derived effective-gain curve, the robust-stability map and IPOPT reproduce the table recorded in the shipped
formulation scheduled-pi-joint-v1, and every cell meets its level exactly."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from robust_pi.formulation.loader import load_formulation
from robust_pi.io.digest import sha256_file
from robust_pi.scenario import default_scenario_path, load_scenario
from robust_pi.schedule_design.joint import EXACT_TOLERANCE
from robust_pi.schedule_design.joint_run import design_table
from robust_pi.tuning.pipeline import build_problem

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_tune_reproduces_the_recorded_joint_table():
    form = load_formulation(REPO / "formulations" / "scheduled-pi-joint-v1.toml")
    path = default_scenario_path()
    scenario = load_scenario(path)
    problem = build_problem(scenario, form, seed=form.solver.seed, scenario_sha256=sha256_file(path))
    table, record = design_table(scenario, problem, form, 0.005)
    assert form.schedule.kp is not None and record.recorded_matches, (table.kp.tolist(), table.ki.tolist())
    r = record.result
    assert np.max(r.mu_exact / r.level) <= record.bound * (1 + EXACT_TOLERANCE)
    assert np.all(r.kappa_lo <= r.kappa_hi) and np.allclose(r.kappa_lo[0], 1.0, atol=1e-9)   # |e_y| = 0: κ = 1
