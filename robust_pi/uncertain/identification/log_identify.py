"""From a recorded log to a heading model: per-run fits, their envelope, the amplitude verdict.

The nominal (k, tau, T) is one fit over every run of the log together (log_fit.fit_log_runs);
each run is also fitted alone, and the model's ``residual`` is the largest of those runs' own
residuals: each run's misfit against its own fit is what the class leaves unexplained, while the
run-to-run spread is already in the ranges (the joint fit's residual, reported too, holds both). The range of each parameter is the envelope over the runs of
fit +- ``SIGMAS`` standard errors (log_fit.LogFit.sigma), clipped to fits.LOWER/UPPER and
containing the nominal: with one run the range is the fit's own confidence interval, with
several it also holds the run-to-run spread (different days, loads, floors). The amplitude of
each run's correction is compared with the scenario's linear limits (linear_regime.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robust_pi.uncertain.identification.fits import LOWER, UPPER
from robust_pi.uncertain.identification.heading_model import HeadingModel, Range
from robust_pi.uncertain.identification.linear_regime import Amplitude, Thresholds, amplitude, thresholds
from robust_pi.uncertain.identification.log import HeadingLog
from robust_pi.uncertain.identification.log_fit import LogFit, fit_log_runs, model_rate

#: half-width of a run's interval in standard errors (about 95 % for a normal estimate)
SIGMAS = 2.0


@dataclass(frozen=True, kw_only=True)
class LogIdentification:
    model: HeadingModel
    joint: LogFit
    runs: tuple[LogFit, ...]
    amplitudes: tuple[Amplitude, ...]
    limits: Thresholds

    @property
    def linear(self) -> bool:
        return not any(a.beyond for a in self.amplitudes)


def _envelope(nominal: float, fits, index: int, lower: float, upper: float) -> Range:
    values = [(f.fit.k, f.fit.tau, f.fit.delay)[index] for f in fits]
    sigmas = [f.sigma[index] for f in fits]
    lo = min(v - SIGMAS * s for v, s in zip(values, sigmas))
    hi = max(v + SIGMAS * s for v, s in zip(values, sigmas))
    lo, hi = max(min(lo, nominal), lower), min(max(hi, nominal), upper)
    return Range(nominal=float(nominal), lo=float(lo), hi=float(hi))


def identify_log(log: HeadingLog, scenario) -> LogIdentification:
    """The heading model of ``log`` at its control period, and the amplitude verdict (module docstring)."""
    pairs = [(run.u, run.yaw) for run in log.runs]
    joint = fit_log_runs(pairs, log.period)
    runs = tuple(fit_log_runs([p], log.period) for p in pairs) if len(pairs) > 1 else (joint,)
    f = joint.fit
    model = HeadingModel(k=_envelope(f.k, runs, 0, 1e-9, float("inf")), tau=_envelope(f.tau, runs, 1, LOWER[0], UPPER[0]),
                         delay=_envelope(f.delay, runs, 2, LOWER[1], UPPER[1]), period=log.period, residual=max(r.run_residuals[0] for r in runs),
                         log=log.path, sha256=log.sha256, runs=len(log.runs))
    limits = thresholds(scenario, f.k, f.tau)
    amplitudes = tuple(amplitude(r, limits, peak_acceleration(r.u, fit.fit, log.period))
                       for r, fit in zip(log.runs, runs))
    return LogIdentification(model=model, joint=joint, runs=runs, amplitudes=amplitudes, limits=limits)


def peak_acceleration(u, fit, Tc: float) -> float:
    """Peak |yaw acceleration| the fitted model demands on ``u``, rad/s^2.

    The sampled yaw rate's largest change per period, max |r_{k+1} - r_k| / Tc, is the average
    acceleration over a period; after a step the acceleration decays as e^{-t/tau}, so the peak
    is that average times (Tc/tau) / (1 - e^{-Tc/tau}) (exact for a step from rest).
    """
    rate = fit.k * model_rate(u, Tc, fit.tau, fit.delay)
    x = Tc / fit.tau
    return float(np.max(np.abs(np.diff(rate))) / Tc * x / -np.expm1(-x)) if rate.size > 1 else 0.0
