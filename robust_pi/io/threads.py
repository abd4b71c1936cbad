"""Single-threaded BLAS for the tune and certify commands.

The design and certification work on many tiny matrices (5×6 frequency responses, 24×24 LMIs):
OpenBLAS's threads only add synchronisation there (benchmarks/README.md "tune": D-K on the
default problem 2.1–2.4 s with the default thread count, 1.4 s with OPENBLAS_NUM_THREADS=1, the
same gains to the last digit); Clarabel runs with max_threads=1 for the same reason
(robust_pi.certificate.solve.kyp). The variables are read when numpy loads its BLAS,
so this must run before numpy is imported; a value the user set is kept.
"""

from __future__ import annotations

import os

VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def single_threaded_blas() -> bool:
    """Ask for one BLAS thread unless the user chose a count; True if it can still take effect
    (numpy not yet imported in this process)."""
    import sys

    for name in VARIABLES:
        os.environ.setdefault(name, "1")
    return "numpy" not in sys.modules
