"""`robust-pi mu` on the distillation-column D-K closed loop, well and badly scaled, against mu
evaluated from a high-precision response.

Data: tests/data/mu_distillation_dk*.json (provenance and generator next to them): the closed
loop of a D-K design for Skogestad & Postlethwaite's distillation column (2nd ed., sec. 8.12),
blocks two 1x1 complex (input uncertainty) and one 2x2 full complex (performance), and the same
loop under a diagonal similarity with ||A|| ~ 1e10, cond(A) ~ 3e16, and under a non-diagonal
one (diag(t) Q, ||A|| ~ 2e6, cond(A) ~ 7e15). A diagonal similarity is what balancing undoes,
and LU with partial pivoting is nearly immune to it (the plain float64 response of that file is
within 1e-9 of the exact one): it exercises the sweep's invariance, the slow W_P pole at -1e-6
and the frequency 0, where the coverage once failed (a Hamiltonian eigenvalue's rounding noise,
coverage.py). The non-diagonal one is what the response's error bound is for: its plain float64
response is ~10 % off at low frequency. Rounded to float64 it is a slightly different system
near w = 0 (exact mu 0.78 at 0 against 0.86; the slow pole is sensitive), the same at the peak.

Reference mu: N(jw) of each file's own float data from a python-flint ball solve at 300 bits
(its enclosure radius is checked to be < 1e-30 relative, so rounding it to float64 changes N by
at most one unit roundoff per entry). With 2 S + F = 3 <= 3 the D-scaling bound is exact
(Packard & Doyle, Automatica 29, 1993, sec. 9): mu(N) = min_D sigma_max(D N D^-1), D =
diag(d1, d2, I_2), a convex problem in log d (BFGS to gradient 1e-12 here). The reference is the
bracket [lo, up]: up = sigma_max(D N D^-1) at the computed D (an upper bound for any D), and lo
from the singular vectors (u, v) there: the perturbation Delta_i = v_i u_i^* / (sigma |u_i|^2)
per block satisfies Delta u = v / sigma, so det(I - D N D^-1 Delta) = 0 and (D commutes with
Delta) det(I - N Delta) = 0, with ||Delta|| = max_i |v_i| / (sigma |u_i|): lo = sigma min_i
|u_i| / |v_i|. At the optimal D the top singular value is often double (N has rank 2), and
then the pair u1 + c u2, v1 + c v2 with the largest rho(N Delta_0) is searched instead
(``structured_lower``); every lo is a lower bound either way. A bound of `robust-pi mu` is false
when its lower bound exceeds up or its upper bound is below lo, beyond the reference's own
rounding (REF_ERR). Both realisations define the same M(s) up to the rounding of the similarity
(entry-wise relative 1e-16), so their reference mu agree to ~1e-12.

A fourth file, tests/data/mu_dkpy_distillation.json, is another open-source tool's own published
closed loop (dkpy 0.1.9's distillation D-K example, three iterations; its generator
tests/data/make_dkpy_distillation.py needs dkpy and is not run by the suite), A, B, C, D exactly
as that tool returns them: 28 states, ||A|| ~ 4.7e10, cond(A) ~ 6.6e16, and one plain float64
solve at w = 0 is 11.7 % off the 300-bit response (1.6e-4 at 1e-3 rad/s). Recorded on it: the
exact mu peak 1.0360011474 at 0.0053119 rad/s (dkpy reports 1.0360 on its 61-point grid);
`robust-pi mu` gives upper 1.0370371 valid at every frequency (coverage proven, exit 0: the
1e-3 coverage margin above the peak), verified lower 1.0360011469 at 0.0053159 rad/s (4.6e-10
below the exact peak), and at w = 0 lower 1.035641 <= exact 1.0357353 <= upper 1.0357353
(292 frequencies; the `mu` run takes ~7 s of CPU once its numba kernels are compiled).
"""

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import minimize, minimize_scalar

from robust_pi.cli.main import run

DATA = Path(__file__).parent.parent / "data"
#: three realisations of one closed loop (the project's own D-K controller)
SAME_LOOP = ["mu_distillation_dk.json", "mu_distillation_dk_badly_scaled.json", "mu_distillation_dk_ill_conditioned.json"]
#: the closed loop of another tool's own D-K example, exactly as that tool returns it
DKPY = "mu_dkpy_distillation.json"
FILES = SAME_LOOP + [DKPY]
ROWS = (slice(0, 1), slice(1, 2), slice(2, 4))  # the three blocks' rows (= columns: N is 4 x 4)
BITS = 300
#: relative width of the reference bracket [lo, up] accepted as "mu to this precision"
REF_RTOL = 1e-8
#: the reference's own rounding (N rounded to float64: u per entry; the SVD's backward error,
#: a few n u): a bound of `robust-pi mu` is false only beyond it (1e-13 ~ 450 u)
REF_ERR = 1e-13


def _load(name):
    doc = json.loads((DATA / name).read_text())
    s = doc["system"]
    return tuple(np.array(s[k], dtype=float) for k in ("A", "B", "C", "D"))


def exact_response(system, omega: float) -> np.ndarray:
    """N(j omega) of the float data from an acb_mat solve at BITS bits, rounded to float64."""
    import flint

    a, b, c, d = system
    n = a.shape[0]
    old = flint.ctx.prec
    flint.ctx.prec = BITS
    try:
        z = flint.acb(0, omega)
        pencil = flint.acb_mat([[(z if i == j else 0) - float(a[i, j]) for j in range(n)] for i in range(n)])
        m = flint.acb_mat(c.tolist()) * pencil.solve(flint.acb_mat(b.tolist())) + flint.acb_mat(d.tolist())
        entries = [e for row in m.tolist() for e in row]
        mid = np.array([complex(float(e.real.mid()), float(e.imag.mid())) for e in entries]).reshape(d.shape)
        rad = max(float(e.real.rad()) + float(e.imag.rad()) for e in entries)
    finally:
        flint.ctx.prec = old
    assert rad <= 1e-30 * np.linalg.norm(mid)
    return mid


def _scaled(m: np.ndarray, x: np.ndarray) -> np.ndarray:
    e = np.exp(np.concatenate([x, [0.0, 0.0]]))
    return e[:, None] * m / e[None, :]


def _log_sigma(x: np.ndarray, m: np.ndarray):
    """log sigma_max(D N D^-1) and its gradient |u_i|^2 - |v_i|^2 (i = the two scalar blocks)."""
    u, s, vh = np.linalg.svd(_scaled(m, x))
    gu, gv = np.abs(u[:, 0]) ** 2, np.abs(vh[0]) ** 2
    return float(np.log(s[0])), gu[:2] - gv[:2]


def reference_mu(m: np.ndarray, start: np.ndarray | None = None) -> tuple[float, float, np.ndarray]:
    """(lo, up, log d) of the module docstring."""
    best = None
    for x0 in ([np.zeros(2)] if start is None else [start, np.zeros(2)]):
        sol = minimize(_log_sigma, x0, args=(m,), jac=True, method="BFGS", options={"gtol": 1e-12, "maxiter": 500})
        if best is None or sol.fun < best.fun:
            best = sol
    scaled = _scaled(m, best.x)
    return structured_lower(scaled), float(np.linalg.norm(scaled, 2)), best.x


def _aligned(a: np.ndarray, u: np.ndarray, v: np.ndarray) -> float:
    """rho(A Delta0) for Delta0 = diag(v_i u_i^* / (|v_i| |u_i|)): Delta0 is in the block
    structure with ||Delta0|| = 1, so mu(A) >= rho(A Delta0) (Delta0 / lambda destabilises)."""
    delta = np.zeros_like(a)
    for r in ROWS:
        nu, nv = np.linalg.norm(u[r]), np.linalg.norm(v[r])
        if nu > 0 and nv > 0:
            delta[r, r] = np.outer(v[r], u[r].conj()) / (nu * nv)
    return float(np.max(np.abs(np.linalg.eigvals(a @ delta))))


def structured_lower(a: np.ndarray) -> float:
    """Lower bound of mu(A) (= mu of N: D commutes with the structure) from the top singular
    vectors of A = D N D^-1 (module docstring). At the optimal D the top singular value is
    often double here (N has rank 2); then u = u1 + c u2, v = v1 + c v2 (c complex) is searched
    (Nelder-Mead on log|c|, arg c) for the pair whose aligned Delta0 gives the largest rho."""
    u, s, vh = np.linalg.svd(a)
    v = vh.conj().T
    best = _aligned(a, u[:, 0], v[:, 0])
    if s[1] > (1.0 - 1e-4) * s[0]:
        def neg(p):
            c = np.exp(p[0] + 1j * p[1])
            return -_aligned(a, u[:, 0] + c * u[:, 1], v[:, 0] + c * v[:, 1])
        for p0 in ((0.0, 0.0), (0.0, 2.0), (0.0, 4.0), (-2.0, 1.0), (2.0, 1.0)):
            if best >= (1.0 - 0.1 * REF_RTOL) * s[0]:
                break  # the bracket is tight: no other start can matter
            sol = minimize(neg, p0, method="Nelder-Mead", options={"xatol": 1e-10, "fatol": 1e-14, "maxiter": 2000})
            best = max(best, -sol.fun)
    return best


_CACHE: dict = {}


def cached_reference(name: str, omega: float) -> tuple[float, float, np.ndarray]:
    """reference_mu of the file's exact response at omega, computed once per test session."""
    if (name, omega) not in _CACHE:
        _CACHE[(name, omega)] = reference_mu(exact_response(_load(name), omega))
    return _CACHE[(name, omega)]


def _mu_result(tmp_path, name):
    out = tmp_path / (name + ".out.json")
    code = run(["mu", str(DATA / name), "--out", str(out), "--quiet"])
    return code, json.loads(out.read_text())


def exact_peak(name, frequencies) -> tuple[float, float, float]:
    """(lo, up, w) of the largest reference mu over the given frequencies, then maximised over
    w near the best one (bounded scalar search between its neighbours, on up)."""
    system = _load(name)
    frequencies = np.sort(np.asarray(frequencies, float))
    refs = [cached_reference(name, float(w)) for w in frequencies]
    k = int(np.argmax([r[1] for r in refs]))
    lo_w = frequencies[max(k - 1, 0)]
    hi_w = frequencies[min(k + 1, len(frequencies) - 1)]
    if hi_w > lo_w:
        found = minimize_scalar(lambda w: -reference_mu(exact_response(system, w), refs[k][2])[1],
                                bounds=(lo_w, hi_w), method="bounded", options={"xatol": 1e-6 * hi_w})
        w = float(found.x)
        lo, up, _ = reference_mu(exact_response(system, w), refs[k][2])
        if up > refs[k][1]:
            return lo, up, w
    return refs[k][0], refs[k][1], float(frequencies[k])


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("distillation")
    return {name: _mu_result(tmp, name) for name in FILES}


def test_the_badly_scaled_realisations_are_badly_scaled():
    a = _load(FILES[1])[0]
    assert np.linalg.norm(a, 2) > 1e9 and np.linalg.cond(a) > 1e15
    assert np.linalg.norm(_load(FILES[0])[0], 2) < 1e4
    system = _load(FILES[2])
    a, b, c, d = system
    assert np.linalg.cond(a) > 1e15
    plain = c @ np.linalg.solve(-a, b) + d  # w = 0: one float64 LU solve
    exact = exact_response(system, 0.0)
    assert np.linalg.norm(plain - exact, 2) > 1e-3 * np.linalg.norm(exact, 2)


def test_the_dkpy_closed_loop_is_badly_scaled_as_returned():
    """dkpy's realisation (provenance file): ||A|| > 1e10, cond(A) > 1e16, and one plain float64
    LU solve at w = 0 is more than 5 % off the 300-bit response (11.7 % when recorded)."""
    system = _load(DKPY)
    a, b, c, d = system
    assert np.linalg.norm(a, 2) > 1e10 and np.linalg.cond(a) > 1e16
    plain = c @ np.linalg.solve(-a, b) + d
    exact = exact_response(system, 0.0)
    assert np.linalg.norm(plain - exact, 2) > 0.05 * np.linalg.norm(exact, 2)


@pytest.mark.parametrize("name", FILES)
def test_every_bound_brackets_the_high_precision_mu(results, name):
    """At every grid point (0 included): lower <= mu <= upper, mu from the 300-bit response."""
    _, doc = results[name]
    frequencies = [p["frequency"] for p in doc["points"]]
    assert 0.0 in frequencies
    false_lower, false_upper = [], []
    for point in doc["points"]:
        lo, up, _ = cached_reference(name, point["frequency"])
        assert up - lo <= REF_RTOL * up, (point["frequency"], lo, up)
        if point["lower"] > up * (1.0 + REF_ERR):
            false_lower.append((point["frequency"], point["lower"], up))
        if point["upper"] < lo * (1.0 - REF_ERR):
            false_upper.append((point["frequency"], point["upper"], lo))
    assert not false_lower and not false_upper, (false_lower[:5], false_upper[:5])


@pytest.mark.parametrize("name", FILES)
def test_peak_matches_the_high_precision_peak_and_coverage_is_proven(results, name):
    """The all-frequency peak bound exists (coverage proven on every interval, exit 0), lies
    above the true peak and within (1 + coverage margin 1e-3)(1 + peak_rtol 1e-4) of it plus
    the lazy refinement's own 1e-4; the verified peak lower bound is at most the true peak and
    within the grid's resolution of it (2e-3: the peak's curvature between refined points)."""
    code, doc = results[name]
    assert code == 0 and doc["coverage"]["kind"] == "every-frequency-in-intervals", doc["coverage"]["statement"]
    lo, up, w = exact_peak(name, [p["frequency"] for p in doc["points"]])
    peak = doc["peak"]
    assert peak["upper"] >= lo * (1.0 - REF_ERR)
    assert peak["upper"] <= up * (1.0 + 1e-3) * (1.0 + 1e-4) ** 2
    assert peak["lower"] <= up * (1.0 + REF_ERR)
    assert peak["lower"] >= lo * (1.0 - 2e-3)
    assert peak["frequency"] == pytest.approx(w, rel=0.05)


def test_every_realisation_gives_the_same_peak(results):
    """The peak (at 0.03 rad/s) is the same closed loop's in all three files (the float data of
    the ill-conditioned one differ from the others' only near w = 0)."""
    peaks = [results[name][1]["peak"] for name in SAME_LOOP]
    for other in peaks[1:]:
        assert other["upper"] == pytest.approx(peaks[0]["upper"], rel=2e-3)
        assert other["lower"] == pytest.approx(peaks[0]["lower"], rel=2e-3)
