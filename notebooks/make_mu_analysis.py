"""Writes notebooks/mu-analysis.ipynb, executed: ``python notebooks/make_mu_analysis.py`` (notebook_build.py).

``SMOKE`` is the fast run of the default test suite; the saved notebook is the full run.
"""

from notebook_build import main

SMOKE = """SWEEP_POINTS = 30"""

CELLS = [
    ("md", """# μ analysis of the heading loop, explained

The heading loop is robustly stable for an uncertainty set Δ (structured, σ̄(Δ) < 1) when the
structured singular value of the loop seen by Δ stays below 1 at every frequency:
μ_Δ(M) = 1 / min{σ̄(Δ) : Δ structured, det(I − MΔ) = 0}, and for stable M the loop is stable for every
structured Δ with σ̄(Δ) < 1/β if and only if sup_ω μ(M(e^{jωT})) ≤ β (docs/math.md §mu-definition).
μ itself is not computed; it is bracketed:

* an **upper bound** comes with D-G scalings that prove it (docs/math.md §mixed-dg);
* a **lower bound** comes with a perturbation Δ* that attains it: det(I − MΔ*) = 0 with
  σ̄(Δ*) = 1/lower (docs/math.md §lower-bound);
* "**every frequency**" is a separate proof: between grid points nothing follows from the grid, so
  intervals of frequency are proven, first in floating point (frozen scalings, docs/math.md
  §frozen-scaling), then exactly by the certificate (docs/math.md §gkyp, §exact-check).

All of it below is computed on the shipped default scenario's identified plant, for the traditional
(SIMC) PI and for the PI `robust-pi tune` designs."""),
    ("code", """%matplotlib inline
import numpy as np
import matplotlib.pyplot as plt
import control

from robust_pi.scenario import default_scenario_path, load_scenario
from robust_pi.formulation import default_formulation_path, load_formulation
from robust_pi.io.digest import sha256_file
from robust_pi.tuning.pipeline import build_problem, design_problem, closed_loop_matrices
from robust_pi.tuning.genplant import lower_lft, pi_controller
from robust_pi.report.tune import CACHE_WORDS
from robust_pi.mu import StateSpace, SweepOptions, mu_sweep, mixed_bounds_batch, certified_upper, lmi_matrix"""),
    ("code", """# grid points of each frequency sweep before its adaptive refinement (a fast run uses fewer)
SWEEP_POINTS = 60""", ["parameters"]),
    ("md", """## The loop and its uncertainty blocks

`build_problem` is steps 2–5 of `robust-pi tune` (docs/architecture.md §tune): the uncertain heading
plant identified on the slip plant (from the disk cache when there is one), discretised at the control period as the MCU runs
it (docs/math.md §zoh-discretisation), as an LFT with named Δ channels. Each real parameter
p ∈ [lo, hi] is p = centre + half-width·δ with |δ| ≤ 1 (docs/math.md §lft-parameters)."""),
    ("code", """scenario_path = default_scenario_path()
scenario = load_scenario(scenario_path)
problem = build_problem(scenario, load_formulation(default_formulation_path()), seed=0,
                        scenario_sha256=sha256_file(scenario_path))
loop, Tc = problem.loop, problem.loop.period
nyquist = np.pi / Tc
print(f"identified plant: {CACHE_WORDS[problem.plant_cache]}")
print(f"T_c = {Tc} s, Nyquist frequency pi/T_c = {nyquist:.1f} rad/s")
print(loop.description["model"])
ranges = {p["name"]: p["range"] for p in loop.description["parameters"]}
for name, blk in zip(loop.names, loop.blk):
    kind = "real, repeated %d times" % -blk[0] if blk[0] < 0 else f"complex {blk[0]}x{max(blk[1], 1)}"
    print(f"  block {name:11s} {str(list(blk)):9s} {kind}" + (f", range {np.round(ranges[name], 4).tolist()}" if name in ranges else ""))

problem, design, _ = design_problem(problem, seed=0)          # the tuner's structured D-K
gains = {"traditional PI": problem.baseline, "tuned PI": (design.kp, design.ki)}
for name, (kp, ki) in gains.items():
    print(f"{name:15s} Kp = {kp:.4g} 1/s, Ki = {ki:.4g} 1/s^2")"""),
    ("md", """## 1. Bounds over frequency

The robust-stability loop M(z) maps the Δ channels' outputs to their inputs with the PI closed
(`lower_lft`); `mu_sweep` bounds μ(M(e^{jωT})) on a grid refined around the peak."""),
    ("code", """def rs_loop(kp, ki):
    M = lower_lft(loop.lft, pi_controller(kp, ki, Tc), n_meas=1, n_ctrl=1)
    return StateSpace(a=np.asarray(M.A, float), b=np.asarray(M.B, float), c=np.asarray(M.C, float),
                      d=np.asarray(M.D, float), dt=Tc)

systems = {name: rs_loop(*g) for name, g in gains.items()}
sweeps = {name: mu_sweep(s, loop.blocks, options=SweepOptions(points=SWEEP_POINTS)) for name, s in systems.items()}
for name, s in sweeps.items():
    verdict = ("robustly stable" if s.peak_upper is not None and s.peak_upper < 1 else
               "NOT robustly stable" if s.peak_lower > 1 else "undecided")
    print(f"{name:15s} nominally stable {s.nominally_stable}; peak mu in [{s.peak_lower:.4f}, {s.peak_upper:.4f}] "
          f"near {s.peak.frequency:.2f} rad/s ({len(s.points)} frequencies) -> {verdict}")
    assert np.all(s.lower <= s.upper * (1 + 1e-9)) and s.peak_lower <= s.peak_upper
trad, tuned = sweeps["traditional PI"], sweeps["tuned PI"]
assert trad.peak_lower > 1 and tuned.peak_upper < 1   # the verdicts the text below explains

fig, ax = plt.subplots(figsize=(8, 3.6))
for (name, s), colour in zip(sweeps.items(), ("C3", "C0")):
    f = s.frequencies > 0
    ax.semilogx(s.frequencies[f], s.upper[f], color=colour, label=f"{name}: upper bound")
    ax.semilogx(s.frequencies[f], s.lower[f], "--", color=colour, label=f"{name}: lower bound")
ax.axhline(1.0, color="k", lw=0.8)
ax.set_xlabel("ω (rad/s)"); ax.set_ylabel("μ of the robust-stability loop"); ax.grid(alpha=0.3); ax.legend(fontsize=8)
fig.tight_layout()"""),
    ("md", """The traditional PI's lower bound is above 1 (asserted above): some member of the identified set
destabilises it (section 3 builds it). The tuned PI's upper bound stays below 1 at every frequency
(section 4 says in what sense "every"). The sweep spends its effort where it decides the answer: near
the peak both bounds are refined and meet; elsewhere they are the cheap ones and can lie far apart
(`robust_pi.mu.sweep`), which does not matter for the verdict as long as the upper bound stays below
the peak's.

## 2. The upper bound and its D-G scalings

With D ≻ 0 commuting with the structure and G Hermitian on the real blocks,
M*D_L M + j(GM − M*G*) − β²D_R ⪯ 0 proves μ(M) ≤ β; for real parameters this is tighter than
treating them as complex (docs/math.md §mixed-dg). The scalings are the proof: `certified_upper`
recomputes β from D and G alone, whoever produced them (docs/math.md §certified-upper)."""),
    ("code", """peak = trad.peak
w = peak.frequency
A, B, C, D = (systems["traditional PI"].a, systems["traditional PI"].b, systems["traditional PI"].c,
              systems["traditional PI"].d)
z = np.exp(1j * w * Tc)
M = C @ np.linalg.solve(z * np.eye(A.shape[0]) - A, B) + D
sc = peak.scalings
np.set_printoptions(precision=4, suppress=True, linewidth=130)
print(f"traditional PI at its peak, {w:.3f} rad/s: upper {peak.upper:.5f} by {peak.upper_method}, lower {peak.lower:.5f}")
print("D_L (block diagonal: k; the repeated pole's full Hermitian 2x2; unmodelled) =\\n", sc.d_left)
print("G (non-zero on the real blocks only) =\\n", sc.g)
beta = certified_upper(M, sc)
top = np.linalg.eigvalsh(lmi_matrix(M, sc, beta * (1 + 1e-9)))
print(f"beta re-certified from D, G: {beta:.6f}; largest eigenvalue of the LMI at 1.000000001*beta: {top.max():.2e}")
print(f"complex-D bound (real parameters treated as complex): {peak.complex_bound.upper:.5f}")
assert abs(beta - peak.upper) <= 1e-6 * peak.upper and top.max() <= 0
assert peak.complex_bound.upper >= peak.upper * (1 - 1e-9)
assert np.allclose(sc.g[-1, :], 0) and np.allclose(sc.g[:, -1], 0)     # no G on the complex block"""),
    ("md", """How the bound and its scalings change with frequency: the complex-D bound against the mixed D-G
bound, and the G entry of the real gain parameter k. The sweep re-uses a D-G solution at every grid
point it still certifies well enough (`robust_pi.mu.sweep`), so the scalings come out piecewise
constant: one D, G serves a band of frequencies, but not all of them. One constant D, G for all
frequencies at once is conservative (docs/math.md §kyp); the certificate uses piecewise-constant
scalings (section 4)."""),
    ("code", """pts = [p for p in trad.points if p.frequency > 0]
f = np.array([p.frequency for p in pts])
fig, axes = plt.subplots(1, 2, figsize=(10, 3.4))
axes[0].semilogx(f, [p.complex_bound.upper for p in pts], color="C1", label="complex-D upper bound")
axes[0].semilogx(f, [p.upper for p in pts], color="C3", label="mixed D-G upper bound")
axes[0].semilogx(f, [p.lower for p in pts], "--", color="C3", label="lower bound")
axes[0].set_ylabel("μ, traditional PI"); axes[0].legend(fontsize=8)
g_k = [p.scalings.g[0, 0].real / p.scalings.d_left[0, 0].real for p in pts]
axes[1].semilogx(f, g_k, ".", color="C2")
axes[1].set_ylabel("G / D of the real block k")
for ax in axes:
    ax.set_xlabel("ω (rad/s)"); ax.grid(alpha=0.3)
fig.tight_layout()"""),
    ("md", """## 3. The worst-case perturbation

The lower bound at the peak comes with Δ* = diag(δ_k, δ_a, δ_a, δ_c): real δ_k and δ_a (the repeated
pole), complex δ_c (unmodelled dynamics), with det(I − M(e^{jω*T})Δ*) = 0. For the traditional PI
σ̄(Δ*) = 1/lower < 1, so Δ* lies inside the identified set. To show that it destabilises the loop,
Δ* is made a system: the real entries stay constants (parameters), and δ_c becomes the stable
all-pass Δ_c(z) = ±|δ_c|(1 − az)/(z − a) with Δ_c(e^{jω*T}) = δ_c and ‖Δ_c‖∞ = |δ_c|
(`robust_pi.validation.replay_complex`). Closed with it, the loop has det(I − MΔ) = 0 at e^{jω*T}, a
pole on the unit circle there: the cell checks it. Along the ray tΔ*, no t < lower/upper can destabilise (σ̄(tΔ*) < 1/upper); the cell
computes the loop's spectral radius up to t = lower, the edge of the set on this ray."""),
    ("code", """from robust_pi.validation.replay_complex import all_pass_interpolant

witness = peak.perturbation
sv = np.linalg.svd(witness, compute_uv=False)[0]
residual = np.linalg.svd(np.eye(M.shape[0]) - M @ witness, compute_uv=False)[-1]
d_k, d_a, _, d_c = np.diag(witness)
print(f"Delta* = diag({d_k.real:.4f}, {d_a.real:.4f}, {d_a.real:.4f}, {d_c:.4f}); sigma_max = {sv:.6f} = 1/lower = "
      f"{1 / peak.lower:.6f}; sigma_min(I - M Delta*) = {residual:.1e}")
assert abs(sv * peak.lower - 1) < 1e-9 and residual < 1e-9 and sv < 1

def parameter(name, delta):                      # p = centre + half-width * delta
    lo, hi = ranges[name]
    return 0.5 * (lo + hi) + 0.5 * (hi - lo) * delta

k_star, a_star = parameter("k", d_k.real), parameter("pole", d_a.real)
print(f"its real part: k* = {k_star:.4f}, wheel-loop pole a* = {a_star:.4f} (tau* = -T/ln a* = {-Tc / np.log(a_star) * 1e3:.2f} ms), "
      f"both inside their ranges: {ranges['k'][0] <= k_star <= ranges['k'][1] and ranges['pole'][0] <= a_star <= ranges['pole'][1]}")

allpass = all_pass_interpolant(complex(d_c), w, Tc)
grid = np.linspace(0, nyquist, 400)
print(f"Delta_c(z) = {allpass.gain:.4f} (1 - {allpass.pole:.4f} z)/(z - {allpass.pole:.4f}): value at w* "
      f"{allpass.response(np.array([w]))[0]:.4f} (target {complex(d_c):.4f}), max |Delta_c| on the circle "
      f"{np.abs(allpass.response(grid)).max():.4f} = |delta_c| {abs(d_c):.4f}; its pole is inside the unit circle")
assert abs(allpass.pole) < 1 and abs(allpass.response(np.array([w]))[0] - d_c) < 1e-9
assert np.abs(allpass.response(grid)).max() <= abs(d_c) * (1 + 1e-9)

def delta_system(t):
    \"\"\"t Delta* as a discrete system: constants on the real channels, the all-pass on the complex one.\"\"\"
    a, g = allpass.pole, t * allpass.gain
    n = witness.shape[0]
    b, c = np.zeros((1, n)), np.zeros((n, 1))
    b[0, -1], c[-1, 0] = 1.0, g * (1 - a * a)
    return control.ss([[a]], b, c, np.diag([t * d_k.real, t * d_a.real, t * d_a.real, -g * a]), Tc)

M_ss = control.ss(A, B, C, D, Tc)
def closed_poles(t):
    return np.linalg.eigvals(np.asarray(control.feedback(M_ss, delta_system(t), sign=+1).A, float))

scales = np.linspace(0.0, peak.lower, 41)
radius = [np.abs(closed_poles(t)).max() for t in scales]
at_witness = closed_poles(1.0)
distance = np.min(np.abs(at_witness - z))
print(f"t = 1: closest loop pole to e^(j w* T) at distance {distance:.1e}; spectral radius at t = lower = {peak.lower:.4f}: "
      f"{radius[-1]:.4f}")
safe = scales < peak.lower / peak.upper        # t/lower < 1/upper: no destabilising perturbation that small
assert distance < 1e-8 and radius[-1] > 1 and max(np.array(radius)[safe]) < 1"""),
    ("code", """fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
axes[0].plot(scales, radius, color="C3")
axes[0].axhline(1, color="k", lw=0.8); axes[0].axvline(1, color="C3", ls=":", label="t = 1: the witness")
axes[0].axvline(peak.lower, color="grey", ls="--", label="t = lower: edge of the set on this ray")
axes[0].set_xlabel("t (loop closed with t·Δ*)"); axes[0].set_ylabel("spectral radius of the loop"); axes[0].legend(fontsize=8)
r = 0.06                                          # half-width of the window around e^(jw*T)
theta = np.linspace(w * Tc - 2 * r, w * Tc + 2 * r, 200)
axes[1].plot(np.cos(theta), np.sin(theta), "k", lw=0.8, label="unit circle")
for t, marker in ((1.0, "x"), (peak.lower, "^")):
    p = closed_poles(t)
    near = p[np.abs(p - z) < 2 * r]
    axes[1].plot(near.real, near.imag, marker, ms=9, mfc="none", mew=1.5, label=f"loop poles, t = {t:.3g}")
axes[1].plot([z.real], [z.imag], "k.", label="e^(jω*T)")
axes[1].set_xlim(z.real - r, z.real + r); axes[1].set_ylim(z.imag - r, z.imag + r); axes[1].set_aspect("equal")
axes[1].set_title("loop poles near e^(jω*T)", fontsize=10); axes[1].legend(fontsize=7, loc="lower left")
for ax in axes:
    ax.grid(alpha=0.3)
fig.tight_layout()"""),
    ("md", """For the tuned PI the same construction gives a Δ* of σ̄ = 1/lower > 1: the smallest destabilising
perturbation found lies outside the set, and the upper bound shows that none smaller than 1/upper
exists (at every frequency in the floating-point sense of section 4). `robust_pi.validation.replay`
replays a μ worst-case perturbation in the nonlinear slip plant (docs/architecture.md §other-verbs)."""),
    ("code", """tp = tuned.peak
print(f"tuned PI: peak near {tp.frequency:.2f} rad/s, mu in [{tp.lower:.4f}, {tp.upper:.4f}]: no destabilising Delta with "
      f"sigma_max < 1/upper = {1 / tuned.peak_upper:.4f}; the witness has sigma_max = {np.linalg.svd(tp.perturbation, compute_uv=False)[0]:.4f}")
assert np.linalg.svd(tp.perturbation, compute_uv=False)[0] > 1"""),
    ("md", """## 4. What "every frequency" means

Three statements of increasing strength, here for the claim `robust-pi tune` certifies: robust
performance of the tuned PI (the Δ blocks plus the full 1×2 performance block, docs/math.md
§robust-performance).

1. **A grid**: bounds at the grid points only. Between them the grid says nothing, and a coarse
   grid can miss the peak; with purely real uncertainty μ can even jump at a frequency no grid hits
   (docs/math.md §real-mu-discontinuity).
2. **Frozen scalings** (`mu_sweep`): on each interval between grid points, the scalings of its ends
   are shown to keep μ below a level on the whole interval by one Hamiltonian eigenvalue test, and
   grid points are added where they do not; the intervals tile [0, π/T_c]. Fast, in floating point
   (docs/math.md §frozen-scaling).
3. **The certificate**: piecewise-constant D-G multipliers, one generalised-KYP inequality per
   frequency interval (docs/math.md §gkyp), rounded to rationals and re-proven in exact arithmetic
   (docs/math.md §exact-check). This is what `tune` writes as certificate.json and `check` re-proves."""),
    ("code", """from robust_pi.certificate import check_certificate, certificate_to_json
from robust_pi.tuning.certify_gains import certify_gains

Ar, Br, Cr, Dr = closed_loop_matrices(problem, design.kp, design.ki, performance=True)
rp = StateSpace(a=Ar, b=Br, c=Cr, d=Dr, dt=Tc)
rp_structure = problem.gp.blocks(True)
rp_sweep = mu_sweep(rp, rp_structure, options=SweepOptions(points=SWEEP_POINTS))

coarse = np.geomspace(0.5, nyquist, 8)
def rp_response(omega):
    zz = np.exp(1j * omega * Tc)
    return Cr @ np.linalg.solve(zz * np.eye(Ar.shape[0]) - Ar, Br) + Dr
coarse_bounds = [upper for upper, _ in mixed_bounds_batch(np.array([rp_response(x) for x in coarse]), rp_structure)]
print(f"1. an 8-point grid: largest upper bound {max(coarse_bounds):.4f} (at the grid points only), "
      f"{max(coarse_bounds) / rp_sweep.peak_lower:.3f} x the verified lower bound of the peak found by the sweep")

ivs = sorted(rp_sweep.intervals, key=lambda i: i.low)
tiled = ivs[0].low == 0 and all(a.high == b.low for a, b in zip(ivs, ivs[1:])) and abs(ivs[-1].high - nyquist) < 1e-9 * nyquist
print(f"2. frozen scalings: {len(ivs)} intervals tiling [0, {nyquist:.1f}] rad/s: {tiled}, all proven: "
      f"{rp_sweep.covers_every_frequency}; mu <= {rp_sweep.peak_upper:.4f} on all of them (grid peak {rp_sweep.peak.upper:.4f} "
      f"near {rp_sweep.peak.frequency:.2f} rad/s, lower {rp_sweep.peak_lower:.4f})")
assert tiled and rp_sweep.covers_every_frequency

outcome = certify_gains(problem, design.kp, design.ki, mu_grid=design.value, source={})
document = certificate_to_json(outcome.certificate)
proof = check_certificate(document)
pieces = [p["interval"] for p in document["proof"]["pieces"]]
print(f"3. certificate: beta = {outcome.beta:.4f} with {len(pieces)} GKYP pieces {[round(a, 2) for a, _ in pieces]} ... "
      f"{pieces[-1][1] or 'pi/T_c'}; claim.covers = {document['claim']['covers']!r}")
print(f"   exact check: valid {proof.valid}, {len(proof.lines)} checks, {proof.summary}")
assert proof.valid and document["claim"]["covers"] == "all-frequencies" and outcome.beta < 1
assert pieces[0][0] == 0 and all(a[1] == b[0] for a, b in zip(pieces, pieces[1:]))"""),
    ("code", """fig, ax = plt.subplots(figsize=(8.5, 3.8))
f = rp_sweep.frequencies > 0
ax.semilogx(rp_sweep.frequencies[f], rp_sweep.upper[f], ".", ms=4, color="C0", label="1. upper bound at grid points")
ax.semilogx(coarse, coarse_bounds, "s", mfc="none", color="C7",
            label="1. an 8-point grid")
for i, iv in enumerate(ivs):
    if iv.high > 0:
        ax.plot([max(iv.low, 1e-3), iv.high], [iv.level] * 2, color="C2", lw=2, label="2. frozen-scaling levels" if i == 0 else None)
for i, (lo, hi) in enumerate(pieces):
    ax.plot([max(lo, 1e-3), hi or nyquist], [outcome.beta] * 2, color="C3", lw=1.2,
            label="3. certificate β per GKYP piece" if i == 0 else None)
    ax.axvline(max(lo, 1e-3), color="C3", lw=0.4, ls=":")
ax.set_xlim(1e-3, nyquist); ax.set_xlabel("ω (rad/s)"); ax.set_ylabel("μ, robust performance, tuned PI")
ax.grid(alpha=0.3); ax.legend(fontsize=8, loc="lower left")
fig.tight_layout()"""),
    ("md", """Only the third statement is an exact proof about every frequency in [0, π/T_c]; `robust-pi check` re-proves it
from the file alone (docs/certificates.md §claim). The real parameters are taken constant and the
complex blocks stable LTI; saturations and the traction limit are outside the set (docs/certificates.md
§not-covered)."""),
]

if __name__ == "__main__":
    main(CELLS, __file__)
