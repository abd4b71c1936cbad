"""Plain-data (JSON-ready) descriptions of uncertain heading plants, for reports and certificates.

The dictionaries hold what the uncertainty set *is* (names, ranges, block structure, weight
coefficients, the delay handling) and what proves the weight's cover (method, status, margin,
the sampled-data grid ratio, which is evidence only, and the rigorous sampled-data cover's
status and proven/open frequency pieces). Floats are plain Python floats so that
``robust_pi.io.atomic.dumps_json`` writes them deterministically.
"""

from __future__ import annotations

import numpy as np

from dataclasses import asdict


def _parameter(p) -> dict:
    return {"name": p.name, "nominal": p.nominal, "range": [p.lo, p.hi], "unit": p.unit, "block": p.block}


def cover_summary(proof) -> dict | None:
    """Status, method, domain, envelope, margin, pieces and the sampled-data ratio of a CoverProof."""
    if proof is None:
        return None
    return {"status": proof.status.value, "method": proof.method, "domain": proof.domain,
            "envelope": asdict(proof.envelope), "margin": proof.margin, "witness": proof.witness,
            "pieces": [asdict(p) for p in proof.pieces], "sampled_data_ratio": proof.sampled_data_ratio,
            "sampled_data_ratio_is": "grid evidence, not a proof",
            "sampled_data_status": None if proof.sampled_data_status is None else proof.sampled_data_status.value,
            "sampled_data_pieces": [asdict(p) for p in proof.sampled_data_pieces],
            "sampled_data_witness": None if proof.sampled_data_witness is None else list(proof.sampled_data_witness),
            "sampled_data_region": proof.sampled_data_region, "fully_proven": proof.fully_proven}


def continuous_summary(plant) -> dict:
    """The continuous-time uncertain heading plant as plain data."""
    return {"model": "k e^{-sT} / (s (tau s + 1)) (1 + W_m Delta_c)", "time": "continuous",
            "parameters": [_parameter(plant.k), _parameter(plant.tau)],
            "delay": {"range": [plant.delay_lo, plant.delay_hi], "unit": "s", "in": "W_m (no delay in the rational part)"},
            "neglected_lag": plant.neglected_lag, "creep": plant.creep, "blocks": plant.blocks,
            "weight": {"form": "(b1 s + b0)/(a1 s + 1)", **asdict(plant.weight)},
            "cover": cover_summary(plant.cover)}


def discrete_summary(plant) -> dict:
    """The discrete-time uncertain heading plant as plain data."""
    weight = plant.weight
    return {"model": "k Tc z^-n/(z - 1) (R_a(z) + W_d(z) Delta_c), R_a = ((1 - c) z + (c - a))/(z - a): the exact ZOH "
                     "of k/(s (tau s + 1)) z^-n plus a rate-additive unmodelled-dynamics block (robust_pi.uncertain.discrete)",
            "time": "discrete",
            "period": plant.Tc, "delay_samples": plant.delay_samples,
            "residual_delay": list(plant.residual_delay),
            "parameters": [_parameter(plant.k), _parameter(plant.pole)], "c_coeffs": list(plant.c_coeffs),
            "tau_range": [plant.continuous.tau.lo, plant.continuous.tau.hi], "blocks": plant.blocks,
            "weight": {"form": "sum num_i z^-i / (1 + sum den_i z^-i)", "num": list(weight.num),
                       "den": list(weight.den), "dt": weight.dt},
            "cover": cover_summary(plant.cover),
            **({"pole_map": plant.description()} if hasattr(plant, "pole_map") else {})}


def identification_document(ranges, calibration) -> dict:
    """``robust-pi/uncertain-plant@1``: identified ranges, per-run fits, calibration, both plants."""
    fits = [{"k": f.k, "tau": f.tau, "delay": f.delay, "residual": f.residual} for f in ranges.fits]
    steps = [{"k": f.k, "tau": f.tau, "delay": f.delay, "residual": f.residual} for f in ranges.step_fits]
    return {
        "schema": "robust-pi/uncertain-plant@1",
        "identification": {
            "k": list(ranges.k), "tau": list(ranges.tau), "delay": list(ranges.delay),
            "nominal": fits[0], "residual_max": ranges.residual_max, "class_fits": ranges.class_fits,
            "outliers": list(ranges.outliers),
            "window_s": ranges.window, "runs": fits, "step_runs": steps, "low_mu_patch": ranges.data.patch_mu,
            "experiment": asdict(ranges.data.options),
            "conditions": [dict(c) for c in ranges.data.conditions],
            "evidence": identification_evidence(ranges),
        },
        "calibration": {
            "creep": calibration.plant.creep, "neglected_lag": calibration.plant.neglected_lag,
            "frequencies": [float(w) for w in ranges.frequency.omega],
            "membership_ratios": [float(r) for r in calibration.ratios],
            "membership_runs": "every run except the outliers, in order",
            "membership_is": "rho <= 1 on a (k, pole) grid at the measured frequencies; evidence, not a proof",
        },
        "continuous": continuous_summary(calibration.plant),
        "discrete": discrete_summary(calibration.discrete),
    }


def _left_out_reason(ranges, i: int) -> str:
    step, fit = ranges.step_fits[i], ranges.fits[i]
    from robust_pi.uncertain.identification.fits import FREQUENCY_RESIDUAL_LIMIT

    what = (f"step-fit residual {step.residual:.3f} > {ranges.residual_limit}" if step.residual > ranges.residual_limit
            else "no measurable response at some sine frequency (the run did not move)" if fit.residual == float("inf")
            else f"frequency-fit residual {fit.residual:.3f} > {FREQUENCY_RESIDUAL_LIMIT}")
    where = (" with the front-left wheel on the low-mu patch: the wheel slides at its mu N traction limit, a "
             "nonlinear effect validated by simulation only" if ranges.data.low_mu[i] else
             ": the first-order class does not describe this run; validated by simulation only")
    return what + where


def identification_evidence(ranges) -> dict:
    """What the identified set rests on, as plain data for a certificate or report.

    How many plants were fitted (nominal, corners, random draws, their low-mu copies), which
    corners (corners.py: the sign pattern over (k, tau, T) and the parameter values), every fit,
    and each plant left out of the ranges with its parameters and the reason.
    """
    labels = ranges.data.labels
    fits = [{"label": labels[i] if labels else str(i), "k": f.k, "tau": f.tau, "delay": f.delay,
             "residual": f.residual if np.isfinite(f.residual) else None, "step_residual": s.residual,
             "in_set": i not in ranges.outliers}
            for i, (f, s) in enumerate(zip(ranges.fits, ranges.step_fits))]
    left_out = [{"label": fits[i]["label"], "parameters": dict(ranges.data.conditions[i]),
                 "reason": _left_out_reason(ranges, i)} for i in ranges.outliers]
    return {"plants": len(fits), "in_set": len(fits) - len(left_out), "random_draws": ranges.runs,
            "seed": ranges.seed, "low_mu_patch": ranges.data.patch_mu,
            "corners": [c.summary() for c in ranges.corners],
            "screening": [{"path": s.path, "range": [s.lo, s.hi], "fit_at_lo": list(s.at_lo), "fit_at_hi": list(s.at_hi)}
                          for s in ranges.screening],
            "fits": fits, "left_out": left_out,
            "ranges": {"k": list(ranges.k), "tau": list(ranges.tau), "delay": list(ranges.delay)}}
