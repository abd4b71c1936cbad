"""The steps of a tune run that ``robust_pi.tuning.run`` may hand to its helper process
(robust_pi.io.fork_worker): module-level functions of picklable inputs and results.

``certificate_file`` is the certification (robust_pi.tuning.certify_gains) and the bytes of
certificate.json, so that the certificate object itself (exact rationals) never has to cross
processes; ``warm_certificate`` imports the certificate's modules (cvxpy, Clarabel, python-flint)
before the gains are known, so that cost is not paid after the design.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, kw_only=True)
class CertifiedFile:
    beta: float | None                       # the certified level (None: not certified)
    tried: tuple[tuple[float, str], ...]     # every level tried and its result
    document: bytes | None                   # certificate.json (None: not certified)


def certificate_file(problem, kp: float, ki: float, *, mu_grid: float, source: dict) -> CertifiedFile:
    """``certify_gains`` of (kp, ki) and, when certified, its certificate.json: the certificate states the
    formulation's goal and these gains (``stated``: the fields robust_pi.certificate.solve.certificate.describe
    would add, set before the certificate's one exact check instead of re-checking it after them)."""
    from robust_pi.certificate import certificate_to_json
    from robust_pi.io.atomic import dumps_json
    from robust_pi.tuning.certify_gains import certify_gains

    outcome = certify_gains(problem, kp, ki, mu_grid=mu_grid, source=source, stated=True)
    document = None if outcome.certificate is None else dumps_json(certificate_to_json(outcome.certificate)).encode()
    return CertifiedFile(beta=outcome.beta, tried=tuple(outcome.tried), document=document)


def warm_certificate() -> None:
    """Import what ``certificate_file`` needs (no computation)."""
    import clarabel  # noqa: F401  (cvxpy imports its solver at the first solve)
    import robust_pi.certificate.solve.certificate  # noqa: F401
    import robust_pi.certificate.solve.cover  # noqa: F401
    import robust_pi.certificate  # noqa: F401
