"""What one tune run found, as data: the typed outcome that report.md, the --json summary and the
exit code are all rendered from (``report.report_markdown``, ``TuneOutcome.summary``)."""

from __future__ import annotations

from dataclasses import dataclass

from robust_pi.tuning.margins import CornerMargins


@dataclass(frozen=True, kw_only=True)
class TuneOutcome:
    scenario: str                          # names of the inputs
    formulation: str
    kp: float                              # tuned gains (1/s, 1/s²)
    ki: float
    baseline: tuple[float, float]          # the scenario's traditional PI
    performance_level: float               # α of α × W_p the loop was designed and certified for
    mu_grid: float                         # peak μ upper bound of the tuned PI on the design grid
    mu_baseline: float                     # the same for the traditional PI
    beta: float | None                     # certified every-frequency level; None if nothing was certified
    goal: float
    tried: tuple                           # certification attempts: (β, how it went)
    history: tuple[float, ...]             # verified grid peak after each D/G step
    plant_cache: str | None                # robust_pi.uncertain.cache status of the identified plant
    level: object | None                   # robust_pi.tuning.level.LevelResult of a level search, or None
    margins: tuple[tuple[str, CornerMargins], ...]   # (controller, corner margins), tuned first
    k_steps: tuple | None                  # how each D-K K step was solved (None: no D-K run)
    dk_runs: tuple | None                  # ((start Kp, Ki), verified grid peak) per D-K run
    cover: object | None                   # the identified plant's W_d cover proof (CoverProof or None)
    certificate: str | None                # certificate file name, None if nothing was certified
    validation: object | None = None       # robust_pi.validation.outcome.Outcome of both PIs, or None
    front: object | None = None            # robust_pi.tuning.front.MarginFront (launch peak vs margin), or None
    cover_form: str = "rate-additive"      # the set's form: "rate-additive", "relative" or "relative-delay" (split_misfit)

    @property
    def goal_met(self) -> bool:
        return self.beta is not None and self.beta <= self.goal

    @property
    def verdict(self) -> str:
        """The report's one-line verdict."""
        if self.goal_met:
            return (f"Goal met: robust-performance μ < {self.beta:.4g} ≤ goal {self.goal:g}, certified for every "
                    "frequency")
        why = ("no level could be certified" if self.beta is None else
               f"the certified level {self.beta:.4g} is {100 * (self.beta / self.goal - 1):+.1f} % vs the goal")
        return (f"Goal NOT met: robust-performance μ goal {self.goal:g}; {why} (grid μ upper bound {self.mu_grid:.4g}, "
                f"{100 * (self.mu_grid / self.goal - 1):+.1f} % vs the goal).")

    def summary(self) -> dict:
        """The ``tune --json`` document."""
        return {"kp": self.kp, "ki": self.ki, "performance_level": self.performance_level, "mu_grid": self.mu_grid,
                "mu_certified": self.beta, "goal": self.goal, "goal_met": self.goal_met,
                "mu_baseline": self.mu_baseline, "verdict": self.verdict, "certificate": self.certificate,
                "validation": None if self.validation is None else [
                    {"name": c.name, "kp": c.kp, "ki": c.ki, "launch_peak_deg": c.launch_peak_deg,
                     "heading_step_iae_deg_s": c.heading_step_iae_deg_s, "robust": c.robust}
                    for c in self.validation.controllers]}
