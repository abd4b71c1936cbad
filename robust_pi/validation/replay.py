"""Replay a μ worst-case perturbation of the heading loop in the nonlinear slip plant.

1. Witness. For gains (Kp, Ki) the robust-stability loop M = F_l(lft, PI) (inputs w_Δ, outputs
   z_Δ, blocks diag(δ_k, δ_a I_2, Δ_c), robust_pi.tuning.loop) is swept with robust_pi.mu.mu_sweep;
   at the peak frequency ω* the verified lower bound comes with Δ*, det(I − M(e^{jω*T}) Δ*) = 0,
   σ̄(Δ*) = 1/μ_lower (robust_pi.mu.bounds). μ_lower > 1 means Δ* lies inside the identified set.
2. Real part → physical parameters (replay_linear.physical_values, replay_realise.realise). k* = k_c + s_k δ_k (parameters.py) and the wheel-loop lag from
   the discrete pole a* = a_c + s_a δ_a, τ* = −T/ln a* (discrete.py: a = e^{−T/τ}). A slip-plant
   parameter set is searched for that realises (k*, τ*): ``candidates`` seeded uniform draws of the
   lag-driving parameters (LAG_PATHS) over the scenario's ranges, all else nominal, are identified
   by the same step experiment and fit as robust_pi.uncertain.identification.identify (fit_run, 0.3 s window);
   k is then trimmed by the gyro scale error (measured rate = (1 + e) × true rate, sensors.py,
   so k ∝ 1 + e, clipped to the scenario's range). The chosen set is re-identified: the
   *achieved* (k, τ) are reported next to the targets. This is a fit of a first-order class to a
   nonlinear plant at one excitation size (experiments.py): the realisation is approximate and
   the distance is part of the result, not hidden.
3. Complex part. Δ_c* multiplies W_d(e^{jω*T}) (the multiplicative cover of delay residue,
   neglected lag and class misfit); the slip plant has no knob for it, so the firmware gets one:
   a stable real-rational Δ_c(z) = ±|δ_c*| (1 − a z)/(z − a) with Δ_c(e^{jω*T}) = δ_c* and
   ‖Δ_c‖∞ = |δ_c*| (replay_complex.py, the all-pass construction of the small-gain theorem's
   necessity part), and the stage F(z) = 1 + W_d(z) Δ_c(z)/R_a(z) on the yaw-rate correction
   (robust_pi.model.lti, FirmwareParams.heading_filter): the loop's rate-additive block
   G = k G_ref (R_a + W_d Δ_c) = G_a F (robust_pi.uncertain.plant.discrete), with R_a at the witness's
   real part; same factor, sign and place (SISO LTI: F commutes with the delay). Check: the LFT loop with
   (δ_k*, δ_a*) and this F, closed by the PI, has a pole at e^{jω*T} (``model_pole_distance``).
   WITNESS_REAL replays the real part alone (Δ_c = 0), to show what the complex part adds.
   ``scale`` t replays t Δ* (1 ≤ t ≤ μ_lower, so ‖t Δ*‖ ≤ 1: still a member of the identified set).
   t = 1 is the witness itself: a loop pole exactly on the unit circle, a marginal loop whose
   nonlinear outcome depends on the realisation's small misfit; t > 1 moves into the set along the
   witness's ray, where the linear loop is unstable (``model_radius`` > 1).
   REAL_BOX instead replays the (k, τ) of the identified box with the largest linear closed-loop
   spectral radius (Δ_c = 0, grid search): not the μ witness, but the worst plant the real
   parameters alone give; the summary says which one was replayed. Along that corner's ray a
   real Δ = t·diag(δ_k, δ_a, δ_a, 0) with a loop pole on the unit circle is found by bisection on
   the spectral radius (``real_destabiliser``) and checked by det(I − M Δ) = 0: a real witness.
4. Manoeuvre. The same manoeuvre and seed on the nominal parameter set (no F) and on the replayed
   set (with F for WITNESS), metrics from robust_pi.model.metrics (peak, settling, IAE, unstable).
   The replayed set differs from the nominal one in every LAG_PATHS value, which changes the
   disturbance and the saturation too (a heavier robot with weaker motors turns slower under the
   heading clamp), so a worse metric alone does not show a robustness failure: a ``reference``
   PI run on the same two sets (and the same F) measures what the perturbation does to any PI.
5. Linear check (replay_linear.py). The spectral radius of the exact ZOH model at the nominal fit and at the achieved
   (k, τ) of the replayed set (times F for WITNESS), closed by the PI.

How close it is (mecanum-heading-v1, seed 0, 16 identification runs, 31 + 15 candidates; measured
2026-12-15 at commit a80efb6, i.e. robust_pi.uncertain with the rate-additive Δ_c of 61c5950 and
the frequency-domain identification of cbcb6f8): Kp = 28.57, Ki = 1200 has μ ≈ 4.08 at 38.9 rad/s.
The witness's k* = 0.965, τ* = 11.3 ms are realised as k = 0.965, τ = 11.3 ms; its entries are
small (|δ| = 0.245): Δ_c(z) = 0.245 (1 − a z)/(z − a), a = 0.9328, F (order 3) is 1.001 at −5.3°
at ω*, and the LFT loop has a pole 8e-16 from e^{jω*T}. Split-friction launch:

* t = 1 (the witness): linear ρ 0.992 → 1.0002 (achieved (k, τ) times F); peak 0.41° → 0.80°,
  IAE ×1.71 against ×1.13 for the reference Kp = 10, Ki = 20 (μ < 1) on the same set and F, and a
  sustained small oscillation at the witness's mode (second-half RMS 0.019° → 0.065° at 37.3 rad/s).
  Marginal by construction: at 8234371 (before cbcb6f8's identification, μ ≈ 3.01) the same replay
  gave IAE ×14.6 against ×0.36.
* t = 2.04 (‖t Δ*‖ = 0.5, half-way to the set's boundary): ρ 1.026 (LFT loop), 1.025 as realised
  (k = 0.968 for a target 0.989: the gyro trim is limited to ±3 %; τ = 16.1 ms for 16.2 ms); the
  heading never settles in the 2 s run: peak 5.1°, IAE ×15.6, RMS 2.8° at 23 rad/s (the witness's
  mode, lowered by the slip and PWM limits at that amplitude), against ×0.35 and RMS 0.017° for the
  reference (the perturbed set is easier for a gentle PI).
* the real part alone: ρ 0.989, IAE ×1.32 against ×1.16, RMS 0.016°: no degradation of its own.
* the box worst (k = 1.038, τ = 56.8 ms, linear ρ = 1.035; the real destabiliser on its ray is
  t = 0.422 at 38.2 rad/s) is realised as k = 1.012, τ = 51.7 ms (ρ = 1.034): IAE ×17.9, peak
  0.41° → 4.0°, against ×1.9 for the reference on the same sets.

The ``unstable`` flag stays False throughout: the oscillation stays bounded below the metrics' 10°
tail floor. For Kp = 28.57, Ki = 400 (μ ≈ 1.32, before 61c5950) the real-part replay's heading-step
IAE grew ×1.18, as the reference's (×1.15): the heading step (a clamped 90° turn) is a poor probe
of loop damping.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from typing import TYPE_CHECKING

import numpy as np

from robust_pi.errors import BadInputError, NumericalFailure
from robust_pi.validation.replay_linear import (RealWitness, linear_radius, physical_values, real_box_worst,
                                            real_destabiliser)
from robust_pi.validation.replay_realise import ParameterRealisation, realise, with_values
from robust_pi.formulation.loader import IdentificationSpec
from robust_pi.uncertain.plant.discrete import discretise

if TYPE_CHECKING:
    from robust_pi.model.lti import LtiStage
    from robust_pi.validation.replay_complex import AllPassInterpolant


class ReplayTarget(str, Enum):
    """What is replayed: the full μ witness (real part + Δ_c through the heading filter F), its real
    part alone, or the real-parameter worst plant of the box (Δ_c = 0)."""

    WITNESS = "witness"
    WITNESS_REAL = "witness-real"
    REAL_BOX = "real-box"


@dataclass(frozen=True, kw_only=True)
class Witness:
    """Δ* = diag(δ_k, δ_a, δ_a, δ_c) at ω* (rad/s) with det(I − M Δ*) = 0; k*, τ* its real part."""

    kp: float
    ki: float
    frequency: float
    mu_upper: float
    mu_lower: float
    perturbation: np.ndarray
    delta_k: float
    delta_pole: float
    delta_c: complex
    k: float
    tau: float
    weight_gain: complex          # W_d δ_c / R_a at e^{jω*T}: the plant's factor is 1 + this (replay_complex.py)


@dataclass(frozen=True, kw_only=True)
class ManoeuvreMetrics:
    peak_heading_deg: float
    settling_time_s: float
    iae_deg_s: float
    unstable: bool
    tail_rms_deg: float           # heading error over the second half of the run (replay_complex.tail_oscillation)
    tail_frequency: float         # its dominant frequency, rad/s


@dataclass(frozen=True, kw_only=True)
class ReplayResult:
    witness: Witness
    real_witness: "RealWitness | None"   # REAL_BOX only: a real destabilising Δ on the box-worst ray
    realisation: ParameterRealisation
    manoeuvre: str
    nominal: ManoeuvreMetrics
    worst: ManoeuvreMetrics
    linear_radius_nominal: float  # spectral radius of the linear loop (no Δ_c) at the nominal fit
    linear_radius_replayed: float  # ... at the achieved (k, τ) of the replayed set, times F if replayed
    complex_replayed: bool
    interpolant: "AllPassInterpolant | None"   # WITNESS: Δ_c(z), Δ_c(e^{jω*T}) = δ_c*, ‖Δ_c‖∞ = |δ_c*|
    heading_filter: "LtiStage | None"          # WITNESS: F = 1 + W_d Δ_c / R_a, run in the firmware
    model_pole_distance: float | None          # WITNESS: min |p − e^{jω*T}| of the LFT loop at (δ_k*, δ_a*) and F
    model_radius: float | None                 # WITNESS: spectral radius of that loop (1 at scale 1)
    scale: float                               # t: t Δ* replayed (1: the witness itself)
    target: ReplayTarget
    reference_gains: tuple[float, float] | None   # a control PI run on the same two parameter sets
    reference_nominal: ManoeuvreMetrics | None
    reference_worst: ManoeuvreMetrics | None
    summary: str

    @property
    def iae_ratio(self) -> float:
        """IAE on the replayed set / IAE on the nominal set, for the PI under test."""
        return self.worst.iae_deg_s / self.nominal.iae_deg_s

    @property
    def reference_iae_ratio(self) -> float | None:
        """The same ratio for the reference PI: how much of the change the parameter set alone causes."""
        if self.reference_nominal is None:
            return None
        return self.reference_worst.iae_deg_s / self.reference_nominal.iae_deg_s


def worst_case(plant, period: float, kp: float, ki: float, omega: np.ndarray | None = None) -> Witness:
    """Step 1 and the (k*, τ*) of step 2 for U's UncertainHeadingPlant at control period ``period``."""
    from robust_pi.mu import StateSpace, SweepOptions, mu_sweep
    from robust_pi.tuning.genplant import lower_lft, pi_controller
    from robust_pi.tuning.loop import adapt_uncertain_plant

    loop = adapt_uncertain_plant(plant, period)
    M = lower_lft(loop.lft, pi_controller(kp, ki, period), n_meas=1, n_ctrl=1)
    system = StateSpace(a=np.asarray(M.A, float), b=np.asarray(M.B, float), c=np.asarray(M.C, float),
                        d=np.asarray(M.D, float), dt=period)
    grid = omega if omega is not None else np.logspace(-1, math.log10(0.999 * math.pi / period), 80)
    peak = mu_sweep(system, loop.blocks, grid, SweepOptions(coverage=False)).peak
    if peak.perturbation is None:
        raise NumericalFailure("worst-case replay", "the mu sweep returned no verified perturbation at its peak",
                               "the loop may be nominally unstable; check the gains")
    if not peak.lower > 1.0:
        raise BadInputError(f"no destabilising perturbation inside the identified set for Kp = {kp}, Ki = {ki}: "
                            f"mu in [{peak.lower:.4g}, {peak.upper:.4g}] at {peak.frequency:.4g} rad/s", key="gains")
    d = np.diag(peak.perturbation)
    k, tau = physical_values(plant, period, float(d[0].real), float(d[1].real))
    disc = discretise(plant, period)
    a, c = disc.curve(float(d[1].real))
    z = np.exp(1j * peak.frequency * period)
    w = disc.weight.response(np.array([peak.frequency]))[0] * (z - a) / ((1.0 - c) * z + (c - a))
    return Witness(kp=kp, ki=ki, frequency=float(peak.frequency), mu_upper=float(peak.upper),
                   mu_lower=float(peak.lower), perturbation=peak.perturbation, delta_k=float(d[0].real),
                   delta_pole=float(d[1].real), delta_c=complex(d[3]), k=k, tau=tau, weight_gain=complex(w * d[3]))


def simulate_metrics(scenario, values: dict, kp: float, ki: float, manoeuvre: str, *, seed: int,
                     heading_filter=None) -> ManoeuvreMetrics:
    """One closed-loop run of ``manoeuvre`` on the parameter set ``values`` (robust_pi.model.metrics),
    with the firmware's yaw-rate correction through ``heading_filter`` F(z) when given (model.lti)."""
    import dataclasses

    from robust_pi.model.experiments import metrics, simulate
    from robust_pi.scenario.mapping import engine_inputs, manoeuvre_spec
    from robust_pi.validation.replay_complex import tail_oscillation

    inputs = engine_inputs(scenario, kp=kp, ki=ki, draw=with_values(scenario, 1, {p: [v] for p, v in values.items()}))
    firmware = dataclasses.replace(inputs.firmware, heading_filter=heading_filter)
    spec = manoeuvre_spec(scenario.manoeuvre(manoeuvre))
    trajectory = simulate(inputs.plant, firmware, inputs.sensors, inputs.floor, spec, seed=seed, batch=1)
    m = metrics(trajectory, spec)[0]
    rms, frequency = tail_oscillation(trajectory.t, np.degrees(trajectory.psi_true[0] - trajectory.heading_setpoint),
                                      float(firmware.t_c), 0.5 * spec.duration)
    return ManoeuvreMetrics(peak_heading_deg=m["peak_heading_deg"], settling_time_s=m["settling_time_s"],
                            iae_deg_s=m["iae_deg_s"], unstable=bool(m["unstable"]), tail_rms_deg=rms,
                            tail_frequency=frequency)


def replay_worst_case(scenario, kp: float, ki: float, *, manoeuvre: str = "heading-step", seed: int = 0,
                      target: ReplayTarget = ReplayTarget.WITNESS, reference: tuple[float, float] | None = None,
                      identification_runs: int = IdentificationSpec.runs, corners: bool = IdentificationSpec.corners,
                      candidates: int = 31, scale: float = 1.0) -> ReplayResult:
    """Steps 1-5 of the module docstring on the scenario's identified uncertain plant.

    ``target``: WITNESS replays the full μ witness, (k*, τ*) as slip-plant parameters and Δ_c* as the
    firmware stage F = 1 + W_d Δ_c / R_a (replay_complex.py); WITNESS_REAL its real part alone; REAL_BOX
    the (k, τ) of the identified box that maximises the linear spectral radius with Δ_c = 0
    (``real_box_worst``), the strongest case the real parameters alone can give. ``reference``:
    gains of a control PI simulated on the same two parameter sets (and the same F), so that what
    the perturbation does to any PI can be told apart from what the loss of robustness does to
    this one. ``scale`` t (WITNESS, WITNESS_REAL): replay t Δ* instead of Δ*, 1 ≤ t ≤ μ_lower so that
    ‖t Δ*‖ = t/μ_lower ≤ 1 stays inside the identified set; t = 1 is the witness itself (a loop pole
    exactly on the unit circle), t = μ_lower the member of the set on the boundary along its ray.
    """
    from robust_pi.uncertain import identified_plant

    target = ReplayTarget(target)
    period = float(scenario.firmware.control_period.value)
    plant = identified_plant(scenario, runs=identification_runs, seed=seed, corners=corners)
    witness = worst_case(plant, period, kp, ki)
    if not 1.0 <= scale <= witness.mu_lower * (1.0 + 1e-12):
        raise BadInputError(f"scale must lie in [1, mu_lower = {witness.mu_lower:.6g}] (t Delta* inside the "
                            f"identified set), got {scale}", key="scale")
    scaled = _scaled(plant, period, witness, scale)
    real_witness = None
    if target is ReplayTarget.REAL_BOX:
        dk, da, _ = real_box_worst(plant, period, kp, ki)
        k, tau = physical_values(plant, period, dk, da)
        real_witness = real_destabiliser(plant, period, kp, ki, dk, da)
    else:
        k, tau = scaled.k, scaled.tau
    interpolant, filt, distance, radius = (_complex_part(plant, period, scaled) if target is ReplayTarget.WITNESS
                                           else (None, None, None, None))
    real = realise(scenario, k, tau, seed=seed, candidates=candidates)
    nominal_values = {p: float(q.nominal) for p, q in scenario.parameters().items()}
    n = round(0.5 * (plant.delay_lo + plant.delay_hi) / period)

    def run(values, gains, f=None):
        return simulate_metrics(scenario, values, *gains, manoeuvre, seed=seed, heading_filter=f)

    result = dict(witness=witness, real_witness=real_witness, realisation=real, manoeuvre=manoeuvre, target=target,
                  nominal=run(nominal_values, (kp, ki)), worst=run(real.values, (kp, ki), filt),
                  linear_radius_nominal=linear_radius(plant.k.nominal, plant.tau.nominal, n, period, kp, ki),
                  linear_radius_replayed=linear_radius(real.achieved_k, real.achieved_tau, n, period, kp, ki, filt),
                  complex_replayed=filt is not None, interpolant=interpolant, heading_filter=filt,
                  model_pole_distance=distance, model_radius=radius, scale=float(scale), reference_gains=reference,
                  reference_nominal=None if reference is None else run(nominal_values, reference),
                  reference_worst=None if reference is None else run(real.values, reference, filt))
    return ReplayResult(summary=_summary(result), **result)


def _scaled(plant, period: float, w: Witness, t: float) -> Witness:
    """The witness with its perturbation scaled by t (real part, physical values and Δ_c)."""
    import dataclasses

    k, tau = physical_values(plant, period, t * w.delta_k, t * w.delta_pole)
    return dataclasses.replace(w, perturbation=t * w.perturbation, delta_k=t * w.delta_k,
                               delta_pole=t * w.delta_pole, delta_c=t * w.delta_c, k=k, tau=tau,
                               weight_gain=t * w.weight_gain)


def _complex_part(plant, period: float, witness: Witness):
    """(Δ_c interpolant, F = 1 + W_d Δ_c / R_a, pole distance, spectral radius): the LFT loop with the
    witness's real part and the dynamic Δ_c, closed by the PI; unscaled it must have a pole at e^{jω*T}."""
    from robust_pi.tuning.loop import adapt_uncertain_plant, close_upper
    from robust_pi.validation.replay_complex import (all_pass_interpolant, perturbed_loop_poles, unit_circle_distance,
                                                 witness_filter)

    interpolant = all_pass_interpolant(witness.delta_c, witness.frequency, period)
    disc = discretise(plant, period)
    filt = witness_filter(disc.weight, interpolant, disc.curve(witness.delta_pole))
    loop = adapt_uncertain_plant(plant, period)
    real = close_upper(loop.lft, np.diag([witness.delta_k, witness.delta_pole, witness.delta_pole, 0.0]))
    poles = perturbed_loop_poles(real, filt, witness.kp, witness.ki, period)
    return (interpolant, filt, unit_circle_distance(poles, witness.frequency, period),
            float(np.max(np.abs(poles))))


def _summary(r: dict) -> str:
    w, p, a, b = r["witness"], r["realisation"], r["nominal"], r["worst"]
    factor = 1.0 + w.weight_gain
    lines = [
        f"PI Kp = {w.kp:g} 1/s, Ki = {w.ki:g} 1/s^2: robust-stability mu peak in [{w.mu_lower:.4g}, {w.mu_upper:.4g}] "
        f"at {w.frequency:.4g} rad/s" + (" (> 1: not robust on the identified set)." if w.mu_lower > 1 else "."),
        f"Witness (det(I - M Delta) = 0, |Delta| = {1 / w.mu_lower:.3g}): delta_k = {w.delta_k:+.3f} -> k = {w.k:.4f}; "
        f"delta_pole = {w.delta_pole:+.3f} -> tau = {1e3 * w.tau:.2f} ms; complex block: factor 1 + W_d delta_c / R_a = "
        f"{abs(factor):.3f} at {math.degrees(np.angle(factor)):+.1f} deg.",
        {ReplayTarget.WITNESS: "Replayed: the full witness, (k*, tau*) as slip-plant parameters and Delta_c through "
                               "the firmware's heading filter F = 1 + W_d Delta_c / R_a" + _scale_words(r),
         ReplayTarget.WITNESS_REAL: "Replayed: the witness's real part (k*, tau*) only (Delta_c = 0): weaker than the "
                                    "witness" + _scale_words(r),
         ReplayTarget.REAL_BOX: "Replayed: NOT the witness but the real-parameter worst plant of the identified box "
                                "(largest linear spectral radius with Delta_c = 0); the witness above only certifies "
                                "the failure." + _real_line(r)}[r["target"]],
        f"Realisation: slip-plant set with k = {p.achieved_k:.4f} (target {p.target_k:.4f}), tau = "
        f"{1e3 * p.achieved_tau:.2f} ms (target {1e3 * p.target_tau:.2f} ms), fitted delay {1e3 * p.achieved_delay:.2f} ms, "
        f"fit residual {p.residual:.3f}; changed from nominal: {', '.join(p.changed)}.",
    ]
    if r["complex_replayed"]:
        i = r["interpolant"]
        form = "constant" if i.pole is None else f"{i.gain:+.4f} (1 - a z)/(z - a), a = {i.pole:.6f}"
        lines.append(f"Complex block replayed: Delta_c(z) = {form}, |Delta_c|_inf = {i.hinf_norm:.4f}; F = 1 + W_d "
                     f"Delta_c / R_a of order {r['heading_filter'].order} on the yaw-rate correction. Linear model check: "
                     f"the LFT loop with the replayed real part and this F has spectral radius {r['model_radius']:.6f} "
                     f"and a pole at distance {r['model_pole_distance']:.1e} from e^(j w* T).")
    else:
        lines.append("Complex block NOT replayed (Delta_c = 0).")
    lines += [
        f"Linear loop spectral radius: nominal {r['linear_radius_nominal']:.4f}, replayed "
        f"{r['linear_radius_replayed']:.4f}" + (" (achieved (k, tau), times F)." if r["complex_replayed"] else "."),
        f"{r['manoeuvre']} (same seed): nominal peak {a.peak_heading_deg:.2f} deg, settling {a.settling_time_s:.3f} s, "
        f"IAE {a.iae_deg_s:.3f} deg s, unstable {a.unstable}; replayed worst case peak {b.peak_heading_deg:.2f} deg, "
        f"settling {b.settling_time_s:.3f} s, IAE {b.iae_deg_s:.3f} deg s, unstable {b.unstable}.",
        f"Second half of the run: heading error RMS {a.tail_rms_deg:.3f} deg (nominal) vs {b.tail_rms_deg:.3f} deg "
        f"(replayed), dominant frequency of the replayed one {b.tail_frequency:.3g} rad/s (witness {w.frequency:.4g}).",
    ]
    if r["reference_gains"] is not None:
        c, d = r["reference_nominal"], r["reference_worst"]
        lines.append(f"Reference PI Kp = {r['reference_gains'][0]:g}, Ki = {r['reference_gains'][1]:g} on the same two "
                     f"sets{' (and F)' if r['complex_replayed'] else ''}: IAE {c.iae_deg_s:.3f} -> {d.iae_deg_s:.3f} "
                     f"deg s (x{d.iae_deg_s / c.iae_deg_s:.2f}); PI under test x{b.iae_deg_s / a.iae_deg_s:.2f}. The "
                     f"reference's ratio is what the perturbation alone does.")
    return "\n".join(lines)


def _scale_words(r: dict) -> str:
    t = r["scale"]
    if t == 1.0:
        return "."
    return (f", scaled by t = {t:.4g} along its ray (|t Delta*| = {t / r['witness'].mu_lower:.3g} <= 1: inside the "
            f"identified set).")


def _real_line(r: dict) -> str:
    v = r["real_witness"]
    if v is None:
        return " No real destabilising perturbation on its ray (the box worst is linearly stable)."
    return (f" A real Delta = {v.scale:.3f} x (delta_k = {v.delta_k:+.2f}, delta_pole = {v.delta_pole:+.2f}), Delta_c = 0, "
            f"puts a loop pole on the unit circle at {v.frequency:.4g} rad/s (|det(I - M Delta)| = {v.det_residual:.1e}).")
