r"""The outer loop on the nonlinear outcome that chooses the joint design's per-row levels ℓ_i.

The joint design (joint.py) holds every cell of row i (|e_y| = b_i) to μ_RS <= ℓ_i · bound at its
effective gains. ℓ_i = 1 is the identified set's robust-stability limit; ℓ_i > 1 lets that row carry
more gain than the small-signal set proves (the cells of large errors, where the model's clamp and
traction limits already cut the gain), ℓ_i < 1 less. The levels are chosen on the nonlinear plant:

    minimise  J(ℓ) = max( launch / (0.9 · launch_SIMC),  IAE / (1.05 · IAE_SIMC) )   if robust,
              J(ℓ) = 1000 + (number of unstable or oscillating runs)                  otherwise

(launch: worst split-friction-launch peak; IAE: worst heading-step IAE; robust: no run unstable or
oscillating; issue 11's goals, J <= 1 means all met) on ``runs`` draws of ``run_outcome`` at one seed,
by a coordinate search: from ℓ = 1 (or a given start), each row in turn tries ℓ_i × STEP^{±1} and keeps a strict
improvement, for ``passes`` passes (deterministic). This is a search on finitely many simulated runs, not
an optimum or a proof; its result is recorded in the formulation (``[schedule.joint] level``), from which
``tune`` reproduces the table.

Run: ``python -m robust_pi.schedule_design.outer FORMULATION [--runs 30] [--seed 2] [--passes 2] [--budget 40]
[--start L0 L1 ...]``
(prints the levels and the table; writes nothing).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

STEP = 1.15
LEVEL_RANGE = (0.8, 2.5)
LAUNCH_GOAL, IAE_GOAL = 0.9, 1.05
INFEASIBLE = 1e9         #: score of levels the joint design cannot meet
NOT_ROBUST = 1000.0      #: score of a table with failing runs: this plus the number of failing runs


@dataclass(frozen=True, kw_only=True)
class Trial:
    levels: tuple[float, ...]
    score: float
    launch_ratio: float
    iae_ratio: float
    robust: bool


def score(scheduled, simc) -> tuple[float, float, float]:
    """(J, launch ratio, IAE ratio) of a scheduled controller's outcome against SIMC's (module docstring)."""
    launch = scheduled.launch_peak_deg / simc.launch_peak_deg
    iae = scheduled.heading_step_iae_deg_s / simc.heading_step_iae_deg_s
    j = max(launch / LAUNCH_GOAL, iae / IAE_GOAL) if scheduled.robust else NOT_ROBUST + len(scheduled.failures)
    return j, launch, iae


def coordinate_search(evaluate, rows: int, *, passes: int, budget: int = 40, start=None,
                      log=None) -> tuple[Trial, list[Trial]]:
    """Minimise ``evaluate(levels) -> Trial`` over per-row levels (module docstring); (best, every trial).

    Per row: step ℓ_i by STEP up, else down, and keep stepping that way while the score strictly improves;
    rows in order, ``passes`` times or until a pass improves nothing; at most ``budget`` evaluations."""
    say = log or (lambda text: None)
    best = evaluate(tuple(start) if start is not None else (1.0,) * rows)
    trials = [best]
    say(best)
    for _ in range(passes):
        improved = False
        for i in range(rows):
            for factor in (STEP, 1.0 / STEP):
                moved = False
                while len(trials) < budget:
                    levels = list(best.levels)
                    levels[i] = round(float(np.clip(levels[i] * factor, *LEVEL_RANGE)), 6)
                    if tuple(levels) == best.levels or any(t.levels == tuple(levels) for t in trials):
                        break
                    t = evaluate(tuple(levels))
                    trials.append(t)
                    say(t)
                    if not t.score < best.score:
                        break
                    best, moved, improved = t, True, True
                if moved:
                    break
        if not improved:
            break
    return best, trials


def main(argv=None) -> None:
    import argparse
    from pathlib import Path

    from robust_pi.errors import NumericalFailure
    from robust_pi.formulation.loader import load_formulation
    from robust_pi.io.digest import sha256_file
    from robust_pi.scenario import default_scenario_path, load_scenario
    from robust_pi.schedule_design.gain_curve import measure_gain_curve
    from robust_pi.schedule_design.joint import JointSpec, joint_design
    from robust_pi.schedule_design.rs_map import exact_rs, rs_map
    from robust_pi.export.schedule import ScheduleTable
    from robust_pi.tuning.migo import RS_HEADROOM
    from robust_pi.tuning.pipeline import build_problem
    from robust_pi.validation.outcome import OutcomeOptions, run_outcome

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("formulation", type=Path)
    parser.add_argument("--runs", type=int, default=30)
    parser.add_argument("--seed", type=int, default=2)
    parser.add_argument("--passes", type=int, default=2)
    parser.add_argument("--budget", type=int, default=40)
    parser.add_argument("--start", type=float, nargs="+", default=None, help="levels per row to start from (default 1)")
    args = parser.parse_args(argv)
    scenario_path = default_scenario_path()
    scenario, form = load_scenario(scenario_path), load_formulation(args.formulation)
    s, j = form.schedule, form.schedule.joint
    period = float(scenario.firmware.control_period.value)
    problem = build_problem(scenario, form, seed=form.solver.seed, scenario_sha256=sha256_file(scenario_path))
    curve, rsm = measure_gain_curve(scenario, s.sector_frequency), rs_map(problem, j.map_points)
    options = OutcomeOptions(runs=args.runs, seed=args.seed)
    simc = run_outcome(scenario, {"simc": problem.baseline}, options).controller("simc")
    shape = (len(s.e_breakpoints), len(s.de_breakpoints))

    def design(levels):
        spec = JointSpec(smoothness=j.smoothness, kp_weight=np.array(j.kp_weight, float),
                         ki_weight=np.array(j.ki_weight, float), bound=form.objective.goal / RS_HEADROOM,
                         map_points=j.map_points, level=np.repeat(np.array(levels)[:, None], shape[1], axis=1))
        return joint_design(rsm, curve, s.e_breakpoints, spec, kp_range=form.controller.kp_range,
                            ki_range=form.controller.ki_range, exact=lambda pairs: exact_rs(problem, pairs))

    def evaluate(levels):
        try:
            r = design(levels)
        except NumericalFailure:            # e.g. a level below the set's floor: no gains meet it
            return Trial(levels=tuple(levels), score=INFEASIBLE, launch_ratio=math.nan, iae_ratio=math.nan, robust=False)
        table = ScheduleTable(e_breakpoints=np.array(s.e_breakpoints), de_breakpoints=np.array(s.de_breakpoints),
                              kp=r.kp, ki=r.ki, control_period=period, source=str(args.formulation))
        o = run_outcome(scenario, {"scheduled": table}, options).controller("scheduled")
        value, launch, iae = score(o, simc)
        return Trial(levels=tuple(round(x, 6) for x in levels), score=value, launch_ratio=launch, iae_ratio=iae,
                     robust=o.robust)

    best, trials = coordinate_search(evaluate, shape[0], passes=args.passes, budget=args.budget, start=args.start,
                                     log=lambda t: print(t, flush=True))
    r = design(best.levels)
    print(f"\nbest levels {list(best.levels)} (score {best.score:.4f}, {len(trials)} trials)")
    print("kp", np.round(r.kp, 4).tolist())
    print("ki", np.round(r.ki, 4).tolist())


if __name__ == "__main__":
    main()
