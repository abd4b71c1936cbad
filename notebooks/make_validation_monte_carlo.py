"""Writes notebooks/validation-monte-carlo.ipynb, executed: ``python notebooks/make_validation_monte_carlo.py``
(notebook_build.py).

``SMOKE`` is the fast run of the default test suite; the saved notebook is the full run.
"""

from notebook_build import main

SMOKE = """GRID, RUNS, SEED = 5, 4, 2
FIGURE_RUNS = 8"""

CELLS = [
    ("md", """# Validation on the nonlinear slip plant: a brute-force search and the large disturbance

The certificate covers the linear uncertainty set; saturations, quantisation and the μN traction
limit are outside it and are validated by simulation only (docs/certificates.md §not-covered,
docs/math.md §saturation). This notebook runs that validation on the default scenario:

1. **Brute force.** Every (Kp, Ki) of a log grid is evaluated by `robust_pi.validation.outcome`, the
   short Monte Carlo `robust-pi tune` runs on its result (docs/architecture.md §tune, step 9): the worst
   split-friction-launch peak and the worst heading-step IAE over N parameter draws, and the verdict
   *robust* when no run is unstable or in sustained oscillation over the draws at one extra sample of
   yaw latency, nor at the heavy / slow-wheel corner of the parameter box at +0 and +1 sample. A
   verdict on these runs, not a proof. The tuned and the traditional PI are placed on the same map.
2. **The large disturbance** (`wheel-unloaded`: two diagonal wheels carry half their load during the
   launch, docs/scenarios.md §manoeuvres): the heading deviation of the robust (tuned) and the
   traditional PI side by side, over parameter draws and at the heavy corner (the study's Figure 9
   pair)."""),
    ("code", """%matplotlib inline
import numpy as np
import matplotlib.pyplot as plt

from robust_pi.scenario import default_scenario_path, load_scenario, sample
from robust_pi.formulation import default_formulation_path, load_formulation
from robust_pi.io.digest import sha256_file
from robust_pi.tuning.pipeline import build_problem, design_problem
from robust_pi.validation.outcome import OutcomeOptions, controller_outcome

scenario_path = default_scenario_path()
scenario = load_scenario(scenario_path)
problem = build_problem(scenario, load_formulation(default_formulation_path()), seed=0,
                        scenario_sha256=sha256_file(scenario_path))
_, design, _ = design_problem(problem, seed=0)               # what `robust-pi tune` designs
pis = {"robust (tuned)": (design.kp, design.ki), "traditional (SIMC)": problem.baseline}
for name, (kp, ki) in pis.items():
    print(f"{name:20s} Kp = {kp:.4g} 1/s, Ki = {ki:.4g} 1/s^2")"""),
    ("code", """# grid points per axis, parameter draws per gain pair, seed; draws in the large-disturbance figure
GRID, RUNS, SEED = 7, 8, 2
FIGURE_RUNS = 16""", ["parameters"]),
    ("md", """## 1. Brute force over (Kp, Ki)

Log grid over Kp ∈ [4, 80] 1/s and Ki ∈ [4, 320] 1/s² (the ranges of `benchmarks/bench_outcome.py`,
here coarser and with fewer draws). Every pair sees the same parameter draws, latencies and gyro noise,
so the figures differ only by the gains (`robust_pi.validation.outcome`)."""),
    ("code", """import time

options = OutcomeOptions(runs=RUNS, seed=SEED)
draws = sample(scenario, np.random.default_rng(SEED), RUNS)
kps, kis = np.geomspace(4, 80, GRID), np.geomspace(4, 320, GRID)
began = time.perf_counter()
grid = [controller_outcome(scenario, "grid", kp, ki, options, draws) for kp in kps for ki in kis]
named = {name: controller_outcome(scenario, name, kp, ki, options, draws) for name, (kp, ki) in pis.items()}
print(f"{len(grid) + len(named)} gain pairs x {RUNS} draws (+ the corner) in {time.perf_counter() - began:.1f} s")

def failures(r):
    counts = {}
    for f in r.failures:
        key = f"{f.manoeuvre} at {f.case.label}: {f.verdict}"
        counts[key] = counts.get(key, 0) + 1
    return "; ".join(f"{n}x {k}" for k, n in sorted(counts.items())) or "none"

robust = [r for r in grid if r.robust]
best = min(robust, key=lambda r: r.launch_peak_deg)
print(f"robust pairs: {len(robust)} of {len(grid)}; best robust launch peak: Kp = {best.kp:.3g}, Ki = {best.ki:.3g}: "
      f"{best.launch_peak_deg:.2f} deg (heading-step IAE {best.heading_step_iae_deg_s:.1f} deg s)")
for name, r in named.items():
    print(f"{name:20s} launch peak {r.launch_peak_deg:.2f} deg ({r.launch_peak_deg / best.launch_peak_deg:.2f}x the best "
          f"robust pair), heading-step IAE {r.heading_step_iae_deg_s:.1f} deg s, robust: {r.robust}; failing runs: {failures(r)}")
assert named["robust (tuned)"].robust
assert all(np.isfinite(r.launch_peak_deg) and np.isfinite(r.heading_step_iae_deg_s) for r in robust)
assert best.launch_peak_deg <= min(r.launch_peak_deg for r in robust)"""),
    ("code", """fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
ax = axes[0]
peaks = np.array([r.launch_peak_deg for r in robust])
dots = ax.scatter([r.kp for r in robust], [r.ki for r in robust], c=peaks, cmap="viridis_r", s=60, label="robust pair")
fig.colorbar(dots, ax=ax, label="worst launch peak (deg)")
bad = [r for r in grid if not r.robust]
ax.scatter([r.kp for r in bad], [r.ki for r in bad], marker="x", color="C3", label="not robust")
for (name, r), marker in zip(named.items(), ("D", "*")):
    ax.scatter([r.kp], [r.ki], marker=marker, s=160, facecolor="none", edgecolor="k", lw=1.5, label=name)
ax.set_xscale("log"); ax.set_yscale("log"); ax.set_xlabel("Kp (1/s)"); ax.set_ylabel("Ki (1/s²)")
ax.set_xticks(kps, [f"{k:.3g}" for k in kps]); ax.set_yticks(kis, [f"{k:.3g}" for k in kis]); ax.minorticks_off()
ax.set_title(f"{GRID}x{GRID} grid, {RUNS} draws per pair", fontsize=9); ax.legend(fontsize=7, loc="upper left")
ax = axes[1]
ax.scatter([r.launch_peak_deg for r in robust], [r.heading_step_iae_deg_s for r in robust], color="C0", s=20, label="robust grid pairs")
for (name, r), marker in zip(named.items(), ("D", "*")):
    ax.scatter([r.launch_peak_deg], [r.heading_step_iae_deg_s], marker=marker, s=160, facecolor="none", edgecolor="k",
               lw=1.5, label=f"{name}{'' if r.robust else ' (not robust)'}")
ax.set_xlabel("worst split-friction-launch peak (deg)"); ax.set_ylabel("worst heading-step IAE (deg s)")
ax.set_title("launch rejection against turning (lower left is better)", fontsize=9); ax.legend(fontsize=7)
for a in axes:
    a.grid(alpha=0.3, which="both")
fig.tight_layout()"""),
    ("md", """## 2. The large disturbance: robust vs traditional PI

`wheel-unloaded` for both PIs on the same parameter sets: the nominal robot, `FIGURE_RUNS` draws of the
scenario's ranges, and the heavy / slow-wheel corner (`robust_pi.validation.corner`), each at the
scenario's yaw latency; the corner also at one extra sample, as in the verdict above. Per run the
verdicts are those of `robust_pi.model.metrics` (docs/formats.md §metrics)."""),
    ("code", """from types import MappingProxyType
from dataclasses import replace

from robust_pi.scenario import ParameterDraw
from robust_pi.scenario.mapping import engine_inputs, manoeuvre_spec, nominal_draw
from robust_pi.model.experiments import metrics, simulate
from robust_pi.validation.corner import HEAVY_SLOW_WHEEL

MANOEUVRE = "wheel-unloaded"
print(scenario.manoeuvre(MANOEUVRE).description)
sets = [("nominal", nominal_draw(scenario), 0), ("draws", sample(scenario, np.random.default_rng(0), FIGURE_RUNS), 0),
        ("heavy corner", HEAVY_SLOW_WHEEL.draw(scenario, 1), 0), ("heavy corner, +1 sample", HEAVY_SLOW_WHEEL.draw(scenario, 1), 1)]
labels = [label for label, d, _ in sets for _ in range(d.n)]
joined = ParameterDraw(n=len(labels), values=MappingProxyType(
    {path: np.concatenate([d.values[path] for _, d, _ in sets]) for path in sets[0][1].values}))
extra = np.concatenate([np.full(d.n, x) for _, d, x in sets])
spec = manoeuvre_spec(scenario.manoeuvre(MANOEUVRE))

runs = {}
for name, (kp, ki) in pis.items():
    inputs = engine_inputs(scenario, kp=kp, ki=ki, draw=joined)
    sensors = replace(inputs.sensors, yaw_latency_samples=np.asarray(inputs.sensors.yaw_latency_samples) + extra)
    trajectory = simulate(inputs.plant, inputs.firmware, sensors, inputs.floor, spec, seed=0, batch=inputs.batch)
    runs[name] = (trajectory, metrics(trajectory, spec))
for name, (trajectory, per_run) in runs.items():
    for label, _, _ in sets:
        rows = [m for m, l in zip(per_run, labels) if l == label]
        bad = sum(m["unstable"] or m["oscillating"] for m in rows)
        print(f"{name:20s} {label:24s} worst peak {max(m['peak_heading_deg'] for m in rows):6.2f} deg, "
              f"worst IAE {max(m['iae_deg_s'] for m in rows):6.2f} deg s, unstable or oscillating: {bad} of {len(rows)}")
assert all(not (m["unstable"] or m["oscillating"]) for m in runs["robust (tuned)"][1])"""),
    ("code", """fig, axes = plt.subplots(1, 2, figsize=(11, 3.8), sharey=True)
style = {"nominal": dict(color="k", lw=1.8), "draws": dict(color="C0", lw=0.6, alpha=0.5),
         "heavy corner": dict(color="C3", lw=1.4), "heavy corner, +1 sample": dict(color="C1", lw=1.2, ls="--")}
for ax, (name, (trajectory, _)) in zip(axes, runs.items()):
    deviation = np.degrees(trajectory.psi_true - trajectory.heading_setpoint)
    shown = set()
    for i, label in enumerate(labels):
        ax.plot(trajectory.t, deviation[i], **style[label], label=None if label in shown else label)
        shown.add(label)
    ax.set_title(f"{name} PI: {MANOEUVRE}", fontsize=10)
    ax.set_xlabel("t (s)"); ax.grid(alpha=0.3)
axes[0].set_ylabel("true heading − setpoint (deg)"); axes[0].legend(fontsize=8)
fig.tight_layout()"""),
    ("md", """The steady drifts of some draws come from their gyro bias (the scenario's range `sensors.gyro_bias`):
without a magnetometer the loop regulates the *measured* yaw, and the true heading drifts from it by the
integrated bias (docs/math.md §sensors). The cell below checks it on the robust PI's draws: the gap
between true and measured heading grows at minus the drawn bias, and the drift of the true heading
over the last second follows it."""),
    ("code", """trajectory, _ = runs["robust (tuned)"]
late = trajectory.t >= trajectory.t[-1] - 1.0
drawn = [i for i, label in enumerate(labels) if label == "draws"]
rate = lambda y: np.polyfit(trajectory.t[late], np.degrees(y[late]), 1)[0]
gap = np.array([rate(trajectory.psi_true[i] - trajectory.psi_measured[i]) for i in drawn])
drift = np.array([rate(trajectory.psi_true[i]) for i in drawn])
bias = np.degrees(sets[1][1].values["sensors.gyro_bias"])
print("minus the drawn bias (deg/s):     " + " ".join(f"{-b:+.3f}" for b in bias))
print("true - measured heading, rate:    " + " ".join(f"{g:+.3f}" for g in gap))
print("true heading, rate (last second): " + " ".join(f"{d:+.3f}" for d in drift))
print(f"correlation of the true heading's drift with minus the bias: {np.corrcoef(drift, -bias)[0, 1]:.3f}")
# the gap's rate is -bias - s_g * yaw rate + noise (docs/math.md §sensors): |s_g| <= 3 % of a yaw rate below 1 deg/s
assert np.abs(gap + bias).max() < 0.05 and np.corrcoef(drift, -bias)[0, 1] > 0.9"""),
    ("md", """The printed verdicts and the figure are one simulation of finitely many runs each; a different seed
or more draws can move the worst case (`robust-pi simulate --runs N`, `robust-pi compare`;
docs/cli.md §simulate, §compare)."""),
]

if __name__ == "__main__":
    main(CELLS, __file__)
