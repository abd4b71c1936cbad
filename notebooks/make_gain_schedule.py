"""Writes notebooks/gain-schedule.ipynb, executed: ``python notebooks/make_gain_schedule.py``
(notebook_build.py).

``SMOKE`` is the fast run of the default test suite; the saved notebook is the full run.
"""

from notebook_build import main

SMOKE = """RUNS, SEED = 4, 2"""

CELLS = [
    ("md", """# The gain schedule over (|e_y|, |Δe_y|): what it is, what is proven, what it buys

The study's "controller A" adjusts Kp and Ki from the heading error e_y and its increment Δe_y. Here it
is the shipped node table of `formulations/scheduled-pi-v1.toml`, interpolated bilinearly inside the
incremental PI at every control period (one definition for the simulation, the C code and the
per-node certificates: `robust_pi.model.heading_law`, docs/firmware.md). This notebook

1. shows the table and the gains the run-time controller interpolates from it;
2. says which nodes are proven at their frozen point (μ over the identified uncertainty set) and which
   are not: only frozen-point guarantees are claimed, none for the loop while the gains move;
3. measures on the nonlinear slip plant what the schedule buys against the traditional (SIMC) PI and
   against the best fixed robust PI (robust-pi-maxkp-v1's design), with the same verdict `tune` uses."""),
    ("code", """%matplotlib inline
import numpy as np
import matplotlib.pyplot as plt

from robust_pi.formulation import load_formulation
from robust_pi.schedule_design.run import formulation_table
from robust_pi.scenario import default_scenario_path, load_scenario

scenario = load_scenario(default_scenario_path())
period = float(scenario.firmware.control_period.value)
table = formulation_table(load_formulation("../formulations/scheduled-pi-v1.toml"), period)
print("|e_y| breakpoints (rad):          ", table.e_breakpoints)
print("|Δe_y| breakpoints (rad/period):  ", table.de_breakpoints)
print("Kp nodes (1/s):\\n", table.kp)
print("Ki nodes (1/s²):\\n", table.ki)"""),
    ("code", """# parameter draws of the Monte Carlo, seed
RUNS, SEED = 30, 2""", ["parameters"]),
    ("md", """## 1. The gains the controller runs

Between breakpoints the gains are bilinear in (|e_y|, |Δe_y|); beyond the last breakpoint they are
held. `ScheduleTable.gains` evaluates them exactly as the run-time controller does; at every node it
returns the node's gains."""),
    ("code", """e = np.linspace(0.0, 0.4, 401)
fig, axes = plt.subplots(1, 2, figsize=(11, 3.6))
for ax, which, unit in zip(axes, (0, 1), ("Kp (1/s)", "Ki (1/s²)")):
    for de in table.de_breakpoints:
        ax.plot(e, [table.gains(x, de)[which] for x in e], label=f"|Δe_y| = {de:g} rad/period")
    ax.set_xlabel("|e_y| (rad)"); ax.set_ylabel(unit); ax.grid(alpha=0.3)
    for b in table.e_breakpoints:
        ax.axvline(b, color="k", lw=0.4, alpha=0.4)
axes[0].legend(fontsize=8)
fig.suptitle("scheduled gains along |e_y| (vertical lines: breakpoints)", fontsize=10)
fig.tight_layout()
nodes_ok = all(table.gains(x, y) == (table.kp[i, j], table.ki[i, j])
               for i, x in enumerate(table.e_breakpoints) for j, y in enumerate(table.de_breakpoints))
print("gains at every node equal the node's:", nodes_ok)
assert nodes_ok"""),
    ("md", """## 2. What is proven: the nodes at their frozen point

Each distinct node gain pair, frozen, is a fixed PI; its robust-stability μ over the identified set
(grid upper bound, uncertainty blocks only) says whether a certificate can exist. The large-error nodes
carry more gain than the linear set allows: there the output clamp and the μN traction limit cut the
effective loop gain (the sectors `tune` measures, robust_pi/schedule_design/sector.py), an argument the
nonlinear simulation carries, not a proof (docs/certificates.md)."""),
    ("code", """from robust_pi.formulation import default_formulation_path
from robust_pi.io.digest import sha256_file
from robust_pi.tuning.pipeline import build_problem, grid_mu

problem = build_problem(scenario, load_formulation(default_formulation_path()), seed=0,
                        scenario_sha256=sha256_file(default_scenario_path()))
pairs = sorted({(float(p), float(i)) for p, i in zip(table.kp.ravel(), table.ki.ravel())})
mu_rs = {pair: float(np.max(grid_mu(problem, *pair, performance=False))) for pair in pairs}
for (kp, ki), mu in mu_rs.items():
    count = int(np.sum((table.kp == kp) & (table.ki == ki)))
    print(f"Kp = {kp:6.2f}, Ki = {ki:6.1f} ({count:2d} nodes): grid μ_RS = {mu:.3f} -> "
          + ("can be certified (robust stability)" if mu < 1 else "NOT provable on the identified set"))
assert any(mu < 1 for mu in mu_rs.values()) and any(mu >= 1 for mu in mu_rs.values())"""),
    ("md", """## 3. What it buys on the nonlinear plant

`robust_pi.validation.outcome` on the default scenario: the worst split-friction-launch peak and the
worst heading-step IAE over the parameter draws, and the verdict *robust* (no run unstable or in
sustained oscillation over the draws and at the heavy / slow-wheel corner, at the latency range's top
and one sample beyond). benchmarks/README.md (section "gain schedule") has the 100-draw figures on three
seeds, and what the schedule does not reach."""),
    ("code", """from robust_pi.validation.outcome import OutcomeOptions, run_outcome
from robust_pi.validation.outcome_report import failure_text

controllers = {"scheduled": table, "traditional (SIMC)": problem.baseline, "best fixed robust (max-Kp)": (22.64, 10.0)}
outcome = run_outcome(scenario, controllers, OutcomeOptions(runs=RUNS, seed=SEED))
for c in outcome.controllers:
    print(f"{c.name:28s} launch peak {c.launch_peak_deg:5.2f} deg, heading-step IAE {c.heading_step_iae_deg_s:6.1f} deg s, "
          f"robust: {c.robust} ({failure_text(c)[:90]})")
s, t, f = (outcome.controller(n) for n in controllers)
assert s.robust and not t.robust
assert s.launch_peak_deg < f.launch_peak_deg and s.heading_step_iae_deg_s < f.heading_step_iae_deg_s"""),
    ("code", """from robust_pi.validation.runner import run_validation

fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
for (name, value), color in zip(controllers.items(), ("C0", "C3", "C2")):
    kw = dict(schedule=value, kp=0.0, ki=0.0) if name == "scheduled" else dict(kp=value[0], ki=value[1])
    run = run_validation(scenario, manoeuvres=("split-friction-launch", "heading-step"), runs=1, seed=0, **kw)
    for ax, m in zip(axes, run.manoeuvres):
        tr = m.trajectory
        ax.plot(tr.t, np.degrees(tr.psi_true[0] - tr.heading_setpoint[0]), color=color, label=name)
        ax.set_title(f"{m.name}, nominal robot", fontsize=10)
for ax in axes:
    ax.set_xlabel("t (s)"); ax.set_ylabel("true heading − setpoint (deg)"); ax.grid(alpha=0.3)
axes[0].legend(fontsize=8)
fig.tight_layout()"""),
    ("md", """Reading: the schedule keeps moderate gains where the error is small (the one node pair whose
linear proof holds), puts much more proportional gain in the launch band while the error moves slowly (less
once it moves at a turn's rates) and integral gain for large turns (where the output clamp limits what the gain
can do). On these draws it is robust where the traditional PI oscillates, its launch peak is well below the
traditional PI's and far below the best fixed robust PI's, and it turns as fast as the traditional PI. That is a
simulation verdict: the table was chosen on design seeds 0-11 and then run once on held-out seeds 100-111 at 100
draws each, where it meets the goals on 10 of the 12 (seed 101: heading-step IAE 1.068 x SIMC's; seed 111: one
oscillating run, the heavy corner's heading step at one extra sample of latency); its margin is partial: some
single 10 % moves of its parameters (the launch band's Kp, its breakpoint, Kp of the first turn row) make one
heavy-corner or +1-latency run oscillate
(benchmarks/README.md, "Gain schedule: held-out seeds and a margin")."""),
]

if __name__ == "__main__":
    main(CELLS, __file__)
