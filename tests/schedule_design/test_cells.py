"""Frozen-point certificates of schedule nodes (robust_pi.schedule_design.cells, certificate_doc):
a node the set can prove gets a certificate that re-checks exactly; a node it cannot is not
attempted and says why; the summary states the frozen-point scope and counts nodes, not claims."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from robust_pi.certificate import certificate_to_json
from robust_pi.certificate.check import check_certificate
from robust_pi.formulation.loader import load_formulation
from robust_pi.schedule_design.cells import certify_nodes, distinct_pairs
from robust_pi.schedule_design.certificate_doc import SCHEMA, schedule_certificate
from robust_pi.schedule_design.sector import NodeSectors
from dev_heading import dev_problem
from robust_pi.tuning.pipeline import grid_mu

REPO = Path(__file__).resolve().parents[2]
FORMULATION = load_formulation(REPO / "formulations" / "scheduled-pi-v1.toml")


def test_distinct_pairs_group_nodes_in_row_major_order():
    kp = np.array([[1.0, 1.0], [2.0, 1.0]])
    ki = np.array([[3.0, 3.0], [3.0, 3.0]])
    assert distinct_pairs(kp, ki) == {(1.0, 3.0): [(0, 0), (0, 1), (1, 1)], (2.0, 3.0): [(1, 0)]}


def test_a_provable_node_is_certified_and_an_aggressive_one_is_not():
    problem = dev_problem(FORMULATION)
    timid, wild = (2.0, 1.0), (200.0, 3000.0)
    assert float(np.max(grid_mu(problem, *timid))) < 1.0          # the premise: the set can prove it
    kp = np.array([[timid[0]], [wild[0]], [wild[0]]])
    ki = np.array([[timid[1]], [wild[1]], [wild[1]]])
    verdicts = certify_nodes(problem, kp, ki, source={"scenario": "dev"})
    assert [v.nodes for v in verdicts] == [((0, 0),), ((1, 0), (2, 0))]
    proven, refused = verdicts
    assert proven.proven and proven.beta <= FORMULATION.objective.goal
    assert check_certificate(certificate_to_json(proven.certificate)).valid
    doc = certificate_to_json(proven.certificate)                 # finished in the job: goal and frozen gains stated
    assert 0.0 < doc["claim"]["goal"] <= 1.0 / FORMULATION.objective.goal
    controller = doc["system"]["controller"]
    assert (controller["kp"], controller["ki"], controller["control_period"]) == (*timid, problem.gp.period)
    assert not refused.proven and refused.certificate is None
    assert "unstable" in refused.reason or "not provable" in refused.reason
    sectors = NodeSectors(amplitude=np.zeros((3, 1)), lo=np.ones((3, 1)), hi=np.ones((3, 1)), frequency=15.0,
                          plants=("nominal",))
    doc = schedule_certificate(verdicts, sectors, goal=1.0, provenance={})
    assert doc["schema"] == SCHEMA and doc["summary"].startswith("1 of 3 nodes (1 of 2 distinct gain pairs)")
    assert "frozen-point guarantees only" in doc["scope"] and "simulation" in doc["scope"]
    assert [n["certificate"] for n in doc["nodes"]] == ["certificates/node-0-0.json", None]


def test_a_node_is_tried_at_levels_up_to_the_goal_only():
    from robust_pi.tuning.certify_gains import levels_to_try

    assert levels_to_try(0.5, 1.0, 0.03) == pytest.approx([0.515, 1.0, 1.03])          # fixed gains: as before
    assert levels_to_try(0.5, 1.0, 0.03, up_to_goal=True) == pytest.approx([0.515, 1.0])
    assert levels_to_try(0.972, 1.0, 0.03) == pytest.approx([1.00116, 2.00232])
    assert levels_to_try(0.972, 1.0, 0.03, up_to_goal=True) == [1.0]   # 1.03 x grid mu is above: the goal itself
    assert levels_to_try(0.2, 1.0, 0.03, up_to_goal=True) == pytest.approx([0.206, 1.0])
