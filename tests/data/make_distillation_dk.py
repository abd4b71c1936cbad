"""Generate the distillation-column D-K closed loop used as a `robust-pi mu` test case.

Run from the repository root: ``PYTHONPATH=$PWD python tests/data/make_distillation_dk.py``.
It writes three files next to itself:

* ``mu_distillation_dk.json``: mu-problem@1 of the closed loop N = F_l(P, K) (well scaled);
* ``mu_distillation_dk_badly_scaled.json``: the same closed loop under a diagonal similarity
  T = diag(t_i), four of the t_i at 1e-5, 2e-2, 5e1, 1e5 (||A|| ~ 1e10, cond(A) ~ 3e16);
* ``mu_distillation_dk_ill_conditioned.json``: the same closed loop under a non-diagonal
  similarity T = diag(t) Q (Q random orthogonal, log10 t_i evenly over [-2.5, 2.5]; ||A|| ~ 2e6,
  cond(A) ~ 7e15). Rounded to float64 this is a slightly different system near w = 0 (the slow
  W_P pole at -1e-6 is sensitive: its exact mu at 0 is 0.78 against 0.86), the same one at the
  peak (to 1e-7), and its plain float64 response is ~10 % off at low frequency;
* ``mu_distillation_dk.provenance.json``: what the files are and how they were made (the
  problem format has no comment key).

The problem (Skogestad & Postlethwaite, Multivariable Feedback Control, 2nd ed., sec. 8.12,
the MATLAB listing of the D-K iteration there):

* LV model G(s) = 1/(75 s + 1) [[87.8, -86.4], [108.2, -109.6]];
* input uncertainty W_I(s) = (s + 0.2)/(0.5 s + 1) on each input, two 1x1 complex blocks;
* performance weight W_P(s) = (s/2 + 0.05)/(s + 1e-6) = 0.5 (10 s + 1)/(10 s + 1e-5) on each
  output (the book's approximated integrator), one 2x2 full complex performance block;
* generalised plant inputs [w_Delta (2); w (2); u (2)], outputs [z_Delta = W_I u (2);
  z_P = W_P (G (u + w_Delta) + w) (2); v = -G (u + w_Delta) - w (2)], u = K v.

Blocks [[1, 1], [1, 1], [2, 2]] (2 S + F = 3 <= 3: the D-scaled sigma_max bound equals mu,
Packard & Doyle, Automatica 29, 1993, sec. 9). The controller comes from the project's own
full-order D-K steps (robust_pi.fullorder: the K step by gamma bisection over SLICOT SB10FD,
diagonal D scalings per frequency, order <= 2 magnitude fits absorbed into the plant), a few
iterations, keeping the controller of the smallest mu peak.
"""

from __future__ import annotations

import json
from pathlib import Path

import control
import numpy as np

from robust_pi.fullorder.hinf import HinfOptions, hinf_bisection
from robust_pi.fullorder.scale import channels_of, d_data, fit_scalings, scaled_plant
from robust_pi.mu.blocks import BlockStructure
from robust_pi.tuning.genplant import lower_lft

HERE = Path(__file__).parent
BLOCKS = [[1, 1], [1, 1], [2, 2]]
G0 = np.array([[87.8, -86.4], [108.2, -109.6]])
WP_POLE = 1e-6  # W_P(s) = (s/2 + 0.05)/(s + WP_POLE)
ITERATIONS = 3
GRID = np.logspace(-4, 3, 120)
SPAN = 5.0  # the similarity's t_i span 10^-SPAN..10^SPAN
SCALED = 4  # on this many states (the others: t_i in [1, 1.3])
ILL_SPAN = 2.5  # the non-diagonal similarity's diag(t) spans 10^-ILL_SPAN..10^ILL_SPAN


def generalised_plant() -> control.StateSpace:
    """P of the module docstring as one state-space model (states: G, W_I, W_P)."""
    g = control.ss(-np.eye(2) / 75.0, np.eye(2) / 75.0, G0, np.zeros((2, 2)))  # G0/(75 s + 1)
    wi = control.ss(-2.0 * np.eye(2), np.eye(2), -3.6 * np.eye(2), 2.0 * np.eye(2))  # 2 - 3.6/(s + 2)
    wp = control.ss(-WP_POLE * np.eye(2), np.eye(2), 0.5 * (0.1 - WP_POLE) * np.eye(2), 0.5 * np.eye(2))
    # inputs [wd; w; u] -> G input u + wd; y = G(u + wd) + w
    gin = control.ss([], [], [], np.hstack([np.eye(2), np.zeros((2, 2)), np.eye(2)]))
    wsum = np.hstack([np.zeros((2, 2)), np.eye(2), np.zeros((2, 2))])
    y = g * gin + control.ss([], [], [], wsum)
    uin = control.ss([], [], [], np.hstack([np.zeros((2, 4)), np.eye(2)]))
    p = control.ss(*_stack([wi * uin, wp * y, -y]))
    return control.minreal(p, verbose=False)


def _stack(parts):
    """Rows of systems with the same inputs, one realisation (block-diagonal states)."""
    a = _blkdiag([np.atleast_2d(s.A) if s.nstates else np.zeros((0, 0)) for s in parts])
    b = np.vstack([np.asarray(s.B).reshape(s.nstates, s.ninputs) for s in parts])
    cs = [np.asarray(s.C).reshape(s.noutputs, s.nstates) for s in parts]
    c = _blkdiag(cs)
    d = np.vstack([np.asarray(s.D) for s in parts])
    return a, b, c, d


def _blkdiag(mats):
    rows, cols = sum(m.shape[0] for m in mats), sum(m.shape[1] for m in mats)
    out, r, c = np.zeros((rows, cols)), 0, 0
    for m in mats:
        out[r:r + m.shape[0], c:c + m.shape[1]] = m
        r, c = r + m.shape[0], c + m.shape[1]
    return out


def response(sys: control.StateSpace, omega: np.ndarray) -> np.ndarray:
    a, b, c, d = (np.asarray(x, float) for x in (sys.A, sys.B, sys.C, sys.D))
    n = a.shape[0]
    return np.array([c @ np.linalg.solve(1j * w * np.eye(n) - a, b) + d for w in omega])


def dk_iteration(p: control.StateSpace):
    """A few D-K steps; the closed loop and history of the controller with the smallest peak."""
    structure = BlockStructure.from_blk(BLOCKS)
    channels = channels_of(structure)
    plant, best, history = p, None, []
    for it in range(ITERATIONS):
        k = hinf_bisection(plant, n_meas=2, n_ctrl=2, options=HinfOptions(rel_tol=1e-4)).controller
        closed = lower_lft(p, k, n_meas=2, n_ctrl=2)
        ms = response(closed, GRID)
        data = d_data(ms, channels, regularisation=1e-6)
        peak = float(np.max(data.mu))
        history.append({"iteration": it + 1, "controller_states": int(k.nstates), "grid_mu_peak": peak})
        print(f"iteration {it + 1}: K has {k.nstates} states, grid mu peak {peak:.4f}")
        if best is None or peak < best[0]:
            best = (peak, closed, k)
        fits = fit_scalings(GRID, data, ms, channels, max_order=2, tolerance=0.02)
        plant = scaled_plant(p, fits, channels)
    return best, history


def badly_scaled(closed: control.StateSpace, seed: int = 12):
    """T^-1 A T, T^-1 B, C T with T = diag(t): SCALED states (random) get log10 t_i evenly over
    [-SPAN, SPAN], every t_i a factor 1 + 0.3 U, U uniform on [0, 1) (not powers of two, so the
    float data differ from an exact rescaling)."""
    a, b, c, d = (np.asarray(x, float) for x in (closed.A, closed.B, closed.C, closed.D))
    n = a.shape[0]
    rng = np.random.default_rng(seed)
    exponents = np.zeros(n)
    exponents[rng.choice(n, SCALED, replace=False)] = np.linspace(-SPAN, SPAN, SCALED)
    t = 10.0 ** exponents * (1.0 + 0.3 * rng.random(n))
    return a * (t[None, :] / t[:, None]), b / t[:, None], c * t[None, :], d


def ill_conditioned(closed: control.StateSpace, seed: int = 12):
    """T^-1 A T, T^-1 B, C T with T = diag(t) Q, Q orthogonal (QR of a Gaussian matrix), log10 t_i
    evenly over [-ILL_SPAN, ILL_SPAN] in a random order; T^-1 from a float64 inverse."""
    a, b, c, d = (np.asarray(x, float) for x in (closed.A, closed.B, closed.C, closed.D))
    n = a.shape[0]
    rng = np.random.default_rng(seed)
    t = 10.0 ** rng.permutation(np.linspace(-ILL_SPAN, ILL_SPAN, n))
    q = np.linalg.qr(rng.standard_normal((n, n)))[0]
    tt = t[:, None] * q
    ti = np.linalg.inv(tt)
    return ti @ a @ tt, ti @ b, c @ tt, d


def problem(a, b, c, d) -> dict:
    system = {"A": a.tolist(), "B": b.tolist(), "C": c.tolist(), "D": d.tolist(), "dt": None}
    return {"schema": "robust-pi/mu-problem@1", "blocks": BLOCKS, "system": system}


def main() -> None:
    p = generalised_plant()
    (peak, closed, k), history = dk_iteration(p)
    mats = tuple(np.asarray(x, float) for x in (closed.A, closed.B, closed.C, closed.D))
    bad = badly_scaled(closed)
    (HERE / "mu_distillation_dk.json").write_text(json.dumps(problem(*mats)) + "\n")
    (HERE / "mu_distillation_dk_badly_scaled.json").write_text(json.dumps(problem(*bad)) + "\n")
    ill = ill_conditioned(closed)
    (HERE / "mu_distillation_dk_ill_conditioned.json").write_text(json.dumps(problem(*ill)) + "\n")
    meta = {
        "files": ["mu_distillation_dk.json", "mu_distillation_dk_badly_scaled.json",
                  "mu_distillation_dk_ill_conditioned.json"],
        "source": "Skogestad & Postlethwaite, Multivariable Feedback Control, 2nd ed., sec. 8.12 "
                  "(distillation column, LV model, D-K iteration for robust performance)",
        "plant": "G(s) = 1/(75 s + 1) [[87.8, -86.4], [108.2, -109.6]]",
        "uncertainty_weight": "W_I(s) = (s + 0.2)/(0.5 s + 1) per input, 1x1 complex blocks",
        "performance_weight": f"W_P(s) = (s/2 + 0.05)/(s + {WP_POLE:g}) per output (approximated integrator), "
                              "2x2 full complex performance block",
        "blocks": BLOCKS,
        "controller": "robust_pi.fullorder D-K steps (SB10FD gamma bisection, diagonal D fits of order <= 2), "
                      f"{ITERATIONS} iterations, kept the smallest grid peak",
        "controller_states": int(k.nstates),
        "closed_loop_states": int(mats[0].shape[0]),
        "dk_history": history,
        "grid_mu_peak_float64": peak,
        "badly_scaled": {
            "similarity": f"diag(t): {SCALED} random states with log10 t_i evenly over [-{SPAN:g}, {SPAN:g}], "
                          "every t_i times (1 + 0.3 U), seed 12",
            "norm_A": float(np.linalg.norm(bad[0], 2)),
            "cond_A": float(np.linalg.cond(bad[0])),
        },
        "ill_conditioned": {
            "similarity": f"diag(t) Q: log10 t_i evenly over [-{ILL_SPAN:g}, {ILL_SPAN:g}] (random order), "
                          "Q orthogonal from the QR of a Gaussian matrix, seed 12",
            "norm_A": float(np.linalg.norm(ill[0], 2)),
            "cond_A": float(np.linalg.cond(ill[0])),
        },
        "well_scaled": {"norm_A": float(np.linalg.norm(mats[0], 2)), "cond_A": float(np.linalg.cond(mats[0]))},
        "generator": "tests/data/make_distillation_dk.py",
    }
    (HERE / "mu_distillation_dk.provenance.json").write_text(json.dumps(meta, indent=1) + "\n")
    print(json.dumps(meta, indent=1))


if __name__ == "__main__":
    main()
