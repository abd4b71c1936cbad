"""Certificates of mu upper bounds over frequency: what produces them and their exact checker.

Two layers: ``check/`` is the solver-free checker (exact rational arithmetic; imports no solver)
and ``solve/`` produces proofs (cvxpy + Clarabel KYP / GKYP LMIs); solve/ builds on check/, never
the reverse. model.py holds the plain certificate values both use; files.py reads and writes files.

Solver side: ``solve.certificate.certify_all_frequencies`` (KYP / GKYP LMIs, solve/kyp.py),
``solve.cover.certify_cover`` (adaptive GKYP cover), ``solve.quadratic.common_lyapunov``.
Checker side (no solver): ``check.check_certificate``, ``check.quadratic.prove_quadratic_stability``.
Attributes are loaded lazily so that importing the checker never imports a solver.

Typical use (the tuned discrete closed loop M(z) from the Delta channels w to z, at Tc)::

    from robust_pi.certificate import certify_cover, check_certificate, certificate_to_json
    from robust_pi.certificate import write_certificate
    cert = certify_cover(A, B, C, D, blk, beta, dt=Tc, names=names,
                         source={"scenario": name, "scenario_sha256": h})
    write_certificate(out / "certificate.json", cert)   # claim.margin = 1/beta
    assert check_certificate(certificate_to_json(cert)).valid

``certify_all_frequencies`` (one KYP piece, or given intervals) and ``certify_cover`` (adaptive
GKYP cover) raise NegativeVerdict when the level cannot be certified, NumericalFailure when the
solver never reaches status optimal. ``python -m robust_pi.certificate CERT`` checks a file.
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "certify_all_frequencies": "robust_pi.certificate.solve.certificate",
    "certify_cover": "robust_pi.certificate.solve.cover",
    "CoverOptions": "robust_pi.certificate.solve.cover",
    "check_certificate": "robust_pi.certificate.check.certificate",
    "CheckReport": "robust_pi.certificate.check.certificate",
    "write_certificate": "robust_pi.certificate.files",
    "read_certificate": "robust_pi.certificate.files",
    "Certificate": "robust_pi.certificate.model",
    "common_lyapunov": "robust_pi.certificate.solve.quadratic",
    "prove_quadratic_stability": "robust_pi.certificate.check.quadratic",
    "certificate_to_json": "robust_pi.certificate.check.schema",
    "certificate_from_json": "robust_pi.certificate.check.schema",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'robust_pi.certificate' has no attribute {name!r}")
