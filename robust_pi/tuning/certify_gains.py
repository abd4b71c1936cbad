"""Certify the discrete heading loop for given gains: robust performance for every frequency.

The closed loop M (``pipeline.closed_loop_matrices``: the MCU's loop at T_c, ZOH plant with the
integer-sample delay, incremental PI, Tustin weights) with the robust-performance structure
(uncertainty blocks + the 1×2 performance block) is certified at the level β by a cover of GKYP
pieces (robust_pi.certificate.certify_cover, Iwasaki & Hara 2005; exact rational re-check). The
level tried first is (1 + headroom)·(grid μ upper bound), then the goal if it is higher, then
2× the first level (a weaker but still proven statement); the first level that certifies is
kept. With ``up_to_goal`` (a schedule node, which only a level <= goal proves) the levels are the
first and the goal, or the goal alone when the first is above it. A solver breakdown (not a negative verdict) at or above the goal stops the attempts. If none does, or the nominal loop is unstable, there is no
certificate and the verdict is negative: the certificate then proves nothing and is not written
as if it did (``CertifyOutcome.certificate`` is None, the reason is kept).
"""

from __future__ import annotations

from dataclasses import dataclass

from robust_pi.errors import NegativeVerdict, NumericalFailure
from robust_pi.tuning.pipeline import TuneProblem, closed_loop_matrices


@dataclass(frozen=True, kw_only=True)
class CertifyOutcome:
    certificate: object | None      # robust_pi.certificate.Certificate
    beta: float | None
    tried: tuple[tuple[float, str], ...]


#: The PI's integral action makes the scalings vary with log frequency at low frequency: the cover
#: starts with [0, N/4] (N = Nyquist) already split into [0, N/256], [N/256, N/32] and the octaves
#: N/32 ... N/4 (what the low-band refinement reached on the default loop after 4 failed pieces;
#: measured 16 -> 13 and 12 -> 8 KYP solves on two tuned loops).
LOW_BAND_SPLITS = 3


def certify_gains(problem: TuneProblem, kp: float, ki: float, *, mu_grid: float, source: dict,
                  headroom: float = 0.03, stated: bool = False, up_to_goal: bool = False) -> CertifyOutcome:
    """The PI (kp, ki)'s closed loop, certified as in the module docstring (``certify_loop``). ``stated``:
    the certificate names the formulation's goal and these gains (as certificate.describe would, but
    within its one exact check)."""
    from robust_pi.certificate.model import FixedGains

    subject = {} if not stated else {"goal_beta": problem.formulation.objective.goal,
                                     "controller": FixedGains(kp=kp, ki=ki, control_period=problem.gp.period)}
    return certify_loop(problem, *closed_loop_matrices(problem, kp, ki), mu_grid=mu_grid, source=source,
                        headroom=headroom, up_to_goal=up_to_goal, **subject)


def levels_to_try(mu_grid: float, goal: float, headroom: float, up_to_goal: bool = False) -> list[float]:
    """The levels of the module docstring, in the order they are tried."""
    first = (1.0 + headroom) * mu_grid
    if up_to_goal:      # the LMI is easier at a higher level, so after the goal failed a lower one would too
        return [first, goal] if first < goal else [goal]
    return [first] + ([goal] if goal > first else []) + [2.0 * first]


def certify_loop(problem: TuneProblem, A, B, C, D, *, mu_grid: float, source: dict,
                 headroom: float = 0.03, goal_beta: float | None = None, controller=None,
                 up_to_goal: bool = False) -> CertifyOutcome:
    """Any discrete closed loop M = (A, B, C, D) of ``problem``'s generalised plant (inputs [w_Δ; d],
    outputs [z_Δ; z_p; z_u]; e.g. closed by a full-order controller), at the levels of the module docstring
    (``goal_beta``, ``controller``: stated in the certificate, robust_pi.certificate.certify_cover)."""
    from robust_pi.certificate import CoverOptions, certify_cover

    blocks = [list(b) for b in problem.gp.blk_robust_performance]
    names = list(problem.loop.names) + ["performance"]
    goal = problem.formulation.objective.goal
    tried = []
    for beta in levels_to_try(mu_grid, goal, headroom, up_to_goal):
        try:
            cert = certify_cover(A, B, C, D, blocks, beta, dt=problem.gp.period, kind="robust-performance",
                                 names=names, ranges=block_ranges(problem.loop, len(blocks)), source=source,
                                 eps=problem.formulation.solver.certificate_eps,
                                 cover=CoverOptions(low_band_splits=LOW_BAND_SPLITS), goal_beta=goal_beta,
                                 controller=controller)
            tried.append((float(beta), "certified"))
            return CertifyOutcome(certificate=cert, beta=float(beta), tried=tuple(tried))
        except (NegativeVerdict, NumericalFailure) as exc:
            tried.append((float(beta), str(exc)))
    return CertifyOutcome(certificate=None, beta=None, tried=tuple(tried))


def block_ranges(loop, count: int) -> list | None:
    """[lo, hi] of each real block's physical parameter (k; the discrete pole a = e^{-Tc/tau}), None for
    complex blocks: the certificate's descriptive ``claim.uncertainty.ranges`` (loop.description)."""
    if loop.description is None:
        return None
    params = {p["name"]: p["range"] for p in loop.description["parameters"]}
    out = [params.get(name) for name in loop.names] + [None] * (count - len(loop.names))
    return [None if r is None else [float(r[0]), float(r[1])] for r in out]


def refuse_solver_failures(tried: tuple[tuple[float, str], ...], step: str) -> None:
    """NumericalFailure (exit 3, nothing written) when every level tried ended in a numerical
    failure: a solver status other than optimal is no verdict on the gains."""
    prefix = "numerical failure in "
    if tried and all(text.startswith(prefix) for _, text in tried):
        beta, text = tried[-1]
        raise NumericalFailure(f"{step} (every level tried)",
                               f"{len(tried)} levels, the last ({beta:.6g}): {text[len(prefix):]}",
                               "check the solver installation or loosen solver.certificate_eps")
