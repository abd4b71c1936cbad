"""The solver-free exact checker of robust-pi/certificate@1 files.

Everything here decides in exact rational (python-flint ``fmpq``) or rigorous ball (``arb``)
arithmetic, and nothing here imports a solver, an optimiser or the code that produces proofs
(robust_pi.certificate.solve, robust_pi.tuning, robust_pi.synthesis, robust_pi.mu): the rule is a
test on this folder (tests/certificate/test_layers.py). ``check_certificate`` (certificate.py) is
the entry point; schema.py reads and writes the file format, piece.py / kyp.py / dynamic.py prove a
proof piece's matrix inequalities, cover.py the frequency coverage, words.py states the claim.
"""

from robust_pi.certificate.check.certificate import CheckReport, check_certificate

__all__ = ["CheckReport", "check_certificate"]
