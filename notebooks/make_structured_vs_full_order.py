"""Writes notebooks/structured-vs-full-order.ipynb, executed: ``python notebooks/make_structured_vs_full_order.py``.

The full run (the study's D-K from D = I, three COMPleib plants live) takes minutes; ``SMOKE`` is the
fast run the default test suite executes (notebook_build.py).
"""

from notebook_build import main

SMOKE = """DK_ITERATIONS, DK_PATIENCE, DK_FROM_PI, DK_REDUCE, DK_GRID_STRIDE = 1, 1, True, False, 3
COMPLEIB_LIVE = ("HF2D11",)"""

CELLS = [
    ("md", """# Structured PI vs full-order synthesis

The study designs its robust heading controller by **full-order μ-synthesis**: classical D-K
iteration, alternating an H∞ synthesis of a controller as large as the scaled plant (K step) with
fitted D scalings (D step) (docs/math.md §full-order-dk). robust-pi instead tunes the two gains of
the firmware's PI directly (structured μ-synthesis, docs/math.md §musyn), because the PI is what the
MCU runs and what gets certified. Two questions, answered by computation:

1. On the heading loop, how much robust-performance μ does restricting the controller to a PI cost
   against the full-order D-K controller?
2. Is the structured H∞ solver behind it (`robust_pi.synthesis.hinfstruct`, docs/math.md §hinfstruct)
   as good as published fixed-structure results? On COMPleib plants (static output feedback), against
   the published HIFOO and MATLAB `hinfstruct` values and the full-order lower bound stored in
   `benchmarks/data/compleib.json` (its provenance: `benchmarks/data/compleib.PROVENANCE.md`)."""),
    ("code", """%matplotlib inline
import dataclasses, json, time
from pathlib import Path

import numpy as np
import matplotlib.pyplot as plt
import control

from robust_pi.scenario import default_scenario_path, load_scenario
from robust_pi.formulation import default_formulation_path, load_formulation
from robust_pi.io.digest import sha256_file
from robust_pi.tuning.pipeline import build_problem, design_problem, closed_loop_matrices
from robust_pi.tuning.genplant import lower_lft, pi_controller
from robust_pi.tuning.freqdata import design_grid
from robust_pi.fullorder.iteration import DkOptions, full_order_controller
from robust_pi.mu import mixed_bounds_batch

REPO = next(p for p in (Path.cwd(), *Path.cwd().parents) if (p / "benchmarks" / "data" / "compleib.json").is_file())"""),
    ("code", """# D-K iterations (the study's method starts from D = I; DK_REDUCE: try a balanced truncation of the result;
# DK_GRID_STRIDE: D-K on every n-th design frequency), a denser re-check grid, the COMPleib plants run live
DK_ITERATIONS, DK_PATIENCE, DK_FROM_PI, DK_REDUCE, DK_GRID_STRIDE = 8, 2, False, True, 1
DENSE_POINTS = 60
COMPLEIB_LIVE = ("AC15", "HE4", "HF2D11")""", ["parameters"]),
    ("md", """## 1. The heading loop: the tuned PI and the full-order D-K controller

Both designs solve the same problem: the default scenario's identified plant at the control period
with the default formulation's weights, robust performance over the same design grid. The D-K
controller maps the heading error e to the PI's `value`, like the PI (docs/firmware.md §conventions)."""),
    ("code", """scenario_path = default_scenario_path()
problem = build_problem(load_scenario(scenario_path), load_formulation(default_formulation_path()), seed=0,
                        scenario_sha256=sha256_file(scenario_path))
began = time.process_time()
problem, pi, _ = design_problem(problem, seed=0)
pi_seconds = time.process_time() - began
gp, T = problem.gp, problem.gp.period
print(f"generalised plant: {gp.system.nstates} states, blocks {gp.blk_robust_performance}, design grid {problem.omega.size} points")
print(f"structured PI: Kp = {pi.kp:.4g} 1/s, Ki = {pi.ki:.4g} 1/s^2, grid mu {pi.value:.4f} ({pi_seconds:.1f} s CPU)")

began = time.process_time()
options = DkOptions(iterations=DK_ITERATIONS, patience=DK_PATIENCE, progress=True, reduce=DK_REDUCE,
                    initial_pi=(pi.kp, pi.ki) if DK_FROM_PI else None)
dk_problem = dataclasses.replace(problem, omega=problem.omega[::DK_GRID_STRIDE])
dk, Ak, Bk, Ck, Dk = full_order_controller(dk_problem, options=options)
dk_seconds = time.process_time() - began
print(f"full-order D-K ({'first D step on the PI loop' if DK_FROM_PI else 'from D = I'}, {dk_problem.omega.size} frequencies): "
      f"{dk.iterations} iterations, "
      f"verified mu per iteration {[round(h, 4) for h in dk.history]}, {dk.status.value}")
print(f"  kept controller: order {dk.order} (best iterate order {dk.full_order}; balanced truncation {dk.reduced}), "
      f"grid mu {dk.mu_peak:.4f} ({dk_seconds:.1f} s CPU)")
print(f"  ratio mu(PI) / mu(full order), each on its design grid: {pi.value / dk.mu_peak:.3f}")
assert np.isfinite(dk.mu_peak) and pi.value <= 1.10 * dk.mu_peak"""),
    ("md", """Each design's μ above comes from its own verification on the design grid. Both closed loops are
re-evaluated here with the same mixed D-G upper bound (real blocks real) on the design grid and on a
denser grid, so that neither profits from the grid it was designed on."""),
    ("code", """K_full = control.ss(Ak, Bk, -Ck, -Dk, T)                       # u = -value, as pi_controller
loops = {"structured PI": lower_lft(gp.system, pi_controller(pi.kp, pi.ki, T), n_meas=1, n_ctrl=1),
         f"full-order D-K (order {dk.order})": lower_lft(gp.system, K_full, n_meas=1, n_ctrl=1)}
for name, M in loops.items():
    radius = np.abs(np.linalg.eigvals(np.asarray(M.A, float))).max()
    print(f"{name:28s} closed loop: largest pole modulus {radius:.6f} (< 1: stable)")
    assert radius < 1

def response(M, omega):
    \"\"\"M(e^(jwT)) for each w: C (zI - A)^-1 B + D.\"\"\"
    A, B, C, D = (np.asarray(x, float) for x in (M.A, M.B, M.C, M.D))
    return np.array([C @ np.linalg.solve(np.exp(1j * w * T) * np.eye(A.shape[0]) - A, B) + D for w in omega])

def mu_upper(M, omega):
    return np.array([u for u, _ in mixed_bounds_batch(response(M, omega), gp.blocks(True))])

f = problem.formulation.frequency
grids = {"design grid": problem.omega, f"dense {DENSE_POINTS}-point grid": design_grid(f.lo, f.hi, DENSE_POINTS, T)}
upper = {(name, g): mu_upper(M, omega) for name, M in loops.items() for g, omega in grids.items()}
for g in grids:
    peaks = {name: upper[(name, g)].max() for name in loops}
    (a, pa), (b, pb) = peaks.items()
    print(f"{g:22s} {a}: {pa:.4f}   {b}: {pb:.4f}   ratio PI / full order {pa / pb:.3f}")

fig, axes = plt.subplots(1, 2, figsize=(11, 3.6))
omega = grids[f"dense {DENSE_POINTS}-point grid"]
for name, colour in zip(loops, ("C0", "C3")):
    axes[0].semilogx(omega, upper[(name, f"dense {DENSE_POINTS}-point grid")], color=colour, label=name)
    axes[0].semilogx(problem.omega, upper[(name, "design grid")], "o", ms=3, color=colour)
axes[0].axhline(1, color="k", lw=0.8)
axes[0].set_xlabel("ω (rad/s)"); axes[0].set_ylabel("μ upper bound (robust performance)")
axes[0].set_title("lines: dense grid, dots: design grid", fontsize=9); axes[0].legend(fontsize=8)
w = np.geomspace(f.lo, 0.999 * np.pi / T, 400)
controllers = {"structured PI": pi_controller(pi.kp, pi.ki, T), f"full-order D-K (order {dk.order})": K_full}
for (name, K), colour in zip(controllers.items(), ("C0", "C3")):
    axes[1].loglog(w, np.abs(response(K, w)[:, 0, 0]), color=colour, label=name)
axes[1].set_xlabel("ω (rad/s)"); axes[1].set_ylabel("|K(e^(jωT))|: error -> correction"); axes[1].legend(fontsize=8)
for ax in axes:
    ax.grid(alpha=0.3, which="both")
fig.tight_layout()"""),
    ("md", """What this does and does not say: the D-K iteration alternates its two steps from one start and keeps
the best controller it met, with complex D scalings and no G (`robust_pi.fullorder.iteration`), so its
μ is that of the controller it found, not a lower bound on what full-order control can achieve; and
both controllers are compared on grids here. Only the PI gets the every-frequency certificate
(`notebooks/mu-analysis.ipynb`, section 4; docs/certificates.md §claim).

## 2. The same question on a small H∞ problem: PI vs the full-order optimum

For a mixed-sensitivity problem the full-order H∞ optimum is a lower bound on what any fixed-structure
controller reaches (docs/math.md §hinfstruct). `robust_pi.synthesis.heading` poses it for the heading
plant k/(s(τs + 1)) with a Padé delay. python-control's full-order synthesis rejects the plant's
integrator (docs/math.md §full-order-dk), so it is shifted to −10⁻³ there, which changes the problem
slightly: the ratio below is approximate. The PI is tuned on the true plant."""),
    ("code", """import warnings
from robust_pi.synthesis import PI, hinfstruct
from robust_pi.synthesis.heading import HeadingProblem

heading = HeadingProblem()
pi_h = hinfstruct([heading.partitioned()], PI(nu=1, ny=1), seed=0, restarts=3)
with warnings.catch_warnings():
    warnings.simplefilter("ignore", FutureWarning)
    _, _, info = control.mixsyn(control.ss(heading.plant_tf(1e-3)), heading.weight_w1(),
                                control.ss(control.tf([heading.w_u], [1])))
print(f"T_zw = [W1 S; W2 K S]: PI gamma {pi_h.gamma:.4f} (Kp = {np.squeeze(pi_h.gains['Kp']):.4g}, "
      f"Ki = {np.squeeze(pi_h.gains['Ki']):.3g}), "
      f"full-order gamma {info[0]:.4f}, ratio {pi_h.gamma / info[0]:.3f}; PI loop stable {pi_h.stable}")
assert pi_h.stable"""),
    ("md", """## 3. COMPleib: hinfstruct against published fixed-structure values

COMPleib (Leibfritz 2005) plants with static output feedback u = K y. For three plants the data file
holds published static values (HIFOO and MATLAB `hinfstruct`); for many, a full-order lower bound
(min of a projected-LMI value and a verified hinfsyn norm; the LMI value is about 0.3 % uncertain)
and a multistart reference of the project's own (`sof_ours`, not published). All as stated in the file
and its PROVENANCE. The plants below are solved now, with the benchmark's settings (3 restarts, seed 0);
γ is the verified closed-loop H∞ norm, re-checked here by python-control on a loop rebuilt in numpy."""),
    ("code", """from robust_pi.synthesis import HinfstructOptions, StaticGain
from robust_pi.synthesis.compleib import compleib_plant, full_order_lower_bound, static_reference
from robust_pi.synthesis.verify import closed_loop_numpy

data = json.loads((REPO / "benchmarks" / "data" / "compleib.json").read_text())
live = {}
for name in COMPLEIB_LIVE:
    entry = data[name]
    plant = compleib_plant(entry)
    block = StaticGain(nu=plant.nu, ny=plant.ny)
    began = time.process_time()
    r = hinfstruct([plant], block, seed=0, restarts=3, options=HinfstructOptions(time_limit=20))
    seconds = time.process_time() - began
    check = float(control.norm(control.ss(*closed_loop_numpy(plant, *block.numeric(r.theta))), "inf"))
    published = {p["method"]: p["gamma"] for p in entry.get("sof_published", [])}
    bound = full_order_lower_bound(entry)
    live[name] = dict(gamma=r.gamma, published=published, bound=bound, seconds=seconds)
    print(f"{name} (nx = {entry['nx']}, {plant.nu} inputs, {plant.ny} outputs): gamma {r.gamma:.6g} "
          f"(python-control {check:.6g}), stable {r.stable}, {seconds:.1f} s CPU")
    for method, value in published.items():
        print(f"    published {method:28s} {value:.6g}   ratio {r.gamma / value:.4f}")
    print(f"    full-order lower bound {bound if bound is None else f'{bound:.6g}'}; best stored reference {static_reference(entry):.6g}")
    assert r.stable and abs(check - r.gamma) <= 1e-6 * r.gamma
    assert r.gamma <= 1.01 * min(published.values())
    assert bound is None or r.gamma >= bound * (1 - 3e-3)"""),
    ("md", """### All 77 plants: the recorded benchmark run

`benchmarks/bench_hinfstruct.py` runs every plant of the file and writes `benchmarks/results/hinfstruct.json`.
The figures below are computed from that recorded file, not re-run here; the live plants above are
compared with their recorded rows."""),
    ("code", """recorded = json.loads((REPO / "benchmarks" / "results" / "hinfstruct.json").read_text())
rows = {r["plant"]: r for r in recorded["compleib"]}
print(f"recorded run of {recorded['date']}, settings {recorded['args']}")
for name, r in live.items():
    print(f"  {name}: live gamma {r['gamma']:.6g}, recorded {rows[name]['gamma']:.6g} (relative difference "
          f"{abs(r['gamma'] / rows[name]['gamma'] - 1):.1e})")

stable = [r for r in rows.values() if r.get("stable")]
with_ref = [r for r in rows.values() if r.get("reference") is not None]
within = [r for r in with_ref if r.get("ratio_reference", np.inf) <= 1.01]
misreported = [r["plant"] for r in stable if abs(r["control_norm"] - r["gamma"]) > 1e-6 * r["gamma"]]
print(f"{len(rows)} plants, {len(stable)} stabilised; {len(within)} of {len(with_ref)} with a reference within 1 % of it "
      f"({sum(r['ratio_reference'] < 0.999 for r in with_ref if 'ratio_reference' in r)} below it); "
      f"gamma disagreeing with python-control: {misreported or 'none'}")
print("not stabilised:", [r["plant"] for r in rows.values() if not r.get("stable")])
below = [(r["plant"], r["gamma"], r["lower_bound"]) for r in stable if r.get("lower_bound") and r["gamma"] < r["lower_bound"] * (1 - 3e-3)]
print("stored full-order 'lower bounds' that a verified static gamma beats (so they are not lower bounds):",
      ", ".join(f"{p} (gamma {g:.3g} < {b:.3g})" for p, g, b in below) or "none")
assert not misreported

fig, axes = plt.subplots(1, 2, figsize=(11, 3.6))
ref = sorted((r for r in with_ref if r.get("ratio_reference", 0) >= 0.5), key=lambda r: r["ratio_reference"])
print("off the left chart (gamma / reference < 0.5):",
      ", ".join(f"{r['plant']} (gamma {r['gamma']:.3g}, reference {r['reference']:.3g})" for r in with_ref
                if r.get("ratio_reference", 1) < 0.5) or "none")
axes[0].bar(range(len(ref)), [r["ratio_reference"] for r in ref], color=["C3" if r["ratio_reference"] > 1.01 else "C0" for r in ref])
axes[0].set_xticks(range(len(ref)), [r["plant"] for r in ref], rotation=90, fontsize=6)
axes[0].axhline(1.01, color="k", lw=0.8, ls="--"); axes[0].set_ylim(0.5, 1.3)
axes[0].set_ylabel("γ / best reference"); axes[0].set_title("plants with a reference (dashed: +1 %)", fontsize=9)
lb = sorted((r for r in stable if r.get("ratio_lower_bound")), key=lambda r: r["ratio_lower_bound"])
axes[1].semilogy(range(len(lb)), [r["ratio_lower_bound"] for r in lb], "o", ms=3)
beaten = [i for i, r in enumerate(lb) if r["ratio_lower_bound"] < 1 - 3e-3]
axes[1].semilogy(beaten, [lb[i]["ratio_lower_bound"] for i in beaten], "o", ms=5, color="C3", label="stored bound beaten")
axes[1].legend(fontsize=8)
axes[1].axhline(1, color="k", lw=0.8)
axes[1].set_xticks(range(len(lb)), [r["plant"] for r in lb], rotation=90, fontsize=5)
axes[1].set_ylabel("γ (static) / full-order lower bound"); axes[1].set_title("what a static gain costs against full order", fontsize=9)
fig.tight_layout()"""),
    ("md", """A static gain cannot go below a true full-order bound, so each red point (printed above) is a stored
value that is not a lower bound for its plant: the verified static loop, re-checked by python-control,
has a smaller norm. For the other plants, how far above 1 the ratio stays is the price of the static
structure, which is what section 1 measures for the heading PI."""),
]

if __name__ == "__main__":
    main(CELLS, __file__)
