r"""The schedule's node table as ``tune`` uses it: the joint design when the formulation asks for it.

``[schedule.joint]`` present: the table is designed (joint.py) from the model-derived per-cell
uncertainty (gain_curve.py, at ``schedule.sector_frequency``) and the robust-stability map of the
identified set (rs_map.py); bound = the formulation's goal / migo.RS_HEADROOM, as for the fixed
``robust-stability-max-kp`` design. Deterministic for a seed: the identified plant is seeded (and
cached), the probe runs use a fixed noise seed, IPOPT starts from a grid point. A ``kp`` / ``ki`` table
written in the same formulation is then the record of an earlier design; ``recorded_matches`` says
whether the fresh design reproduces it (relative ``RECORD_TOLERANCE``). The designed gains are rounded to
``DIGITS`` significant digits, so that cells the design treats alike get equal gains. No
``[schedule.joint]``: the formulation's table as written (run.formulation_table).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robust_pi.export.schedule import ScheduleTable

RECORD_TOLERANCE = 1e-3
DIGITS = 6      #: significant digits of the designed gains (IPOPT's last digits differ between equal cells)


def significant(x: np.ndarray, digits: int = DIGITS) -> np.ndarray:
    """x rounded to ``digits`` significant digits (x > 0)."""
    x = np.asarray(x, float)
    scale = 10.0 ** (digits - 1 - np.floor(np.log10(x)))
    return np.round(x * scale) / scale


@dataclass(frozen=True, kw_only=True)
class JointDesignRecord:
    result: object          #: joint.JointResult
    curve: object           #: gain_curve.GainCurve
    bound: float
    recorded_matches: bool | None    #: None when the formulation records no table

    def describe(self) -> dict:
        from robust_pi.schedule_design.gain_curve import describe

        r = self.result
        return {"method": "joint CasADi/IPOPT design (robust_pi.schedule_design.joint)", "bound": self.bound,
                "map_level": r.target, "ipopt_status": r.status, "objective": r.objective,
                "level": r.level.tolist(), "mu_rs_exact": r.mu_exact.tolist(), "kappa_lo": r.kappa_lo.tolist(),
                "kappa_hi": r.kappa_hi.tolist(),
                "amplitude": r.amplitude.tolist(), "recorded_table_matches": self.recorded_matches,
                "gain_curve": describe(self.curve)}


def design_table(scenario, problem, formulation, period: float, *, log=None):
    """(ScheduleTable, JointDesignRecord) of a formulation with ``[schedule.joint]``."""
    from robust_pi.schedule_design.gain_curve import measure_gain_curve
    from robust_pi.schedule_design.joint import JointSpec, joint_design
    from robust_pi.schedule_design.rs_map import exact_rs, rs_map
    from robust_pi.tuning.migo import RS_HEADROOM

    say = log or (lambda text: None)
    s, j = formulation.schedule, formulation.schedule.joint
    say(f"measuring the effective-gain curve kappa(U) on the slip plant at {s.sector_frequency:g} rad/s ...")
    curve = measure_gain_curve(scenario, s.sector_frequency)
    say(f"robust-stability map of the identified set ({j.map_points} x {j.map_points} gain pairs) ...")
    rsm = rs_map(problem, j.map_points)
    bound = formulation.objective.goal / RS_HEADROOM
    spec = JointSpec(smoothness=j.smoothness, kp_weight=np.array(j.kp_weight, float),
                     ki_weight=np.array(j.ki_weight, float), bound=bound, map_points=j.map_points,
                     level=None if j.level is None else np.array(j.level, float))
    say("joint design of all cells (CasADi / IPOPT) ...")
    c = formulation.controller
    result = joint_design(rsm, curve, s.e_breakpoints, spec, kp_range=c.kp_range, ki_range=c.ki_range,
                          exact=lambda pairs: exact_rs(problem, pairs))
    say(f"  exact mu_RS / level at the cells' effective gains: max {float(np.max(result.mu_exact / result.level)):.4f} "
        f"(bound {bound:.4f})")
    kp, ki = significant(result.kp), significant(result.ki)
    matches = None
    if s.kp is not None:
        matches = bool(np.allclose(kp, s.kp, rtol=RECORD_TOLERANCE, atol=0)
                       and np.allclose(ki, s.ki, rtol=RECORD_TOLERANCE, atol=0))
    table = ScheduleTable(e_breakpoints=np.array(s.e_breakpoints), de_breakpoints=np.array(s.de_breakpoints),
                          kp=kp, ki=ki, control_period=period, source=formulation.source)
    return table, JointDesignRecord(result=result, curve=curve, bound=bound, recorded_matches=matches)
