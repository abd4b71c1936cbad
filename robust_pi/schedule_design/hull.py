r"""Quadratic stability of the scheduled loop over the convex hull of the table's gains (time-varying gains).

The run-time law (docs/math.md §schedules) is the incremental PI with the gains of step k,

    u_k = u_{k-1} − [Kp_k (e_k − e_{k−1}) + Ki_k T e_k]        (sign: K(z) = −(Kp + Ki T z/(z − 1)))

so with state ξ_k = [x_k; u_{k−1}; e_{k−1}] and a strictly proper plant x_{k+1} = A x_k + B u_k, e_k = C x_k,
the loop is ξ_{k+1} = A_cl(Kp_k, Ki_k) ξ_k with A_cl affine in (Kp_k, Ki_k). Whatever rule picks the gains
(here |e_y| and |Δe_y| through the bilinear table), they stay in the convex hull of the node pairs, so a
common P > 0 with A_cl(v)ᵀ P A_cl(v) − P < 0 at every node pair v proves the loop stable under arbitrarily
fast gain changes (Boyd et al., *LMIs in System and Control Theory*, 1994, §5.1; the distinct node pairs are
used as vertices, a superset of the hull's). Found by robust_pi.certificate.solve.quadratic.common_lyapunov and
re-proven exactly (robust_pi.certificate.check.quadratic).

Scope, stated in the result: it is about the plants given (the nominal identified plant, and where it can be
found the parameter-box corners too, each closed with Δ_c = 0), not about the identified uncertain set (its
real parameters enter by an LFT, not affinely, and the unmodelled-dynamics block is not covered), and not
about the clamp, saturation or traction limit.
"""

from __future__ import annotations

import numpy as np

from robust_pi.errors import NegativeVerdict, NumericalFailure


def incremental_loop_matrix(plant, kp: float, ki: float, period: float) -> np.ndarray:
    """A_cl(Kp, Ki) of the module docstring for a strictly proper discrete SISO plant (u → e)."""
    A, B, C, D = (np.asarray(x, dtype=float) for x in (plant.A, plant.B, plant.C, plant.D))
    if np.any(D != 0):
        raise ValueError("the incremental loop matrix needs a strictly proper plant (D = 0)")
    n = A.shape[0]
    u = np.hstack([-(kp + ki * period) * C, np.ones((1, 1)), kp * np.ones((1, 1))])   # u_k in terms of ξ_k
    return np.vstack([np.hstack([A, np.zeros((n, 2))]) + B @ u, u, np.hstack([C, np.zeros((1, 2))])])


def hull_attempt(plants, pairs, period: float) -> dict:
    """Try one common Lyapunov matrix for every plant at every gain pair; plain data of the outcome."""
    from robust_pi.certificate.solve.quadratic import common_lyapunov

    vertices = [incremental_loop_matrix(p, kp, ki, period) for p in plants for kp, ki in pairs]
    try:
        P = common_lyapunov(vertices, discrete=True)
    except (NegativeVerdict, NumericalFailure) as exc:
        return {"proven": False, "reason": str(exc), "lyapunov_matrix": None}
    return {"proven": True, "reason": "common P found and re-proven exactly", "lyapunov_matrix": P.tolist()}


#: Why the corners are not tried after the nominal plant alone failed: their inequalities include the nominal's.
IMPLIED = ("not attempted: these vertices include the nominal plant's, for which no common P was found, and a P for "
           "all of them would be one for the nominal plant alone")


def hull_certificate(loop, kp: np.ndarray, ki: np.ndarray) -> dict:
    """Quadratic stability over the hull of the distinct node pairs: the nominal plant alone, then with the corners.

    The second LMI holds the first's inequalities and more, so it is solved only when the first is: a common P
    for the nominal and the corner plants is also one for the nominal plant alone (``IMPLIED``)."""
    pairs = sorted({(float(a), float(b)) for a, b in zip(np.ravel(kp), np.ravel(ki))})
    out = {"law": "incremental PI with time-varying gains, state [x; u_prev; e_prev]", "gain_pairs": [list(p) for p in pairs],
           "attempts": []}
    for name, plants in (("nominal identified plant (δ = 0, Δ_c = 0)", [loop.nominal]),
                         ("nominal and every parameter-box corner (Δ_c = 0)", [loop.nominal, *loop.corners])):
        if out["attempts"] and not out["attempts"][-1]["proven"]:
            out["attempts"].append({"plants": name, "proven": False, "reason": IMPLIED, "lyapunov_matrix": None})
            continue
        out["attempts"].append({"plants": name, **hull_attempt(plants, pairs, loop.period)})
    return out


def hull_words(hull: dict) -> str:
    """One sentence on what the hull attempt proved."""
    proven = [a["plants"] for a in hull["attempts"] if a["proven"]]
    if not proven:
        return ("no common quadratic Lyapunov function was found over the hull of the table's gains, not even for "
                "the nominal plant: nothing is proven while the gains move")
    return (f"quadratic stability under arbitrarily fast gain changes within the hull of the table's gains is proven "
            f"(exact re-check) for: {proven[-1]}; not for the identified uncertain set, nor with the clamp, "
            f"saturation or traction limit")
