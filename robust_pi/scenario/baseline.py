"""The traditional PI every scenario carries: SIMC tuning on the nominal heading model.

Nominal heading model (docs/math.md §heading-plant; the sign convention of docs/firmware.md §conventions, so k > 0 from
yaw-rate correction u to measured yaw y):

    P(s) = k e^{-s theta} / (s (tau s + 1)).

SIMC rules (S. Skogestad, "Simple analytic rules for model reduction and PID controller tuning",
J. Process Control 13 (2003) 291-309):

* model reduction by the *half rule*: the lag tau is the largest neglected time constant of an
  integrating model; half of it goes to the effective delay and half to the retained time
  constant, which for an integrator is infinite (so that half is immaterial). The firmware
  samples at period T and holds its output, which adds on average T/2 of delay (sample-and-hold
  approximated by e^{-sT/2}); we add that too. This T/2 term is our choice for the sampled
  loop, on top of the rule as stated for continuous control:

      theta_eff = theta + tau/2 + T/2;

* PI for the integrating process k e^{-s theta_eff}/s, with the "tight control" choice
  tau_c = theta_eff:

      Kc = 1 / (k (tau_c + theta_eff)),  tau_I = 4 (tau_c + theta_eff),  Ki = Kc / tau_I.

Kp = Kc in 1/s and Ki in 1/s^2 (units of docs/firmware.md §conventions; the firmware's per-sample gain is Ki*T).
"""

from __future__ import annotations

from dataclasses import dataclass

from robust_pi.io.fields import Where, keys, string, table
from robust_pi.scenario.fields import Limits, Setting, setting

RULE = "SIMC"


@dataclass(frozen=True, kw_only=True)
class HeadingModel:
    """Nominal P(s) = k e^{-s theta}/(s (tau s + 1)); k dimensionless, tau and theta in s."""

    k: float
    tau: float
    theta: float


@dataclass(frozen=True, kw_only=True)
class SimcPI:
    """The SIMC result with its intermediate values (for provenance)."""

    kp: float
    ki: float
    theta_eff: float
    tau_c: float
    tau_i: float


@dataclass(frozen=True, kw_only=True)
class Baseline:
    """The scenario's traditional PI as printed in the file, and the model it was tuned on."""

    rule: str
    source: str
    model: HeadingModel
    kp: Setting
    ki: Setting


def simc_pi(model: HeadingModel, control_period: float) -> SimcPI:
    """SIMC PI for k e^{-s theta}/(s (tau s + 1)) with the sampled controller's T/2 (module docstring)."""
    theta_eff = model.theta + model.tau / 2.0 + control_period / 2.0
    tau_c = theta_eff
    kc = 1.0 / (model.k * (tau_c + theta_eff))
    tau_i = 4.0 * (tau_c + theta_eff)
    return SimcPI(kp=kc, ki=kc / tau_i, theta_eff=theta_eff, tau_c=tau_c, tau_i=tau_i)


def read_baseline(value, where: Where) -> Baseline:
    spec = table(value, where)
    names = ("rule", "source", "model", "kp", "ki")
    keys(spec, names, names, where)
    rule = string(spec["rule"], where.at("rule"))
    if rule != RULE:
        raise where.at("rule").error(f"unknown tuning rule {rule!r}; supported: [{RULE!r}]")
    return Baseline(rule=rule, source=string(spec["source"], where.at("source")),
                    model=_read_model(spec["model"], where.at("model")),
                    kp=setting(spec["kp"], where.at("kp"), Limits(unit="1/s", lo=0.0, lo_open=True)),
                    ki=setting(spec["ki"], where.at("ki"), Limits(unit="1/s^2", lo=0.0)))


def _read_model(value, where: Where) -> HeadingModel:
    spec = table(value, where)
    keys(spec, ("k", "tau", "theta"), ("k", "tau", "theta"), where)
    k = setting(spec["k"], where.at("k"), Limits(unit="1", lo=0.0, lo_open=True)).value
    tau = setting(spec["tau"], where.at("tau"), Limits(unit="s", lo=0.0)).value
    theta = setting(spec["theta"], where.at("theta"), Limits(unit="s", lo=0.0)).value
    return HeadingModel(k=k, tau=tau, theta=theta)
