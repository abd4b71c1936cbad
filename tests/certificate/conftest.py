"""Shared systems and certificates for the certificate tests (built once per session).

Systems are small and hand-made (no external data): a SISO lag-lead with one resonance, a
two-resonance SISO system (peaks |M| ~ 10 at 1 rad/s and ~ 0.5 at 5 rad/s), its ZOH discretisation
at 0.05 s, and a 2x2 system with one real scalar and one complex scalar block.
"""

from __future__ import annotations

import json

import control
import numpy as np
import pytest

from helpers_cert import gain_grid, ss_arrays
from robust_pi.certificate.solve.certificate import certify_all_frequencies
from robust_pi.certificate.check.schema import certificate_to_json


@pytest.fixture(scope="session")
def siso():
    """M(s) = 2 (s + 0.5) / ((s^2 + 0.4 s + 4)(s + 3)); peak |M| found on a fine grid."""
    A, B, C, D = ss_arrays(control.tf([1, 0.5], [1, 0.4, 4]) * control.tf([2], [1, 3]))
    omegas = np.linspace(0.0, 20.0, 40001)
    return {"abcd": (A, B, C, D), "peak": float(gain_grid(A, B, C, D, omegas).max())}


@pytest.fixture(scope="session")
def two_peak():
    """M(s) = 1/(s^2 + 0.1 s + 1) + 0.5/(s^2 + 0.2 s + 25)."""
    A, B, C, D = ss_arrays(control.tf([1], [1, 0.1, 1]) + control.tf([0.5], [1, 0.2, 25]))
    omegas = np.linspace(0.0, 60.0, 120001)
    gains = gain_grid(A, B, C, D, omegas)
    return {"abcd": (A, B, C, D), "peak": float(gains.max()), "peak_above_3": float(gains[omegas >= 3].max())}


@pytest.fixture(scope="session")
def siso_cert(siso):
    cert = certify_all_frequencies(*siso["abcd"], [[1, 1]], 1.01 * siso["peak"], names=["unmodelled"])
    return json.loads(json.dumps(certificate_to_json(cert)))


@pytest.fixture(scope="session")
def interval_cert(two_peak):
    """GKYP certificate on [3, inf) at a level below the global peak (which is at 1 rad/s)."""
    beta = 1.02 * two_peak["peak_above_3"]
    cert = certify_all_frequencies(*two_peak["abcd"], [[1, 1]], beta, intervals=[(3.0, None)])
    return json.loads(json.dumps(certificate_to_json(cert)))
