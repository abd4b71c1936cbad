"""The gain schedule against the traditional (SIMC) PI and the best fixed robust PI on the nonlinear plant.

Run: ``python benchmarks/bench_schedule.py [--gains SCHEDULE.json | --formulation F.toml] [--runs 100] [--seeds 2 3]
[--json FILE]``.

For each seed, ``robust_pi.validation.outcome.run_outcome`` on the default scenario (N parameter
draws at the scenario's yaw latency and one sample more, the heavy / slow-wheel corner at +0 and +1,
every slip manoeuvre and the heading step; the same draws and gyro noise for every controller) of

* the schedule (``--gains``: a robust-pi/gains@1 file of kind "scheduled"; default: the node
  table recorded in ``--formulation``, by default formulations/scheduled-pi-v1.toml),
* the scenario's traditional SIMC PI (Kp 28.57, Ki 204.1),
* the best fixed robust PI (``BEST_FIXED``: robust-pi-maxkp-v1's design, Kp 22.64, Ki 10.0),

and the goals (issue 11 item 4): the schedule is robust; its worst split-friction-launch peak is
<= 0.9 x the SIMC PI's and <= the best fixed robust PI's; its worst heading-step IAE is within 5 %
of the SIMC PI's. Each goal is printed with its number and met / NOT met.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
FORMULATION = REPO / "formulations" / "scheduled-pi-v1.toml"
#: the best fixed robust PI found on the default scenario (gyro low-pass, yaw latency 1-2 samples):
#: robust-pi-maxkp-v1's design, robust on 100 draws (seed 2) at 8.36 deg, against 8.80 deg for the best
#: pair of the brute-force grid, (20.5, 16.13); (22.64, 16.13) and (24, 10) oscillate at the heavy
#: corner (benchmarks/README.md, "outcome on the plant with the gyro low-pass")
BEST_FIXED = (22.64, 10.0)
LAUNCH_RATIO, IAE_RATIO = 0.9, 1.05


def schedule(path: Path | None, period: float, formulation: Path = FORMULATION):
    from robust_pi.export.schedule import read_schedule
    from robust_pi.formulation.loader import load_formulation
    from robust_pi.schedule_design.run import formulation_table

    if path is not None:
        return read_schedule(path, control_period=period), str(path)
    return formulation_table(load_formulation(formulation), period), str(formulation)


def goals(s, simc, fixed) -> list[tuple[str, float, bool]]:
    """(text, number, met) of each goal."""
    launch = s.launch_peak_deg / simc.launch_peak_deg
    iae = s.heading_step_iae_deg_s / simc.heading_step_iae_deg_s
    return [("robust (no run unstable or oscillating)", float(s.robust), s.robust),
            (f"launch peak scheduled / SIMC <= {LAUNCH_RATIO}", launch, launch <= LAUNCH_RATIO),
            ("launch peak scheduled / best fixed robust <= 1", s.launch_peak_deg / fixed.launch_peak_deg,
             s.launch_peak_deg <= fixed.launch_peak_deg),
            (f"heading-step IAE scheduled / SIMC <= {IAE_RATIO}", iae, iae <= IAE_RATIO)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gains", type=Path, default=None)
    parser.add_argument("--formulation", type=Path, default=FORMULATION,
                        help="a scheduled formulation whose recorded node table is run (default scheduled-pi-v1)")
    parser.add_argument("--runs", type=int, default=100)
    parser.add_argument("--seeds", type=int, nargs="+", default=[2, 3])
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args()

    from robust_pi.scenario import default_scenario_path, load_scenario
    from robust_pi.validation.outcome import OutcomeOptions, run_outcome
    from robust_pi.validation.outcome_report import failure_text

    scenario = load_scenario(default_scenario_path())
    table, source = schedule(args.gains, float(scenario.firmware.control_period.value), args.formulation)
    simc = (float(scenario.baseline.kp.value), float(scenario.baseline.ki.value))
    print(f"schedule {table.shape[0]} x {table.shape[1]} from {source}; {args.runs} draws per seed")
    rows = []
    all_met = True
    for seed in args.seeds:
        t0 = time.perf_counter()
        o = run_outcome(scenario, {"scheduled": table, "traditional (SIMC)": simc, "best fixed robust": BEST_FIXED},
                        OutcomeOptions(runs=args.runs, seed=seed))
        print(f"\nseed {seed} ({time.perf_counter() - t0:.0f} s)")
        print(f"  {'controller':22s} {'launch peak':>12s} {'heading IAE':>12s}  robust")
        for c in o.controllers:
            print(f"  {c.name:22s} {c.launch_peak_deg:10.2f} ° {c.heading_step_iae_deg_s:8.1f} deg·s  "
                  f"{'yes' if c.robust else 'NO: ' + failure_text(c)[:90]}")
        met = goals(*(o.controller(n) for n in ("scheduled", "traditional (SIMC)", "best fixed robust")))
        for text, value, ok in met:
            print(f"  goal {text}: {value:.3f} {'met' if ok else 'NOT met'}")
        all_met &= all(ok for _, _, ok in met)
        rows.append({"seed": seed, "controllers": [{"name": c.name, "launch_peak_deg": c.launch_peak_deg,
                                                    "heading_step_iae_deg_s": c.heading_step_iae_deg_s,
                                                    "robust": c.robust} for c in o.controllers],
                     "goals": [{"goal": t, "value": v, "met": ok} for t, v, ok in met]})
    print(f"\nall goals met on every seed: {'yes' if all_met else 'NO'}")
    if args.json:
        args.json.write_text(json.dumps({"runs": args.runs, "source": source, "seeds": rows}, indent=1))


if __name__ == "__main__":
    main()
