"""Tampered certificates are rejected by the exact checker (exit 1 from `robust-pi check`).

Each tampering is one that provably breaks the proof, with the reason given in the test:
a scaling perturbed, the bound lowered below the true mu (the grid peak of |M| is a lower bound
of the H-infinity norm, which is mu for one full block), the margin raised, a system entry changed,
the claimed frequencies widened. A consistency test also compares the exact verdict on random
perturbations with numpy's eigenvalues where those are far from zero.
"""

from __future__ import annotations

import copy

import numpy as np

from robust_pi.certificate.check.certificate import check_certificate


def tampered(doc, edit):
    out = copy.deepcopy(doc)
    edit(out)
    return check_certificate(out)


def failing(report, text):
    return (not report.valid) and any(text in f for f in report.failures)


def test_untampered_certificates_pass(siso_cert, interval_cert):
    assert check_certificate(siso_cert).valid and check_certificate(interval_cert).valid


def test_negated_lyapunov_like_P_is_rejected(siso_cert):
    """For A Hurwitz, a KYP P with A^T P + P A + C^T D C < 0 is positive definite, so -P makes
    the (1,1) block A^T(-P) + (-P)A + ... positive: L < 0 must fail."""
    def edit(doc):
        P = doc["proof"]["pieces"][0]["P"]
        P["re"] = [[-x for x in row] for row in P["re"]]
        P["im"] = [[-x for x in row] for row in P["im"]]
    assert failing(tampered(siso_cert, edit), "KYP matrix L < 0")


def test_scaling_zeroed_or_asymmetric_is_rejected(siso_cert):
    def zero_d(doc):
        doc["proof"]["pieces"][0]["D"][0] = {"re": [[0.0]], "im": [[0.0]]}
    assert failing(tampered(siso_cert, zero_d), "D_0 > 0")

    def skew_p(doc):
        doc["proof"]["pieces"][0]["P"]["re"][0][1] += 1e-3
    assert failing(tampered(siso_cert, skew_p), "Hermitian")


def test_random_scaling_perturbations_agree_with_eigenvalues(siso_cert):
    """Scale D by factors; the exact verdict must match the sign of numpy's largest eigenvalue of
    the (float) KYP matrix whenever that eigenvalue is clearly away from zero."""
    doc = siso_cert
    A, B, C, D = (np.array(doc["system"][k]) for k in "ABCD")
    piece = doc["proof"]["pieces"][0]
    P = np.array(piece["P"]["re"]) + 1j * np.array(piece["P"]["im"])
    d0 = piece["D"][0]["re"][0][0]
    beta2 = doc["claim"]["beta"] ** 2
    n = A.shape[0]
    E = np.block([[A, B], [np.eye(n), np.zeros((n, 1))]])
    F = np.block([[C, D], [np.zeros((1, n)), np.eye(1)]])
    decided = 0
    for factor in (1e-4, 1e-2, 0.3, 0.9, 1.1, 3.0, 100.0):
        d = d0 * factor
        X = np.block([[np.zeros((n, n)), P], [P, np.zeros((n, n))]])
        Pi = np.diag([d, -beta2 * d])
        top = np.linalg.eigvalsh(E.T @ X @ E + F.T @ Pi @ F).max()
        report = tampered(doc, lambda x: x["proof"]["pieces"][0]["D"][0].update(re=[[d]]))
        if abs(top) > 1e-6 * max(1.0, abs(d)):
            decided += 1
            assert report.valid == (top < 0), (factor, top)
    assert decided >= 4


def test_bound_lowered_below_true_mu_is_rejected(siso, siso_cert):
    """beta lowered to 0.99 x the grid peak of |M| (a lower bound of mu = ||M||_inf): no multiplier
    can prove that, so the carried ones must fail (margin adjusted so only the bound is wrong)."""
    low = 0.99 * siso["peak"]

    def edit(doc):
        doc["claim"]["beta"] = low
        doc["claim"]["margin"] = 1.0 / low * (1 - 1e-12)
    assert failing(tampered(siso_cert, edit), "KYP matrix L < 0")


def test_margin_raised_is_rejected(siso_cert):
    def edit(doc):
        doc["claim"]["margin"] = doc["claim"]["margin"] * (1 + 1e-9)
    assert failing(tampered(siso_cert, edit), "margin * beta")


def test_system_entry_changed_is_rejected(siso_cert):
    """D_m set to 2 beta: at omega = infinity |M| = 2 beta > beta, and the (2,2) block of L is
    d (|D_m|^2 - beta^2) > 0 whatever P is."""
    def edit(doc):
        doc["system"]["D"][0][0] = 2 * doc["claim"]["beta"]
    assert failing(tampered(siso_cert, edit), "KYP matrix L < 0")

    def unstable(doc):  # A -> -A: the Lyapunov inequality must fail
        doc["system"]["A"] = [[-x for x in row] for row in doc["system"]["A"]]
    assert failing(tampered(siso_cert, unstable), "Hurwitz")


def test_covers_widened_is_rejected(interval_cert):
    """The interval certificate is at a level below the global peak (at 1 rad/s)."""
    def claim_all(doc):
        doc["claim"]["covers"] = "all-frequencies"
    assert failing(tampered(interval_cert, claim_all), "cover the claimed interval")

    def claim_wider(doc):
        doc["claim"]["covers"] = [[2.0, None]]
    assert failing(tampered(interval_cert, claim_wider), "cover the claimed interval")

    def piece_wider(doc):  # widening the piece itself changes Psi: |M(j1)| ~ 10 > beta is then inside
        doc["proof"]["pieces"][0]["interval"] = [0.5, None]
        doc["claim"]["covers"] = [[0.5, None]]
    assert failing(tampered(interval_cert, piece_wider), "KYP matrix L < 0")


def test_q_made_indefinite_is_rejected(interval_cert):
    def edit(doc):
        Q = doc["proof"]["pieces"][0]["Q"]
        Q["re"] = [[-x for x in row] for row in Q["re"]]
        Q["im"] = [[-x for x in row] for row in Q["im"]]
    assert failing(tampered(interval_cert, edit), "Q >= 0")


def test_discrete_arc_tampering_is_rejected(two_peak):
    """A discrete-time interval certificate: shrinking the stored arc (raising r) leaves the claimed
    interval uncovered; claiming past Nyquist is not proven."""
    import control

    from helpers_cert import gain_grid, ss_arrays
    from robust_pi.certificate.solve.certificate import certify_all_frequencies
    from robust_pi.certificate.check.schema import certificate_to_json

    dt = 0.05
    A, B, C, D = ss_arrays(control.c2d(control.ss(*two_peak["abcd"]), dt))
    omegas = np.linspace(3.0, np.pi / dt, 20001)
    beta = 1.02 * gain_grid(A, B, C, D, omegas, dt).max()
    doc = certificate_to_json(certify_all_frequencies(A, B, C, D, [[1, 1]], beta, dt=dt, intervals=[(3.0, 40.0)]))
    assert check_certificate(doc).valid

    def shrink(d):
        d["proof"]["pieces"][0]["arc"]["r"] += 0.01
    assert failing(tampered(doc, shrink), "stored arc contains")

    def past_nyquist(d):
        d["claim"]["covers"] = [[3.0, 70.0]]  # pi/dt ~ 62.8 rad/s
        d["proof"]["pieces"][0]["interval"] = [3.0, 70.0]
    assert failing(tampered(doc, past_nyquist), "stored arc contains")


def test_random_numeric_mutations_never_crash_the_checker(interval_cert):
    """Sign flips, zeros and scalings of random numbers anywhere in the file: the checker returns a
    report or raises BadInputError (exit 2), never another exception, and some mutations are
    rejected (a mutation may also leave a valid proof: any multipliers passing the exact check prove
    the claim)."""
    from robust_pi.errors import BadInputError

    rng = np.random.default_rng(3)

    def numbers(node, path=()):
        if isinstance(node, dict):
            for k, v in node.items():
                yield from numbers(v, path + (k,))
        elif isinstance(node, list):
            for i, v in enumerate(node):
                yield from numbers(v, path + (i,))
        elif isinstance(node, (int, float)) and not isinstance(node, bool):
            yield path

    paths = list(numbers(interval_cert))
    outcomes = set()
    for _ in range(40):
        path = paths[rng.integers(len(paths))]
        factor = [0.0, -1.0, 10.0, 1e-300][rng.integers(4)]
        doc = copy.deepcopy(interval_cert)
        node = doc
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = node[path[-1]] * factor
        try:
            outcomes.add(check_certificate(doc).valid)
        except BadInputError:
            outcomes.add("bad input")
    assert False in outcomes
