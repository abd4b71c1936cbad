"""Writes notebooks/heading-study.ipynb, executed: ``python notebooks/make_heading_study.py`` (notebook_build.py).

Keeping the cells in a script keeps the notebook reviewable as code; tests/notebooks executes it.
"""

from notebook_build import main

CELLS = [
    ("md", """# Heading-loop study: the traditional PI on the slip plant and under the identified uncertainty

This study runs on the shipped default scenario. It

1. simulates the split-friction launch on the nonlinear wheel-slip plant with the heading loop off and
   with the scenario's traditional (SIMC) PI;
2. identifies the uncertain heading plant k·e^(−sT)/(s(τs+1)) on the same nonlinear plant, with its
   multiplicative cover W_m;
3. bounds the robust-stability μ of the discrete loop the MCU runs (T_c, ZOH, incremental PI) for the
   traditional PI and a detuned PI. The sweep's coverage between grid points is a frozen-scaling
   Hamiltonian test in floating point; the exact-arithmetic every-frequency proof is what
   `robust-pi tune` / `certify` write as certificate.json and `robust-pi check` re-proves.

Every number below is computed here; nothing is typed in."""),
    ("code", """%matplotlib inline
import numpy as np
import control
import matplotlib.pyplot as plt

from robust_pi.scenario import default_scenario_path, load_scenario
from robust_pi.model.kinematics import inverse_jacobian
from robust_pi.validation.runner import run_validation
from robust_pi.uncertain import identified_plant
from robust_pi.mu import BlockStructure, StateSpace, SweepOptions, mu_sweep
from robust_pi.uncertain.plant.discrete import discretise

scenario = load_scenario(default_scenario_path())
Tc = float(scenario.firmware.control_period.value)
kp0, ki0 = scenario.baseline.kp.value, scenario.baseline.ki.value
robot = scenario.robot
print(f"{scenario.name}: T_c = {Tc*1e3:.1f} ms, traditional PI Kp = {kp0} 1/s, Ki = {ki0} 1/s^2")
print(f"mass {robot.mass.nominal} kg in [{robot.mass.lo}, {robot.mass.hi}]")"""),
    ("code", """# identification runs on the slip plant; frequency-sweep grid points (a fast run uses fewer)
IDENTIFICATION_RUNS, SWEEP_POINTS = 16, 100""", ["parameters"]),
    ("md", "## Kinematics: J from the roller geometry (rank 3, J⁺J = I)"),
    ("code", """J = inverse_jacobian(robot.wheel_radius.nominal, robot.half_track.nominal, robot.half_wheelbase.nominal)
print(np.round(J * robot.wheel_radius.nominal, 4))
print("rank", np.linalg.matrix_rank(J), " |J+J - I| =", np.abs(np.linalg.pinv(J) @ J - np.eye(3)).max())"""),
    ("md", "## Split-friction launch on the nonlinear plant: heading loop off vs traditional PI"),
    ("code", """runs = {label: run_validation(scenario, kp=kp0, ki=ki0, manoeuvres=("split-friction-launch",), runs=1, seed=0,
                             heading_enabled=enabled)
        for label, enabled in (("loop off", False), ("traditional PI", True))}
fig, ax = plt.subplots(figsize=(6, 3))
for label, run in runs.items():
    m = run.manoeuvres[0]
    ax.plot(m.trajectory.t, np.degrees(m.trajectory.psi_true[0]), label=label)
    print(f"{label:15s} peak {m.per_run[0]['peak_heading_deg']:.2f} deg, final {m.per_run[0]['final_heading_deg']:.2f} deg")
ax.set_xlabel("t (s)"); ax.set_ylabel("true heading (deg)"); ax.legend(); fig.tight_layout()
peak_off = runs["loop off"].manoeuvres[0].per_run[0]["peak_heading_deg"]
peak_pi = runs["traditional PI"].manoeuvres[0].per_run[0]["peak_heading_deg"]
assert peak_pi < peak_off"""),
    ("md", "## The uncertain heading plant identified on the slip plant"),
    ("code", """plant = identified_plant(scenario, runs=IDENTIFICATION_RUNS, seed=0, corners=False)
print(f"k in [{plant.k.lo:.3f}, {plant.k.hi:.3f}], tau in [{plant.tau.lo*1e3:.1f}, {plant.tau.hi*1e3:.1f}] ms, "
      f"delay in [{plant.delay_lo*1e3:.2f}, {plant.delay_hi*1e3:.2f}] ms")
print("W_m(s) =", control.tf(plant.W_m))
print("cover of W_m:", plant.cover.status, "-", plant.cover.method)
dplant = discretise(plant, Tc)
G = dplant.lft()                       # inputs [w_delta; u], outputs [z_delta; y]
structure = BlockStructure.from_blk([list(b) for b in dplant.blocks])
print("discrete LFT blocks (mussv BLK):", structure.to_blk())"""),
    ("md", """## Robust stability μ of the loop the MCU runs

The firmware computes e = Yaw − PreYaw, value += Kp·Δe + Ki·T_c·e, and applies the yaw-rate correction −value,
so the controller seen by the plant is K(z) = −(Kp + Ki·T_c/(1 − z⁻¹)). The loop is robustly stable for the
identified set when the peak μ is below 1."""),
    ("code", """from robust_pi.tuning.genplant import pi_controller   # u = -(Kp + Ki*T_c/(1 - z^-1)) e, the firmware's PI

def delta_loop(kp, ki):
    M = G.lft(pi_controller(kp, ki, Tc), nu=1, ny=1)
    return StateSpace(a=M.A, b=M.B, c=M.C, d=M.D, dt=Tc)

sweeps = {}
for label, (kp, ki) in {"traditional PI": (kp0, ki0), "detuned PI (10, 25)": (10.0, 25.0)}.items():
    loop = delta_loop(kp, ki)
    sweeps[label] = sweep = mu_sweep(loop, structure, options=SweepOptions(points=SWEEP_POINTS))
    verdict = "robustly stable" if sweep.peak.upper < 1 else ("NOT robustly stable" if sweep.peak.lower >= 1 else "undecided")
    print(f"{label:22s} nominally stable {loop.stable()}, peak mu in [{sweep.peak.lower:.3f}, {sweep.peak.upper:.3f}] "
          f"at {sweep.peak.frequency:.1f} rad/s -> {verdict}; coverage: {sweep.coverage_json()['kind']}")
fig, ax = plt.subplots(figsize=(6, 3))
for label, sweep in sweeps.items():
    ax.semilogx(sweep.frequencies[1:], sweep.upper[1:], label=f"{label} (upper)")
ax.axhline(1.0, color="k", lw=0.8); ax.set_xlabel("omega (rad/s)"); ax.set_ylabel("mu upper bound"); ax.legend()
fig.tight_layout()
for sweep in sweeps.values():
    assert sweep.peak.lower <= sweep.peak.upper * (1 + 1e-9)"""),
    ("md", """A worst-case perturbation comes with each lower bound (``sweep.peak``); `robust-pi tune` replaces the
traditional gains with ones that minimise the robust-performance μ and certifies them at every frequency."""),
]

if __name__ == "__main__":
    main(CELLS, __file__)
