"""report.md and fit.png of ``robust-pi identify`` (plain functions of the identification)."""

from __future__ import annotations

import io

import numpy as np

from robust_pi.uncertain.identification.heading_model import class_misfit
from robust_pi.uncertain.identification.log_fit import model_rate

MAX_PLOTTED_RUNS = 4


def fitted_rate(run, fit, Tc: float) -> tuple[np.ndarray, np.ndarray]:
    """(measured, model) yaw rate of one run, rad/s; the model's constant is the run's best bias."""
    measured = np.diff(run.yaw) / Tc
    g = fit.k * model_rate(run.u, Tc, fit.tau, fit.delay)
    return measured, g + (measured.mean() - g.mean())


def fit_png(log, ident) -> bytes:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = log.runs[:MAX_PLOTTED_RUNS]
    fig, axes = plt.subplots(2, len(runs), figsize=(4.5 * len(runs) + 1.5, 5.5), squeeze=False, sharex="col")
    f = ident.joint.fit
    for j, run in enumerate(runs):
        measured, model = fitted_rate(run, f, log.period)
        t = run.t[:-1] - run.t[0]
        axes[0, j].plot(run.t - run.t[0], run.u, color="tab:gray", lw=1)
        axes[0, j].axhline(ident.limits.clamp, color="tab:red", ls=":", lw=1, label="heading clamp")
        axes[0, j].axhline(-ident.limits.clamp, color="tab:red", ls=":", lw=1)
        axes[0, j].set_title(run.label, fontsize=9)
        axes[1, j].plot(t, measured, color="tab:blue", lw=1, label="measured")
        axes[1, j].plot(t, model, color="tab:orange", lw=1, ls="--", label="model")
        axes[1, j].set_xlabel("time in run [s]")
    axes[0, 0].set_ylabel("correction u [rad/s]")
    axes[1, 0].set_ylabel("yaw rate [rad/s]")
    axes[0, 0].legend(fontsize=8, loc="upper right")
    axes[1, 0].legend(fontsize=8, loc="upper right")
    fig.suptitle(f"k = {f.k:.3f}, tau = {f.tau * 1e3:.1f} ms, delay = {f.delay * 1e3:.1f} ms, "
                 f"residual {f.residual:.3f}", fontsize=10)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, metadata={"Software": None})
    plt.close(fig)
    return buf.getvalue()


def _row(name, r, scale, unit) -> str:
    return f"| {name} | {r.nominal * scale:.4g} | [{r.lo * scale:.4g}, {r.hi * scale:.4g}] | {unit} |"


def linear_words(ident) -> str:
    lim = ident.limits
    return "\n".join([
        f"- heading clamp (`firmware.heading_limit`): |u| < {lim.clamp:.3g} rad/s;",
        f"- PWM kick of the wheel-speed PI: correction steps |Delta u| < {lim.pwm_step:.3g} rad/s "
        "(pwm_limit r / (speed_kp (a + b)));",
        f"- torque / traction: yaw acceleration <= {lim.alpha_max:.3g} rad/s^2 for the scenario's nominal robot "
        f"({lim.alpha_heavy:.3g} rad/s^2 at its heavy / slow-wheel corner), i.e. steps |Delta u| < tau alpha_max / k "
        f"= {lim.torque_step:.3g} rad/s at the fitted k, tau ({lim.torque_step * lim.alpha_heavy / lim.alpha_max:.3g} "
        "rad/s if the robot is at the heavy corner)."])


def verdict(ident) -> str:
    out = [a for a in ident.amplitudes if a.beyond]
    lim = ident.limits
    if not out:
        return (f"Every run stays inside the linear regime (peak |u| {max(a.peak for a in ident.amplitudes):.3g} "
                f"rad/s < {lim.clamp:.3g}, largest step {max(a.step for a in ident.amplitudes):.3g} rad/s < "
                f"{lim.step:.3g}): the fit is the small-signal model.")
    parts = "; ".join(f"{a.label}: {', '.join(a.beyond)}" + (f" ({a.clamp_hits} samples at the clamp)"
                                                             if a.clamp_hits else "") for a in out)
    return ("**Warning: the log leaves the linear regime** -- " + parts + ". The response there depends on the "
            "amplitude, and the fitted model is an average over it, not the small-signal plant. Record a log with "
            f"|u| below {lim.clamp:.3g} rad/s and correction steps below {lim.step:.3g} rad/s (docs/identify.md).")


def report_markdown(log, ident, scenario) -> str:
    m, f = ident.model, ident.joint.fit
    try:
        weight = (f"`tune --plant` will use the class misfit c = {class_misfit(m, 'plant.json'):g} (the smallest "
                  f"candidate at or above the residual {m.residual:.3g}) and no extra neglected lag for W_m.")
    except Exception as exc:  # noqa: BLE001 - the reason is reported, tune refuses the model the same way
        weight = f"`tune --plant` will refuse this model: {exc}"
    lines = [f"# Heading model identified from `{log.path}`", "",
             f"Log sha256 `{log.sha256}`, layout {log.layout}, {len(log.runs)} run(s), sampled at "
             f"{log.period * 1e3:g} ms (scenario {scenario.name}).", "",
             "Model: P(s) = k e^(-s delay) / (s (tau s + 1)) from the yaw-rate correction u (rad/s) to the measured "
             "yaw (rad).", "",
             "| parameter | nominal | range | unit |", "|---|---|---|---|",
             _row("k", m.k, 1.0, "1"), _row("tau", m.tau, 1e3, "ms"), _row("delay", m.delay, 1e3, "ms"), "",
             f"Nominal: one fit over every run (relative RMS yaw-rate residual {f.residual:.3g}); range: each run's fit "
             f"+- 2 standard errors; residual (plant.json): the largest run's own, {m.residual:.3g}.", "",
             "## Runs", "",
             "| run | k | tau [ms] | delay [ms] | residual | peak abs u [rad/s] | 95 % abs u [rad/s] | largest step "
             "[rad/s] | peak yaw accel. [rad/s^2] | beyond |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for run_fit, a in zip(ident.runs, ident.amplitudes):
        r = run_fit.fit
        lines.append(f"| {a.label} | {r.k:.4g} | {r.tau * 1e3:.4g} | {r.delay * 1e3:.4g} | {run_fit.run_residuals[0]:.3g} "
                     f"| {a.peak:.3g} | {a.p95:.3g} | {a.step:.3g} | {a.acceleration:.3g} | {', '.join(a.beyond) or '-'} |")
    lines += ["", f"Amplitude of the correction over the log: peak |u| {max(a.peak for a in ident.amplitudes):.3g} rad/s, "
              f"95th percentile {max(a.p95 for a in ident.amplitudes):.3g} rad/s, largest step "
              f"{max(a.step for a in ident.amplitudes):.3g} rad/s.",
              "", "## Linear regime", "", verdict(ident), "",
              "Limits derived from the scenario (robust_pi.uncertain.identification.linear_regime):", linear_words(ident), "",
              "## Against the scenario's slip plant", "", slip_plant_words(scenario, f), "",
              "## Using it", "", weight, "", "![fit](fit.png)", ""]
    return "\n".join(lines)


def slip_plant_words(scenario, fit) -> str:
    """The log's fit beside the scenario's nominal model and the lag of its own slip plant: the
    63 % rise time of the simulated yaw-rate step (robust_pi.validation.baseline_check), which is
    where the scenario's nominal tau comes from."""
    from robust_pi.validation.baseline_check import CRUISE_VX, U_STEP, identify_lag

    model, sim = scenario.baseline.model, identify_lag(scenario)
    return (f"Scenario {scenario.name}: nominal model k = {model.k:.4g}, tau = {model.tau * 1e3:.4g} ms; its slip plant "
            f"(a {U_STEP:g} rad/s step on u while cruising at {CRUISE_VX:g} m/s, nominal parameters, no sensor noise) "
            f"has gain {sim.gain:.4g} and 63 % rise time {sim.t63 * 1e3:.4g} ms. The log's fit: k = {fit.k:.4g}, "
            f"tau = {fit.tau * 1e3:.4g} ms. A fit far from the slip plant's lag says the scenario does not describe "
            "this robot (its mass, friction or wheel drives).")
