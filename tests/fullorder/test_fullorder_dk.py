"""The full-order D-K baseline: the w-plane map is exact, the γ bisection is honest, D-K lowers the
verified μ on the development loop and the exported controller is the one it reports."""

from __future__ import annotations

import json
from types import SimpleNamespace

import control
import numpy as np
import pytest
import slycot

from robust_pi.errors import BadInputError
from robust_pi.export.controller import controller_document, read_controller, write_controller
from robust_pi.io.atomic import dumps_json
from robust_pi.mu import mu_bounds
from dev_heading import dev_loop
from robust_pi.fullorder.iteration import DkOptions, full_order_controller, w_frequency, w_plane
from robust_pi.mu.grid import osborne
from robust_pi.fullorder.hinf import HinfOptions, hinf_bisection
from robust_pi.tuning.freqdata import design_grid
from robust_pi.tuning.genplant import build_generalised_plant, lower_lft, pi_controller
from robust_pi.tuning.weights import TransferWeight


def _dev_gp():
    return build_generalised_plant(dev_loop(), TransferWeight(num=(1.0, 4.0), den=(1.0, 0.004)),
                                   TransferWeight(num=(0.1,), den=(1.0,)))


@pytest.fixture(scope="module")
def dev_dk():
    gp = _dev_gp()
    problem = SimpleNamespace(gp=gp, omega=design_grid(0.001, 628, 12, gp.period))
    result, A, B, C, D = full_order_controller(problem, options=DkOptions(iterations=3))
    return problem, result, (A, B, C, D)


def test_w_plane_map_is_exact():
    gp = _dev_gp()
    Gc = control.ss(*w_plane(gp.system, 0.005))
    a = 2.0 / 0.005
    for s in (0.5j, 30j, 3000j):
        assert np.max(np.abs(Gc(s) - gp.system((a + s) / (a - s)))) < 1e-9
    omega = np.array([0.01, 10.0, 600.0])
    for w, nu in zip(omega, w_frequency(omega, 0.005)):
        Gd = gp.system(np.exp(1j * w * 0.005))      # near the integrator |G| ~ 1e2: relative error
        assert np.max(np.abs(Gc(1j * nu) - Gd)) < 1e-9 * max(1.0, np.max(np.abs(Gd)))


def test_gamma_bisection_is_verified_and_tight():
    gp = _dev_gp()
    P = control.ss(*w_plane(gp.system, gp.period))
    h = hinf_bisection(P)
    cl = lower_lft(P, h.controller, n_meas=1, n_ctrl=1)
    assert np.max(np.linalg.eigvals(cl.A).real) < 0
    assert control.linfnorm(cl)[0] == pytest.approx(h.gamma, rel=1e-6)
    assert h.gamma <= HinfOptions().backoff * h.gamma_min * (1 + 1e-6)
    A, B, C, D = (np.asarray(x) for x in (P.A, P.B, P.C, P.D))
    below = h.gamma_min / 1.01                      # the bracket is 0.1 %: 1 % below must be rejected
    with pytest.raises(slycot.exceptions.SlycotError):
        slycot.sb10fd(A.shape[0], B.shape[1], C.shape[0], 1, 1, below, A, B, C, D)


def test_dk_lowers_the_verified_mu_and_keeps_the_best(dev_dk):
    _, r, _ = dev_dk
    h = r.history
    assert len(h) >= 2 and np.all(np.isfinite(h[:2]))
    assert h[1] < 0.9 * h[0]                         # the first fitted D step helps (unscaled K is poor)
    assert r.mu_peak <= min(h) * 1.01                # kept: best iterate, or a reduction within 1 %
    assert r.fit_orders[0] == () and all(0 <= o <= 2 for o in r.fit_orders[1])
    assert r.epsilon == 0.0 and "re-verified" in r.note


def test_exported_controller_closes_a_stable_loop_and_its_mu_matches(dev_dk):
    problem, r, (A, B, C, D) = dev_dk
    gp = problem.gp
    K = control.ss(A, B, -C, -D, gp.period)          # the PI's convention: correction u = −value
    assert K.nstates == r.order
    cl = lower_lft(gp.system, K, n_meas=1, n_ctrl=1)
    assert np.max(np.abs(np.linalg.eigvals(cl.A))) < 1.0
    structure = gp.blocks(performance=True)
    Ms = [cl(zk) for zk in np.exp(1j * problem.omega * gp.period)]
    proxy = [np.linalg.svd((fl[:, None] * M) / fr[None, :], compute_uv=False)[0]   # Osborne complex bound
             for M in Ms for fl, fr in [osborne(M, structure)]]
    top = np.argsort(proxy)[-4:]                          # the peak is among the top complex-bound points
    bounds = [mu_bounds(Ms[k], structure) for k in top]   # robust_pi.mu: independent of grid_lmi
    upper = max(b.upper for b in bounds)
    lower = max(b.lower for b in bounds)
    assert lower <= r.mu_peak * (1 + 1e-6)             # no valid upper bound is below a lower bound
    assert upper == pytest.approx(r.mu_peak, rel=0.01)   # two upper-bound codes agree (0.3 % seen)


def test_exported_controller_has_the_pi_sign(dev_dk):
    problem, _, (A, B, C, D) = dev_dk
    T = problem.gp.period
    value = control.ss(A, B, C, D, T)
    pi = pi_controller(20.0, 10.0, T)
    pi_value = control.ss(pi.A, pi.B, -pi.C, -pi.D, T)
    for w in (0.01, 1.0):                              # integral action region: value/e > 0 like the PI's
        z = np.exp(1j * w * T)
        assert complex(np.squeeze(value(z))).real > 0 and complex(np.squeeze(pi_value(z))).real > 0


def test_controller_json_round_trip_and_bad_input(dev_dk, tmp_path):
    problem, r, (A, B, C, D) = dev_dk
    doc = controller_document(A, B, C, D, dt=problem.gp.period, mu_peak=r.mu_peak,
                              provenance={"method": "full-order D-K", "note": r.note})
    assert doc["schema"] == "robust-pi/controller@1" and doc["kind"] == "state-space"
    path = write_controller(tmp_path / "controller.json", doc)
    assert path.read_text() == dumps_json(doc)
    A2, B2, C2, D2, dt = read_controller(path)
    assert dt == problem.gp.period
    for x, y in zip((A, B, C, D), (A2, B2, C2, D2)):
        assert np.array_equal(np.asarray(x, dtype=float), y)
    bad = dict(doc, B=doc["B"][:-1])
    (tmp_path / "bad.json").write_text(json.dumps(bad))
    with pytest.raises(BadInputError) as err:
        read_controller(tmp_path / "bad.json")
    assert err.value.key == "B" and "bad.json" in str(err.value.source)
    (tmp_path / "kind.json").write_text(json.dumps(dict(doc, kind="transfer-function")))
    with pytest.raises(BadInputError) as err:
        read_controller(tmp_path / "kind.json")
    assert err.value.key == "kind"
    with pytest.raises(BadInputError):
        controller_document(A, B, C, D, dt=-1.0)


def test_gamma_bisection_fails_loudly_when_no_gamma_is_admissible():
    from robust_pi.errors import NumericalFailure

    # D12 = 0 and C1 = 0 on the u channel: (A2) fails, SB10FD rejects every γ
    P = control.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [1.0]], [[0.0, 0.0], [1.0, 0.0]])
    with pytest.raises(NumericalFailure, match="no admissible gamma"):
        hinf_bisection(P, options=HinfOptions(max_doublings=6))


def test_full_order_controller_raises_when_no_iterate_is_stable(monkeypatch):
    import robust_pi.fullorder.iteration as dk
    from robust_pi.errors import NumericalFailure

    monkeypatch.setattr(dk, "verify", lambda *args, **kwargs: (float("inf"), None))
    gp = _dev_gp()
    problem = SimpleNamespace(gp=gp, omega=design_grid(0.001, 628, 6, gp.period))
    with pytest.raises(NumericalFailure, match="no controller stabilised"):
        full_order_controller(problem, options=DkOptions(iterations=2))


def test_continuous_image_is_the_controller_whose_tustin_map_is_the_discrete_one(dev_dk, tmp_path):
    from robust_pi.fullorder.run import continuous_image

    problem, _, (A, B, C, D) = dev_dk
    T = problem.gp.period
    Ac, Bc, Cc, Dc = continuous_image(A, B, C, D, T)
    back = control.c2d(control.ss(Ac, Bc, Cc, Dc), T, method="tustin")
    discrete = control.ss(A, B, C, D, T)
    for w in (0.01, 1.0, 30.0, 600.0):                # K_d(e^{jwT}) = K_c(j (2/T) tan(wT/2)) exactly
        z = np.exp(1j * w * T)
        ref = complex(np.squeeze(discrete(z)))
        assert abs(complex(np.squeeze(back(z))) - ref) <= 1e-8 * max(1.0, abs(ref))
        nu = w_frequency(np.array([w]), T)[0]
        assert abs(complex(np.squeeze(control.ss(Ac, Bc, Cc, Dc)(1j * nu))) - ref) <= 1e-8 * max(1.0, abs(ref))
    doc = controller_document(A, B, C, D, dt=T, continuous=(Ac, Bc, Cc, Dc))
    assert doc["continuous"]["discretisation"] == "tustin" and len(doc["continuous"]["A"]) == len(doc["A"])
    path = write_controller(tmp_path / "c.json", doc)
    assert read_controller(path)[4] == T
    for change, key in (({"discretisation": "zoh"}, "continuous.discretisation"),
                        ({"B": doc["continuous"]["B"][:-1]}, "continuous.B"),
                        ({"extra": 1}, "continuous.extra")):
        (tmp_path / "bad.json").write_text(json.dumps(dict(doc, continuous={**doc["continuous"], **change})))
        with pytest.raises(BadInputError) as err:
            read_controller(tmp_path / "bad.json")
        assert err.value.key == key
    with pytest.raises(BadInputError):                 # a continuous controller of another order
        controller_document(A, B, C, D, dt=T, continuous=(Ac[:1, :1], Bc[:1], Cc[:, :1], Dc))
