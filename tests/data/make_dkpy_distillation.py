"""Record the closed loop of dkpy's own distillation-column D-K example as a `robust-pi mu` case.

NOT run by the test suite, and it needs dkpy (PyPI ``dkpy``, an open-source D-K iteration
package; not a dependency of robust-pi). Install it in a separate virtual environment, e.g.
``python -m venv --system-site-packages VENV && VENV/bin/pip install --no-deps dkpy==0.1.9``,
then from the repository root: ``VENV/bin/python tests/data/make_dkpy_distillation.py``.

It runs the example of dkpy's ``DkIterFixedOrder`` docstring (its
``examples/1_example_dk_iter_fixed_order.py``): the generalised plant ``example_skogestad2006_p325``
(Skogestad & Postlethwaite, Multivariable Feedback Control, 2nd ed., Table 8.1: the same LV
distillation column, W_I and W_P as tests/data/make_distillation_dk.py), H-inf synthesis by
SLICOT, mu upper bound by LMI bisection, D-scales fitted with order 4, three D-K iterations,
61 frequencies in [1e-3, 1e3] rad/s, blocks two 1x1 and one 2x2 full complex. Only dkpy's
output is kept, never its code:

* ``mu_dkpy_distillation.json``: mu-problem@1 (docs/formats.md) of the closed loop N exactly
  as dkpy returns it (A, B, C, D as float64, written by ``repr`` so they read back bit for bit);
* ``mu_dkpy_distillation.provenance.json``: dkpy's version, the example, the iterations, ||A||_2,
  cond(A) and the mu dkpy reports (its grid mu peak, an upper bound on its own grid).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

HERE = Path(__file__).parent
BLOCKS = [[1, 1], [1, 1], [2, 2]]
ITERATIONS = 3
FIT_ORDER = 4
OMEGA = np.logspace(-3, 3, 61)


def run_example():
    """(K, N, mu, D-fit history) of dkpy's fixed-order D-K example, as dkpy returns them."""
    import dkpy

    eg = dkpy.example_skogestad2006_p325()
    dk_iter = dkpy.DkIterFixedOrder(
        controller_synthesis=dkpy.HinfSynSlicot(),
        structured_singular_value=dkpy.SsvLmiBisection(),
        d_scale_fit=dkpy.DScaleFitSlicot(),
        n_iterations=ITERATIONS,
        fit_order=FIT_ORDER,
    )
    structure = [dkpy.ComplexFullBlock(1, 1), dkpy.ComplexFullBlock(1, 1), dkpy.ComplexFullBlock(2, 2)]
    k, n, mu, fits, _ = dk_iter.synthesize(eg["P"], eg["n_y"], eg["n_u"], OMEGA, structure)
    return k, n, mu, fits


def main() -> None:
    import dkpy  # noqa: F401  (fail early, with its own message, when it is missing)
    from importlib.metadata import version

    k, n, mu, fits = run_example()
    a, b, c, d = (np.asarray(x, dtype=np.float64) for x in (n.A, n.B, n.C, n.D))
    system = {"A": a.tolist(), "B": b.tolist(), "C": c.tolist(), "D": d.tolist(), "dt": None}
    doc = {"schema": "robust-pi/mu-problem@1", "blocks": BLOCKS, "system": system}
    text = json.dumps(doc) + "\n"  # json writes floats by repr: a float64 round-trip
    back = json.loads(text)["system"]
    for key, mat in zip("ABCD", (a, b, c, d)):
        assert np.array_equal(np.array(back[key], dtype=np.float64), mat), key
    (HERE / "mu_dkpy_distillation.json").write_text(text)
    meta = {
        "file": "mu_dkpy_distillation.json",
        "tool": "dkpy (PyPI), an open-source D-K iteration package",
        "dkpy_version": version("dkpy"),
        "example": "dkpy.example_skogestad2006_p325 with DkIterFixedOrder(HinfSynSlicot, SsvLmiBisection, "
                   f"DScaleFitSlicot, n_iterations={ITERATIONS}, fit_order={FIT_ORDER}), "
                   "omega = logspace(-3, 3, 61), blocks ComplexFullBlock(1,1), (1,1), (2,2)",
        "source": "Skogestad & Postlethwaite, Multivariable Feedback Control, 2nd ed., Table 8.1 (p. 325)",
        "iterations": ITERATIONS,
        "blocks": BLOCKS,
        "controller_states": int(k.nstates),
        "closed_loop_states": int(a.shape[0]),
        "norm_A": float(np.linalg.norm(a, 2)),
        "cond_A": float(np.linalg.cond(a)),
        "dkpy_mu": float(mu),
        "dkpy_mu_meaning": "the peak over dkpy's 61-point grid of its LMI-bisection mu upper bound",
        "generator": "tests/data/make_dkpy_distillation.py",
    }
    meta["dkpy_grid_mu_peaks"] = [float(np.max(r.mu_omega)) for r in fits] + [float(mu)]
    meta["dkpy_grid_mu_peaks_meaning"] = ("grid peak of dkpy's mu upper bound for the initial controller and "
                                          "after each of the D-K iterations (the last is dkpy_mu)")
    (HERE / "mu_dkpy_distillation.provenance.json").write_text(json.dumps(meta, indent=1) + "\n")
    print(json.dumps(meta, indent=1))


if __name__ == "__main__":
    main()
