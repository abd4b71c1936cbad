"""One ``robust-pi tune`` run of a formulation of kind ``"scheduled"`` (no I/O here).

Steps: the identified uncertain plant (as for fixed gains, cached), the node table (the formulation's
``[schedule]`` kp, ki as written, or with ``[schedule.joint]`` the joint design of joint_run.py), each
node's effective-gain sector on the slip plant (sector.py), frozen-point certificates of the distinct
node pairs (cells.py), and the short nonlinear outcome (robust_pi.validation.outcome) of the schedule,
the scenario's traditional PI and the small-error node's fixed PI, and the hull LMI (hull.py). On an
executor the node pairs, the nonlinear measurements and the hull LMI are all jobs (jobs.py, side_jobs.py),
so they run beside each other; the outputs are those of the serial run. Outputs: gains.json (gains@1, kind
"scheduled"), gains.csv, schedule-certificate.json, certificates/node-I-J.json for each proven pair, report.md.

``goal_met`` (exit 0) only when every node is proven and the schedule is robust in the simulation;
otherwise everything is still written and tune exits 1.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from robust_pi.errors import BadInputError
from robust_pi.export.gains import gains_csv, schedule_document
from robust_pi.export.schedule import ScheduleTable
from robust_pi.io.atomic import dumps_json
from robust_pi.io.digest import sha256_file
from robust_pi.schedule_design.certificate_doc import certificate_name, schedule_certificate
from robust_pi.schedule_design.jobs import run_cells, ship
from robust_pi.schedule_design.hull import hull_words
from robust_pi.schedule_design.joint_run import design_table
from robust_pi.schedule_design.report import schedule_report
from robust_pi.schedule_design.side_jobs import NAMES, VALIDATION_RUNS, SideJobs

SUMMARY_NAME = "schedule-certificate.json"


@dataclass(frozen=True, kw_only=True)
class ScheduleRun:
    files: dict[str, bytes]
    summary: dict

    @property
    def goal_met(self) -> bool:
        return bool(self.summary["goal_met"])


def formulation_table(formulation, period: float) -> ScheduleTable:
    s = formulation.schedule
    if s.kp is None:
        raise BadInputError("tune needs the node gains of the schedule (schedule.kp and schedule.ki)",
                            source=formulation.source, key="schedule.kp")
    return ScheduleTable(e_breakpoints=np.array(s.e_breakpoints), de_breakpoints=np.array(s.de_breakpoints),
                         kp=np.array(s.kp), ki=np.array(s.ki), control_period=period, source=formulation.source)


def run_schedule_tune(scenario, formulation, *, scenario_path: Path, formulation_path: Path, seed: int,
                      log=None, executor=None, checkpoint=None) -> ScheduleRun:
    """The run of the module docstring; the node pairs' certificates are jobs on ``executor`` (None: this
    process), resumed from and kept in ``checkpoint`` (a jobs.CellCheckpoint, or None)."""
    from robust_pi.certificate import certificate_to_json
    from robust_pi.tuning.pipeline import build_problem
    from robust_pi.report.tune import CACHE_WORDS

    say = log or (lambda text: None)
    period = float(scenario.firmware.control_period.value)
    if formulation.schedule.joint is None:
        table = formulation_table(formulation, period)
    say("identifying the uncertain heading plant on the slip plant ...")
    problem = build_problem(scenario, formulation, seed=seed, scenario_sha256=sha256_file(scenario_path))
    say(f"identified plant: {CACHE_WORDS[problem.plant_cache]}")
    joint = None
    if formulation.schedule.joint is not None:
        table, joint = design_table(scenario, problem, formulation, period, log=say)
    provenance = {"scenario": scenario.name, "scenario_sha256": sha256_file(scenario_path),
                  "formulation": formulation.name, "formulation_sha256": sha256_file(formulation_path)}
    source = {**provenance, "uncertain_plant": problem.loop.description,
              "identification_evidence": problem.loop.evidence}
    shipped = None if executor is None else ship(problem)
    side = SideJobs(executor, scenario=scenario, table=table, baseline=problem.baseline,
                    omega=formulation.schedule.sector_frequency, seed=seed, shipped=shipped, loop=problem.loop)
    if executor is not None:
        say("on the executor beside the node pairs: the nodes' sectors and the validation on the nonlinear slip "
            f"plant ({VALIDATION_RUNS} draws and the heavy corner), and the hull LMI ...")
    verdicts = run_cells(problem, table.kp, table.ki, source=source, executor=executor, checkpoint=checkpoint, log=say,
                         shipped=shipped)
    if executor is None:
        say("measuring each node's effective-gain sector and validating on the nonlinear slip plant "
            f"({VALIDATION_RUNS} draws and the heavy corner; latency in its range and one sample beyond) ...")
    sectors, validation = side.nonlinear()
    goal = formulation.objective.goal
    mu = [[next(v.mu_grid for v in verdicts if (i, j) in v.nodes) for j in range(table.shape[1])]
          for i in range(table.shape[0])]
    gains = schedule_document(e_breakpoints=table.e_breakpoints, de_breakpoints=table.de_breakpoints, kp=table.kp,
                              ki=table.ki, period=period,
                              mu_peak=mu if all(x is not None for row in mu for x in row) else None,
                              provenance={**provenance, "seed": int(seed)}, certificate=SUMMARY_NAME)
    summary_doc = schedule_certificate(verdicts, sectors, goal=goal, provenance=provenance)
    summary_doc["design"] = joint.describe() if joint is not None else {"method": "table as written in the formulation"}
    if executor is None:
        say("quadratic stability over the hull of the table's gains (nominal plant, then the real-parameter box) ...")
    summary_doc["hull"] = side.hull()
    files = {"gains.json": dumps_json(gains).encode(), "gains.csv": gains_csv(gains).encode(),
             SUMMARY_NAME: dumps_json(summary_doc).encode()}
    for v in verdicts:
        if v.proven:      # the certificate states its goal and gains (cells.certify_pair)
            files[certificate_name(v)] = dumps_json(certificate_to_json(v.certificate)).encode()
    files["report.md"] = schedule_report(name=formulation.name, scenario=scenario.name, table=table, sectors=sectors,
                                         verdicts=verdicts, validation=validation, names=NAMES, goal=goal,
                                         cache_words=CACHE_WORDS[problem.plant_cache], joint=joint,
                                         hull=summary_doc["hull"]).encode()
    robust = validation.controller(NAMES[0]).robust
    all_proven = all(v.proven for v in verdicts)
    verdict = (f"{summary_doc['summary']}; over the identified set with its unmodelled dynamics only frozen-point guarantees hold; "
               f"{hull_words(summary_doc['hull'])}; the schedule is "
               f"{'robust' if robust else 'NOT robust'} on the nonlinear plant ({VALIDATION_RUNS} draws and the heavy corner)")
    summary = {"kind": "scheduled", "formulation": formulation.name, "scenario": scenario.name,
               "nodes_proven": sum(len(v.nodes) for v in verdicts if v.proven),
               "nodes": int(table.kp.size), "robust_in_simulation": robust, "goal_met": all_proven and robust,
               "verdict": verdict, "design": "joint" if joint is not None else "as written"}
    if joint is not None:
        summary["recorded_table_matches"] = joint.recorded_matches
    return ScheduleRun(files=files, summary=summary)
