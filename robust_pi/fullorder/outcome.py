"""What one full-order tune run found, as data: report.md, the --json summary and the exit code are
rendered from it (``robust_pi.report.full_order.report_markdown``, ``FullOrderOutcome.summary``)."""

from __future__ import annotations

import math
from dataclasses import dataclass


def _finite(x: float) -> float | None:
    """A figure for JSON: None where it is not finite (an unstable loop's μ, an unstable D-K iterate)."""
    return float(x) if math.isfinite(x) else None


@dataclass(frozen=True, kw_only=True)
class FullOrderOutcome:
    scenario: str
    formulation: str
    dk: object                              # robust_pi.fullorder.iteration.FullOrderResult
    order: int                              # order of the controller written to controller.json
    period: float                           # control period T_c (s)
    pi: tuple[float, float]                 # the structured PI of the same formulation (Kp 1/s, Ki 1/s²)
    baseline: tuple[float, float]           # the scenario's traditional PI
    mu_grid: dict                           # controller name -> peak mixed-μ upper bound on the design grid
    beta: float | None                      # certified every-frequency level of the full-order loop, or None
    goal: float
    tried: tuple                            # certification attempts: (β, how it went)
    plant_cache: str | None
    certificate: str | None                 # certificate file name, None if nothing was certified
    comparison: object                      # robust_pi.validation.compare.Comparison of the three controllers
    document: dict                          # its robust-pi/comparison@1 document (with margins)
    validation: object = None               # robust_pi.validation.outcome.Outcome of the three controllers
    certification_attempted: bool = True    # False: a library run with certify=False (tune always certifies)

    @property
    def goal_met(self) -> bool:
        return self.beta is not None and self.beta <= self.goal

    @property
    def verdict(self) -> str:
        """The report's one-line verdict: a goal is met only by a certificate, never by a grid bound."""
        mu = self.mu_grid["full-order-dk"]
        if self.goal_met:
            return (f"Goal met: the full-order controller's robust-performance μ < {self.beta:.4g} ≤ goal "
                    f"{self.goal:g}, certified for every frequency")
        why = ("no certification was attempted" if not self.certification_attempted else
               "no level could be certified for every frequency" if self.beta is None else
               f"the certified level {self.beta:.4g} is {100 * (self.beta / self.goal - 1):+.1f} % vs the goal")
        return (f"Goal NOT met: robust-performance μ goal {self.goal:g} for the full-order controller; {why} "
                f"(grid μ upper bound {mu:.4g}, design-grid frequencies only).")

    def summary(self) -> dict:
        """The ``tune --json`` document of a full-order run."""
        return {"structure": "full-order", "order": self.order, "controller": "controller.json",
                "mu_grid": _finite(self.mu_grid["full-order-dk"]), "mu_certified": self.beta, "goal": self.goal,
                "goal_met": self.goal_met, "pi": {"kp": self.pi[0], "ki": self.pi[1],
                                                  "mu_grid": _finite(self.mu_grid["robust"])},
                "mu_baseline": _finite(self.mu_grid["traditional"]), "verdict": self.verdict,
                "certificate": self.certificate, "dk_iterations": self.dk.iterations,
                "dk_history": [_finite(h) for h in self.dk.history]}
