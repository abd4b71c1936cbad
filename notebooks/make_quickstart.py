"""Writes notebooks/quickstart.ipynb, executed: ``python notebooks/make_quickstart.py`` (notebook_build.py).

``SMOKE`` is the fast run of the default test suite; the saved notebook is the full run.
"""

from notebook_build import main

SMOKE = """RUNS = 4"""

CELLS = [
    ("md", """# Quickstart: tune, check, simulate

This notebook runs the three commands a new user runs first, in a temporary folder, and reads their
files back:

1. `robust-pi tune --out DIR` on the shipped default scenario and formulation: identify the uncertain
   heading plant on the nonlinear slip plant, tune Kp and Ki by structured D-K, certify the loop for
   every frequency, and validate the tuned and the traditional PI on the slip plant
   (docs/architecture.md §tune);
2. `robust-pi check DIR/certificate.json`: re-prove the certificate in exact rational arithmetic,
   without a solver (docs/certificates.md §check);
3. `robust-pi simulate --gains DIR/gains.json --runs N --out DIR`: a Monte Carlo over the scenario's
   parameter ranges on the nonlinear slip plant (docs/cli.md §simulate).

The first `tune` on a machine identifies the plant and caches it on disk; later runs read it back
(docs/architecture.md §tune, step 3). The cell output says which happened. Every number
below is printed by a cell; none is typed in."""),
    ("code", """%matplotlib inline
import json, os, subprocess, sys, tempfile, time
from pathlib import Path

import numpy as np
import matplotlib.pyplot as plt
from IPython.display import Image, Markdown, display

WORK = Path(tempfile.mkdtemp(prefix="robust-pi-quickstart-"))
# the kernel forces colour for its own output; the commands below print plain text as in a log
PLAIN = {k: v for k, v in os.environ.items() if k not in ("FORCE_COLOR", "CLICOLOR_FORCE", "CLICOLOR")}
PLAIN.update(TERM="dumb", NO_COLOR="1", COLUMNS="150")

def robust_pi(*args):
    \"\"\"Run `robust-pi ARGS` (this Python's robust_pi) in WORK; print what it prints; return the exit code.\"\"\"
    began = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "robust_pi.cli.main", *map(str, args)], cwd=WORK,
                          capture_output=True, text=True, env=PLAIN)
    print(f"$ robust-pi {' '.join(map(str, args))}    # exit {done.returncode}, {time.perf_counter() - began:.1f} s")
    print(done.stdout + done.stderr)
    return done.returncode"""),
    ("code", """# Monte Carlo runs of `simulate` (a fast run uses fewer)
RUNS = 20""", ["parameters"]),
    ("md", """## 1. Tune

Exit 0 means the goal was met, 1 that it was not (everything is still written), 2 bad input, 3 a
numerical failure naming the step (docs/cli.md §exit-codes)."""),
    ("code", """tune_exit = robust_pi("tune", "--out", "tune")
assert tune_exit == 0, "the default scenario's goal was not met"
print(sorted(str(p.relative_to(WORK / "tune")) for p in (WORK / "tune").rglob("*") if p.is_file()))"""),
    ("md", """### The gains

`gains.json` (`robust-pi/gains@1`, docs/formats.md §gains): Kp in 1/s, Ki in 1/s²; the firmware's
per-sample integral gain is Ki·T_c (docs/firmware.md §conventions). `mu_peak` is the design's μ upper
bound on its frequency grid, `margin` the certificate's 1/β."""),
    ("code", """from robust_pi.scenario import default_scenario_path, load_scenario

scenario = load_scenario(default_scenario_path())
gains = json.loads((WORK / "tune" / "gains.json").read_text())
Tc = gains["control_period"]
baseline = scenario.baseline
print(f"tuned        Kp = {gains['kp']:.4g} 1/s, Ki = {gains['ki']:.4g} 1/s^2 (per sample Ki*Tc = {gains['ki'] * Tc:.4g}), "
      f"grid mu {gains['mu_peak']:.4f}, certified margin {gains['margin']:.4f}")
print(f"traditional  Kp = {baseline.kp.value:.4g} 1/s, Ki = {baseline.ki.value:.4g} 1/s^2 ({baseline.rule} rule, the scenario's baseline)")
assert gains["kind"] == "fixed" and gains["certificate"] == "certificate.json"
assert Tc == scenario.firmware.control_period.value and gains["margin"] >= 1"""),
    ("md", """### The report and its plots

`report.md` opens with the verdict; its plots are shown below as `tune` wrote them."""),
    ("code", """report = (WORK / "tune" / "report.md").read_text()
display(Markdown(report.split("![", 1)[0]))        # the report up to its first plot
for png in sorted((WORK / "tune" / "plots").glob("*.png")):
    print(png.name)
    display(Image(filename=str(png), width=560))"""),
    ("md", """## 2. Check the certificate

`check` re-proves every matrix inequality of `certificate.json` exactly and exits 0 only when the
proof is valid **and** the claim meets its goal (docs/certificates.md §exit-codes). The same checker
is a library call, `robust_pi.certificate.check_certificate`."""),
    ("code", """check_exit = robust_pi("check", "tune/certificate.json", "--quiet")
from robust_pi.certificate import check_certificate

proof = check_certificate(json.loads((WORK / "tune" / "certificate.json").read_text()))
print(f"in process: valid {proof.valid}, goal met {proof.goal_met}, {len(proof.lines)} checks; claim: {proof.summary}")
assert check_exit == 0 and proof.valid and proof.goal_met and not proof.failures"""),
    ("md", """## 3. Simulate the tuned and the traditional PI

Each run draws the scenario's uncertain parameters; per manoeuvre `metrics.json` holds the worst over
the runs, and a manoeuvre is robust when no run is unstable or oscillating (docs/formats.md §metrics).
`simulate` without `--gains` runs the scenario's baseline, the traditional PI (docs/cli.md §simulate)."""),
    ("code", """sim_exit = {"tuned": robust_pi("simulate", "--gains", "tune/gains.json", "--runs", RUNS, "--out", "sim-tuned"),
            "traditional": robust_pi("simulate", "--runs", RUNS, "--out", "sim-traditional")}
metrics = {name: json.loads((WORK / f"sim-{name}" / "metrics.json").read_text())["manoeuvres"] for name in sim_exit}"""),
    ("code", """def cell(m, key, unit):
    return "diverged" if m[key] is None else f"{m[key]:.2f} {unit}"

print(f"{'worst over ' + str(RUNS) + ' runs':22s}" + "".join(f"{name + ': peak':>20s}{'IAE':>14s}{'verdict':>12s}" for name in metrics))
for manoeuvre in metrics["tuned"]:
    row = f"{manoeuvre:22s}"
    for name in metrics:
        m = metrics[name][manoeuvre]
        robust = m["unstable_runs"] == 0 and m["oscillating_runs"] == 0
        row += f"{cell(m, 'peak_heading_deg', 'deg'):>20s}{cell(m, 'iae_deg_s', 'deg s'):>14s}"
        row += f"{'robust' if robust else 'NOT robust':>12s}"
    print(row)
tuned_robust = all(m["unstable_runs"] == 0 and m["oscillating_runs"] == 0 for m in metrics["tuned"].values())
print(f"exit codes: {sim_exit}; tuned PI robust on every manoeuvre over {RUNS} runs: {tuned_robust}")
assert tuned_robust and sim_exit["tuned"] == 0
assert all(m["runs"] == RUNS for m in metrics["tuned"].values())"""),
    ("md", """The worst run of each manoeuvre is in `traces.csv` (docs/formats.md §traces-csv): the true heading
deviation of the split-friction launch and the 90° heading step for both PIs."""),
    ("code", """import csv

def trace(name, manoeuvre):
    with open(WORK / f"sim-{name}" / "traces.csv", newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["manoeuvre"] == manoeuvre]
    t = np.array([float(r["t_s"]) for r in rows])
    return t, np.array([float(r["heading_deg"]) - float(r["heading_setpoint_deg"]) for r in rows]), rows[0]["run"]

fig, axes = plt.subplots(1, 2, figsize=(10, 3.4))
for ax, manoeuvre in zip(axes, ("split-friction-launch", "heading-step")):
    for name in metrics:
        t, deviation, run = trace(name, manoeuvre)
        ax.plot(t, deviation, label=f"{name} PI (worst run, #{run})")
    ax.set_title(manoeuvre); ax.set_xlabel("t (s)"); ax.set_ylabel("heading − setpoint (deg)"); ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
fig.tight_layout()"""),
    ("md", """Next: `notebooks/mu-analysis.ipynb` explains the μ bounds and the certificate;
`notebooks/validation-monte-carlo.ipynb` compares the PIs on the slip plant in more detail.
The temporary folder is removed below."""),
    ("code", """import shutil
shutil.rmtree(WORK)"""),
]

if __name__ == "__main__":
    main(CELLS, __file__)
