"""The typed tune outcome: report.md, the --json summary and the verdict are rendered from it alone."""

import math

from robust_pi.tuning.margins import CornerMargins
from robust_pi.tuning.outcome import TuneOutcome
from robust_pi.report.tune import report_markdown


def _outcome(beta, goal=1.0, **changes):
    fields = dict(scenario="s", formulation="f", kp=15.5, ki=19.1, baseline=(20.0, 50.0), performance_level=1.0,
                  mu_grid=0.9465, mu_baseline=1.8, beta=beta, goal=goal, tried=((0.97, "certified"),),
                  history=(1.2, 0.95), plant_cache=None, level=None,
                  margins=(("robust (tuned)", CornerMargins(peak_sensitivity=1.9, phase_margin_deg=41.0,
                                                            worst_corner=0, stable=True)),
                           ("traditional (scenario baseline)", CornerMargins(peak_sensitivity=math.inf,
                                                                             phase_margin_deg=math.nan,
                                                                             worst_corner=1, stable=False))),
                  k_steps=None, dk_runs=None, cover=None, certificate="certificate.json" if beta else None)
    fields.update(changes)
    return TuneOutcome(**fields)


def test_met_and_missed_goals_have_the_same_verdict_in_report_and_summary():
    for outcome, met in ((_outcome(0.9749), True), (_outcome(1.05), False), (_outcome(None), False)):
        report = report_markdown(outcome)
        assert report.splitlines()[2] == f"**{outcome.verdict}**"
        assert outcome.goal_met is met and outcome.summary()["goal_met"] is met
        assert outcome.summary()["verdict"] == outcome.verdict
        assert outcome.verdict.startswith("Goal met" if met else "Goal NOT met")


def test_report_renders_every_part_of_the_outcome():
    report = report_markdown(_outcome(0.9749))
    assert "| robust (tuned) | 15.5 | 19.1 | 0.9465 |" in report
    assert "| robust (tuned) | yes | 1.90 | 41.0 |" in report and "| traditional (scenario baseline) | NO | — | — |" in report
    assert "D-K history (verified grid peak after each D/G step): 1.2, 0.95" in report
    assert "Identified uncertain plant: identified now (disk cache not used)." in report
    assert "was not proven (no proof attached)" in report            # cover None
    assert "D-K runs" not in report                                  # no D-K run in this outcome
    assert "D-K runs (start Kp, Ki → verified grid peak; the lowest is kept): (20, 50) → 0.95" in \
        report_markdown(_outcome(0.9749, k_steps=(), dk_runs=(((20.0, 50.0), 0.95),)))
