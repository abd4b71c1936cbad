"""A seeded, deterministic search of a few-parameter family of gain schedules on the nonlinear plant.

Run: ``python benchmarks/bench_schedule_search.py [--runs 16] [--seeds 2] [--passes 2] [--budget 120] [--step 1.25]
[--start JSON] [--log FILE.jsonl] [--margin 0.1] [--margin-keys kp_b ki_b e_b] [--confirm 100] [--confirm-seeds 2 3]
[--confirm-margin-keys ...] [--held-out 100 ... 111]``.

Family (|e_y| breakpoints 0 < e_a < e_b < e_c < e_d rad; |Δe_y| breakpoints 0, 0.005, 0.015 rad per period):

    Kp(|e|) = kp0 at 0 and e_a, kp_b at e_b, kp_c at e_c, kp_d at e_d (bilinear, held beyond e_d),
    Ki(|e|) = ki0 at 0 and e_a, ki_b at e_b, ki_c at e_c, ki_d at e_d,

(with ``de_a`` given, a fourth |Δe_y| breakpoint 0 < de_a < 0.005 between the first two, where every row
is as at |Δe_y| = 0), the same in every |Δe_y| column except that at |Δe_y| = 0.015 (the error moving at the 3 rad/s output
clamp times T_c) Kp of the rows e_c and e_d is multiplied by ``de_kp``, at |Δe_y| >= 0.005 Kp of the row
e_b by ``de_kp_b``, and at |Δe_y| = 0.015 only Kp of the row e_b by ``de_kp_b2`` (all 1: the Δe_y axis
unused; ``de_kp_b2`` leaves the launch band's Kp unchanged for |Δe_y| <= 0.005, bilinear in between). So the
small-error band |e| <= e_a carries a fixed PI inside the fixed-PI robust set (the heavy corner's lightly
damped small-amplitude modes live there), the launch band around e_b a high Kp, and the turn (e_c, e_d) the
integral action.

Score of a table (as robust_pi/schedule_design/outer.py): on ``runs`` draws of ``run_outcome`` at each search seed
(robust_pi/validation/outcome.py; the draws at the scenario's latency and +1 sample, the heavy / slow-wheel
corner at +0 and +1, every slip manoeuvre and the heading step),

    J = max( launch / (0.9 launch_SIMC), IAE / (1.05 IAE_SIMC) )   if no run is unstable or oscillating,
    J = 1000 + number of failing runs                               otherwise,

the largest over the search seeds (each against SIMC on the same draws) and, with ``--margin m``, over the
tables with one of ``--margin-keys`` multiplied by 1 ± m (the robustness margin), where then a failing run of
any of these tables at any search seed counts: J = 1000 + the failing runs summed over the tables and seeds;
J <= 1 means issue 11's item-4 goals are met on those runs (the launch against the best fixed robust PI
is logged, and printed with the confirmation). Search: coordinate descent from ``--start`` (default: the table shipped in
formulations/scheduled-pi-v1.toml before this search), each parameter in turn multiplied by
``--step``^{±1} (default STEP; breakpoints kept increasing), a strict improvement kept and the same direction tried again,
``passes`` passes or until a pass improves nothing, at most ``budget`` evaluations. Deterministic (the
outcome is seeded); a search on finitely many simulated runs, not an optimum or a proof. Every
evaluation is printed (and appended to ``--log``); the best is then run on ``--confirm`` draws at each
of ``--confirm-seeds`` against SIMC and the best fixed robust PI, with the goals, and its margin moves
(each of ``--confirm-margin-keys`` × 1 ± m) there.

Selection protocol (benchmarks/README.md, "Gain schedule: held-out seeds and a margin"): the search and the
confirmation use design seeds only; the ``--held-out`` seeds are run once, on the chosen table, after
everything else, and are never used to choose (a table that fails there is reported, not tuned on them).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from robust_pi.schedule_design.outer import IAE_GOAL, LAUNCH_GOAL, NOT_ROBUST, score

STEP = 1.25
DE_BREAKPOINTS = (0.0, 0.005, 0.015)
#: robust-pi-maxkp-v1's design, the best fixed robust PI on the default scenario (benchmarks/README.md,
#: "outcome on the plant with the gyro low-pass and the ranged latency")
BEST_FIXED = (22.64, 10.0)
#: the parameters in search order, and the table shipped in scheduled-pi-v1 before this search
ORDER = ("kp_c", "ki_c", "kp_b", "ki_d", "kp_d", "e_c", "e_b", "ki_b", "de_kp", "e_d", "kp0", "ki0", "e_a",
         "de_kp_b", "de_kp_b2", "de_a")
SHIPPED = {"e_a": 0.01, "e_b": 0.04, "e_c": 0.1, "e_d": 0.3, "kp0": 22.64, "ki0": 10.0, "kp_b": 60.0,
           "ki_b": 10.0, "kp_c": 22.64, "ki_c": 10.0, "kp_d": 20.0, "ki_d": 250.0, "de_kp": 1.0}
BREAKPOINTS = ("e_a", "e_b", "e_c", "e_d")


def table_arrays(p: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(e breakpoints, Δe breakpoints, Kp, Ki) of the family's member ``p`` (module docstring)."""
    e_bp = np.array([0.0, p["e_a"], p["e_b"], p["e_c"], p["e_d"]])
    de_bp = np.array(DE_BREAKPOINTS if "de_a" not in p else (0.0, p["de_a"], *DE_BREAKPOINTS[1:]))
    kp_rows = np.array([p["kp0"], p["kp0"], p["kp_b"], p["kp_c"], p["kp_d"]])
    ki_rows = np.array([p["ki0"], p["ki0"], p["ki_b"], p["ki_c"], p["ki_d"]])
    kp = np.repeat(kp_rows[:, None], len(de_bp), axis=1)
    kp[3:, -1] *= p["de_kp"]
    kp[2, de_bp >= DE_BREAKPOINTS[1]] *= p.get("de_kp_b", 1.0)
    kp[2, -1] *= p.get("de_kp_b2", 1.0)
    ki = np.repeat(ki_rows[:, None], len(de_bp), axis=1)
    return e_bp, de_bp, kp, ki


def make_table(p: dict, period: float):
    from robust_pi.export.schedule import ScheduleTable

    e_bp, de_bp, kp, ki = table_arrays(p)
    return ScheduleTable(e_breakpoints=e_bp, de_breakpoints=de_bp, kp=kp, ki=ki, control_period=period,
                         source="bench_schedule_search")


def valid(p: dict) -> bool:
    e = [p[k] for k in BREAKPOINTS]
    de_ok = "de_a" not in p or 0.0 < p["de_a"] < DE_BREAKPOINTS[1]
    return all(a < b for a, b in zip(e, e[1:])) and e[0] > 0 and all(v > 0 for v in p.values()) and de_ok


def moved(p: dict, key: str, factor: float) -> dict:
    q = dict(p)
    q[key] = round(p[key] * factor, 6 if key in BREAKPOINTS or key == "de_a" else 4)
    return q


def ratios(s, simc, fixed) -> dict:
    return {"launch_simc": s.launch_peak_deg / simc.launch_peak_deg,
            "launch_fixed": s.launch_peak_deg / fixed.launch_peak_deg,
            "iae_simc": s.heading_step_iae_deg_s / simc.heading_step_iae_deg_s}


def search(evaluate, start: dict, *, passes: int, budget: int, say, step: float = STEP) -> tuple[dict, float, int]:
    """Coordinate descent of the module docstring; (best parameters, best score, evaluations)."""
    seen = {}

    def J(p):
        key = json.dumps(p, sort_keys=True)
        if key not in seen:
            seen[key] = evaluate(p)
        return seen[key]

    best, best_j = start, J(start)
    for _ in range(passes):
        improved = False
        for key in ORDER:
            for factor in (step, 1.0 / step):
                went = False
                while len(seen) < budget:
                    if key not in best:
                        break
                    q = moved(best, key, factor)
                    if not valid(q) or json.dumps(q, sort_keys=True) in seen:
                        break
                    j = J(q)
                    if not j < best_j:
                        break
                    best, best_j, went, improved = q, j, True, True
                    say(f"  better: {key} -> {q[key]} (J {j:.4f})")
                if went:
                    break
        if not improved or len(seen) >= budget:
            break
    return best, best_j, len(seen)


def show(p: dict) -> str:
    e_bp, de_bp, kp, ki = table_arrays(p)
    return (f"|e_y| {np.round(e_bp, 4).tolist()}  |Δe_y| {np.round(de_bp, 4).tolist()}\n  Kp {np.round(kp, 4).tolist()}\n"
            f"  Ki {np.round(ki[:, 0], 4).tolist()} (every column)")


def margin_moves(p: dict, keys, m: float) -> list[tuple[str, dict]]:
    """The tables with one of ``keys`` (present in ``p``) multiplied by 1 + m or 1 - m (breakpoints kept
    increasing: a move that breaks the order is left out, and named in the label)."""
    out = []
    for key in keys:
        if key not in p:
            continue
        for f in (1.0 + m, 1.0 - m):
            q = dict(p, **{key: p[key] * f})
            if valid(q):
                out.append((f"{key} x {f:g}", q))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=16)
    parser.add_argument("--seeds", type=int, nargs="+", default=[2], help="search seeds (J: the worst over them)")
    parser.add_argument("--passes", type=int, default=2)
    parser.add_argument("--budget", type=int, default=120)
    parser.add_argument("--step", type=float, default=STEP)
    parser.add_argument("--start", type=str, default=None, help="JSON of family parameters (default: SHIPPED)")
    parser.add_argument("--log", type=Path, default=None)
    parser.add_argument("--margin", type=float, default=0.0, help="relative move of the margin keys (0: none)")
    parser.add_argument("--margin-keys", nargs="*", default=["kp_b", "ki_b", "e_b"])
    parser.add_argument("--confirm", type=int, default=100)
    parser.add_argument("--confirm-seeds", type=int, nargs="*", default=[2, 3])
    parser.add_argument("--confirm-margin-keys", nargs="*", default=[])
    parser.add_argument("--held-out", type=int, nargs="*", default=[], help="seeds run once at the end, never searched")
    args = parser.parse_args()
    if set(args.held_out) & (set(args.seeds) | set(args.confirm_seeds)):
        parser.error("a held-out seed may not be a search or confirmation seed")

    from robust_pi.scenario import default_scenario_path, load_scenario
    from robust_pi.validation.outcome import OutcomeOptions, run_outcome

    scenario = load_scenario(default_scenario_path())
    period = float(scenario.firmware.control_period.value)
    simc_gains = (float(scenario.baseline.kp.value), float(scenario.baseline.ki.value))
    refs = {}
    for seed in args.seeds:
        ref = run_outcome(scenario, {"simc": simc_gains, "fixed": BEST_FIXED}, OutcomeOptions(runs=args.runs, seed=seed))
        refs[seed] = simc, fixed = ref.controller("simc"), ref.controller("fixed")
        print(f"{args.runs} draws, seed {seed}: SIMC {simc_gains} launch {simc.launch_peak_deg:.3f} deg, IAE "
              f"{simc.heading_step_iae_deg_s:.2f} deg s, robust {simc.robust}; best fixed robust {BEST_FIXED} "
              f"launch {fixed.launch_peak_deg:.3f} deg, IAE {fixed.heading_step_iae_deg_s:.2f} deg s, robust "
              f"{fixed.robust}", flush=True)

    def one(p):
        worst, parts = -1.0, []
        for seed, (simc, fixed) in refs.items():
            s = run_outcome(scenario, {"s": make_table(p, period)}, OutcomeOptions(runs=args.runs, seed=seed)).controller("s")
            j, r = score(s, simc)[0], ratios(s, simc, fixed)
            worst = max(worst, j)
            parts.append({"seed": seed, "J": j, "launch": s.launch_peak_deg, "iae": s.heading_step_iae_deg_s,
                          "failures": len(s.failures), **r})
        return worst, parts

    def evaluate(p):
        t0 = time.perf_counter()
        worst, parts = one(p)
        moves, failing = {}, sum(q["failures"] for q in parts)
        for label, q in margin_moves(p, args.margin_keys, args.margin) if args.margin else ():
            moves[label], more = one(q)
            failing += sum(r["failures"] for r in more)
        j = max([worst, *moves.values()]) if failing == 0 else NOT_ROBUST + failing
        text = "  ".join(f"[seed {q['seed']}: launch {q['launch']:.3f} ({q['launch_simc']:.3f} SIMC) IAE {q['iae']:.2f} "
                         f"({q['iae_simc']:.3f} SIMC) fail {q['failures']}]" for q in parts)
        margin = f"  moves {json.dumps({k: round(v, 4) for k, v in moves.items()})}" if moves else ""
        print(f"J {j:8.4f} (table {worst:.4f})  {text}{margin}  {time.perf_counter() - t0:.0f} s  "
              f"{json.dumps(p, sort_keys=True)}", flush=True)
        if args.log:
            with args.log.open("a") as f:
                f.write(json.dumps({"params": p, "J": j, "table_J": worst, "seeds": parts, "moves": moves}) + "\n")
        return j

    start = json.loads(args.start) if args.start else dict(SHIPPED)
    best, best_j, n = search(evaluate, start, passes=args.passes, budget=args.budget, say=print, step=args.step)
    print(f"\nbest of {n} evaluations: J {best_j:.4f}\n  {show(best)}\n  {json.dumps(best, sort_keys=True)}")
    for seed in args.confirm_seeds:
        confirm(scenario, best, period, simc_gains, seed, args.confirm, f"confirm (design seed) {seed}")
    for label, q in margin_moves(best, args.confirm_margin_keys, args.margin or 0.1) if args.confirm_margin_keys else ():
        for seed in args.confirm_seeds:
            confirm(scenario, q, period, simc_gains, seed, args.confirm, f"margin move {label}, design seed {seed}",
                    brief=True)
    for seed in args.held_out:
        confirm(scenario, best, period, simc_gains, seed, args.confirm, f"HELD-OUT seed {seed}")


def confirm(scenario, p: dict, period: float, simc_gains, seed: int, runs: int, title: str, brief: bool = False) -> dict:
    """``p`` against SIMC and the best fixed robust PI on ``runs`` draws at ``seed``; prints and returns the ratios."""
    from robust_pi.validation.outcome import OutcomeOptions, run_outcome
    from robust_pi.validation.outcome_report import failure_text

    o = run_outcome(scenario, {"scheduled": make_table(p, period), "simc": simc_gains, "fixed": BEST_FIXED},
                    OutcomeOptions(runs=runs, seed=seed))
    s, c, f = (o.controller(n) for n in ("scheduled", "simc", "fixed"))
    r = ratios(s, c, f)
    print(f"\n{title}, {runs} draws:", flush=True)
    for x in ((s,) if brief else (s, c, f)):
        print(f"  {x.name:10s} launch {x.launch_peak_deg:.3f} deg  IAE {x.heading_step_iae_deg_s:.2f} deg s  "
              f"robust {x.robust} ({len(x.failures)} failing runs)")
    if s.failures:
        print("  " + failure_text(s).replace("\n", "\n  "))
    print(f"  goals: robust {s.robust}; launch / SIMC {r['launch_simc']:.3f} (<= {LAUNCH_GOAL}); launch / "
          f"fixed {r['launch_fixed']:.3f} (<= 1); IAE / SIMC {r['iae_simc']:.3f} (<= {IAE_GOAL})", flush=True)
    return {"seed": seed, "robust": s.robust, "failures": len(s.failures), **r}


if __name__ == "__main__":
    main()
