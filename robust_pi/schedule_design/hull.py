r"""Quadratic stability of the scheduled loop over the convex hull of the table's gains (time-varying gains).

The run-time law (docs/math.md §schedules) is the incremental PI with the gains of step k,

    u_k = u_{k-1} − [Kp_k (e_k − e_{k−1}) + Ki_k T e_k]        (sign: K(z) = −(Kp + Ki T z/(z − 1)))

so with state ξ_k = [x_k; u_{k−1}; e_{k−1}] and a strictly proper plant x_{k+1} = A x_k + B u_k, e_k = C x_k,
the loop is ξ_{k+1} = A_cl(Kp_k, Ki_k) ξ_k with A_cl affine in (Kp_k, Ki_k). Whatever rule picks the gains
(here |e_y| and |Δe_y| through the bilinear table), they stay in the convex hull of the node pairs, so a
common P > 0 with A_cl(v)ᵀ P A_cl(v) − P < 0 at every node pair v proves the loop stable under arbitrarily
fast gain changes (Boyd et al., *LMIs in System and Control Theory*, 1994, §5.1; the node pairs that are
vertices of their convex hull are the gain vertices). Found by robust_pi.certificate.solve.quadratic.common_lyapunov and
re-proven exactly (robust_pi.certificate.check.quadratic).

Two attempts, each a claim of its own: (1) the nominal identified plant (δ = 0, Δ_c = 0); (2) every plant
of the identified **real-parameter box** (|δ_i| ≤ 1, Δ_c = 0): A_cl is polynomial in δ (quadratic in a
repeated block) and multi-affine after lifting, so the vertex matrices of parameter_box.py (lifted
parameter polygons × node pairs) contain every A_cl(δ, Kp_k, Ki_k) in their hull, and one common P over
them proves stability for every constant plant of the box under arbitrarily fast gain changes. The
LMI is solved with coordinate conditioning (robust_pi.certificate.solve.quadratic_discrete). Neither
covers the unmodelled-dynamics (complex) block Δ_c, the clamp, the saturation or the traction limit.

When the common P of (2) is not found, the entry says why: which lifted plant vertices have no quadratic
Lyapunov function over the gain hull even alone (then no parameter-dependent P can help at those plants
either: a P(δ) must be one at each plant), and, at the box's physical corners, a gain sequence dwelling a
steps at one node pair and b at another whose period matrix has spectral radius > 1 (floating point),
which shows the switched loop is unstable there and nothing can be proven. When neither is found, a
parameter-dependent P(δ) = Σ w_v P_v is tried (the plant is constant, only the gains move; extended LMI
of de Oliveira, Bernussou & Geromel 1999, robust_pi.certificate.check.extended states what it proves).
"""

from __future__ import annotations

import numpy as np

from robust_pi.errors import NegativeVerdict, NumericalFailure
from robust_pi.schedule_design.parameter_box import NotCovered, box_vertices, plant_at, real_blocks

NOMINAL = "nominal identified plant (δ = 0, Δ_c = 0)"
BOX = "every plant of the identified real-parameter box (|δ| ≤ 1, Δ_c = 0)"
COMMON = "common P"
PARAMETER_DEPENDENT = "parameter-dependent P(δ) = Σ w_v P_v (extended LMI, one slack G)"
DWELLS = (1, 2, 3, 4, 6, 8, 12, 16, 20, 24, 32, 48, 64, 96, 128, 192, 256, 384, 512)


def incremental_loop_matrix(plant, kp: float, ki: float, period: float) -> np.ndarray:
    """A_cl(Kp, Ki) of the module docstring for a strictly proper discrete SISO plant (u → e)."""
    A, B, C, D = (np.asarray(x, dtype=float) for x in (plant.A, plant.B, plant.C, plant.D))
    if np.any(D != 0):
        raise ValueError("the incremental loop matrix needs a strictly proper plant (D = 0)")
    n = A.shape[0]
    u = np.hstack([-(kp + ki * period) * C, np.ones((1, 1)), kp * np.ones((1, 1))])   # u_k in terms of ξ_k
    return np.vstack([np.hstack([A, np.zeros((n, 2))]) + B @ u, u, np.hstack([C, np.zeros((1, 2))])])


def hull_attempt(vertices, *, start=None) -> dict:
    """Try one common Lyapunov matrix for the vertex matrices; plain data of the outcome (with the
    vertex matrices, so that robust_pi.certificate.check.quadratic re-checks the entry on its own)."""
    from robust_pi.certificate.solve.quadratic import common_lyapunov

    try:
        P = common_lyapunov(vertices, discrete=True, start=start)
    except (NegativeVerdict, NumericalFailure) as exc:
        return {"proven": False, "reason": str(exc), "lyapunov_matrix": None}
    return {"proven": True, "reason": "common P found and re-proven exactly", "lyapunov_matrix": P.tolist(),
            "vertex_matrices": [np.asarray(v).tolist() for v in vertices]}


def extended_attempt(rows, *, start=None) -> dict:
    """Try a parameter-dependent P(δ) (one P_v per plant vertex, one G; robust_pi.certificate.check.extended)."""
    from robust_pi.certificate.solve.extended import extended_lyapunov

    try:
        Ps, G = extended_lyapunov(rows, start=start)
    except (NegativeVerdict, NumericalFailure) as exc:
        return {"tried": True, "proven": False, "reason": str(exc)}
    return {"tried": True, "proven": True, "reason": "P_v and G found and re-proven exactly",
            "lyapunov_matrices": [P.tolist() for P in Ps], "slack_matrix": G.tolist(),
            "vertex_matrices": [[np.asarray(A).tolist() for A in row] for row in rows]}


def recheck(attempt: dict) -> bool:
    """The exact, solver-free re-check of a proven attempt from its own data (common P, or P_v and G)."""
    from robust_pi.certificate.check.extended import prove_extended_stability
    from robust_pi.certificate.check.quadratic import prove_quadratic_stability

    if not attempt.get("proven"):
        return False
    if attempt.get("method") == PARAMETER_DEPENDENT:
        ext = attempt["parameter_dependent"]
        return prove_extended_stability([[np.array(A, dtype=float) for A in row] for row in ext["vertex_matrices"]],
                                        [np.array(P, dtype=float) for P in ext["lyapunov_matrices"]],
                                        np.array(ext["slack_matrix"], dtype=float)).valid
    return prove_quadratic_stability([np.array(v, dtype=float) for v in attempt["vertex_matrices"]],
                                     np.array(attempt["lyapunov_matrix"], dtype=float), discrete=True).valid


def unstable_switching(plant, pairs, period: float) -> dict | None:
    """A dwell sequence (a steps at one pair, b at another) whose period matrix has spectral radius > 1, or None."""
    mats = [incremental_loop_matrix(plant, kp, ki, period) for kp, ki in pairs]
    powers = {(i, k): np.linalg.matrix_power(m, k) for i, m in enumerate(mats) for k in DWELLS}
    best = None
    for i, j in ((i, j) for i in range(len(mats)) for j in range(len(mats)) if i < j):
        for a in DWELLS:
            for b in DWELLS:
                rho = float(np.max(np.abs(np.linalg.eigvals(powers[i, a] @ powers[j, b]))))
                if rho > 1.0 and (best is None or rho ** (1 / (a + b)) > best["rate_per_step"]):
                    best = {"pairs": [list(pairs[i]), list(pairs[j])], "dwell": [a, b], "spectral_radius": rho,
                            "rate_per_step": rho ** (1 / (a + b))}
    return best


def box_diagnosis(loop, cover, vertices, pairs, start=None) -> dict:
    """Why the box attempt failed: plant vertices for which no Lyapunov matrix was found alone (with the
    solver's reason: "infeasible" is Clarabel's verdict, other statuses are numerical); unstable switching at corners."""
    import itertools

    lifted = list(itertools.product(*cover.lifted))
    alone = [{"lifted_vertex": [list(p) for p in phis], "reason": a["reason"]}
             for phis, row in zip(lifted, vertices) if not (a := hull_attempt(row, start=start))["proven"]]
    corners = []
    for signs in itertools.product((-1.0, 1.0), repeat=len(cover.names)):
        found = unstable_switching(plant_at(loop, signs), pairs, loop.period)
        if found is not None:
            corners.append({"delta": list(signs), **found})
    return {"vertices_without_lyapunov_alone": alone, "unstable_switching_at_corners": corners}


def box_attempt(loop, pairs, start) -> dict:
    """Attempt (2) of the module docstring, with its cover and, if it fails, the diagnosis."""
    law = lambda p, kp, ki: incremental_loop_matrix(p, kp, ki, loop.period)  # noqa: E731
    if not real_blocks(loop):
        return {"plants": BOX, "proven": False, "reason": "the identified set has no real parameters",
                "lyapunov_matrix": None}
    try:
        cover, vertices = box_vertices(loop, law, pairs)
    except NotCovered as exc:
        return {"plants": BOX, "proven": False, "reason": str(exc), "lyapunov_matrix": None}
    if start is not None and np.shape(start) != np.shape(vertices[0][0]):
        start = None        # the nominal realisation has other states than the uncertain loop (an LFT whose δ = 0 is another model)
    out = {"plants": BOX, "cover": cover.describe(), "method": COMMON,
           **hull_attempt([v for row in vertices for v in row], start=start)}
    if out["proven"]:
        return out
    out["diagnosis"] = diag = box_diagnosis(loop, cover, vertices, pairs, start)
    if diag["vertices_without_lyapunov_alone"] or diag["unstable_switching_at_corners"]:
        out["parameter_dependent"] = {"tried": False, "proven": False, "reason": (
            "not tried: a parameter-dependent P(δ) must be a quadratic Lyapunov function over the gain hull at "
            "each single plant, and the diagnosis shows plants where none was found or the switched loop is unstable")}
        return out
    out["parameter_dependent"] = ext = extended_attempt(vertices, start=start)
    if ext["proven"]:
        out.update(proven=True, method=PARAMETER_DEPENDENT,
                   reason=f"no common P ({out['reason']}); a parameter-dependent P(δ) found and re-proven exactly")
    return out


def extreme_pairs(pairs: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """The node pairs that are vertices of their convex hull (the others are redundant LMIs): A_cl is affine
    in (Kp, Ki), so the hull's vertices carry the whole hull."""
    import scipy.spatial

    if len(pairs) <= 2:
        return list(pairs)
    try:
        return sorted(pairs[i] for i in scipy.spatial.ConvexHull(np.array(pairs)).vertices)
    except scipy.spatial.QhullError:        # all on one line: its two ends
        return sorted({min(pairs), max(pairs)})


def hull_certificate(loop, kp: np.ndarray, ki: np.ndarray) -> dict:
    """Quadratic stability over the hull of the distinct node pairs: the nominal plant, then the real-parameter box."""
    distinct = sorted({(float(a), float(b)) for a, b in zip(np.ravel(kp), np.ravel(ki))})
    pairs = extreme_pairs(distinct)
    out = {"law": "incremental PI with time-varying gains, state [x; u_prev; e_prev]",
           "gain_pairs": [list(p) for p in distinct], "hull_vertices": [list(p) for p in pairs], "attempts": []}
    nominal = {"plants": NOMINAL,
               **hull_attempt([incremental_loop_matrix(loop.nominal, a, b, loop.period) for a, b in pairs])}
    start = None if not nominal["proven"] else np.array(nominal["lyapunov_matrix"])
    out["attempts"] = [nominal, box_attempt(loop, pairs, start)]
    return out


def hull_words(hull: dict) -> str:
    """One sentence on what the hull attempts proved."""
    proven = [a["plants"] for a in hull["attempts"] if a["proven"]]
    box = hull["attempts"][-1]
    if not proven:
        return ("no common quadratic Lyapunov function was found over the hull of the table's gains, not even for "
                f"the nominal plant: nothing is proven while the gains move (parameter box: {_box_reason(box)})")
    how = " with a parameter-dependent Lyapunov matrix" if box.get("method") == PARAMETER_DEPENDENT else ""
    tail = (f"{how}; not for the unmodelled-dynamics block Δ_c, nor with the clamp, saturation or traction limit"
            if box["proven"] else
            f"NOT for the identified real-parameter box ({_box_reason(box)}), nor for the unmodelled-dynamics block "
            f"Δ_c, nor with the clamp, saturation or traction limit")
    tail = tail if box["proven"] else f"; {tail}"
    return (f"stability under arbitrarily fast gain changes within the hull of the table's gains is proven "
            f"(Lyapunov function, exact re-check) for: {proven[-1]}{tail}")


def _box_reason(box: dict) -> str:
    diag = box.get("diagnosis") or {}
    if diag.get("unstable_switching_at_corners"):
        c = max(diag["unstable_switching_at_corners"], key=lambda c: c["rate_per_step"])
        return (f"at the corner δ = {c['delta']} switching between {c['pairs'][0]} and {c['pairs'][1]} "
                f"every {c['dwell'][0]} and {c['dwell'][1]} steps is unstable (spectral radius {c['spectral_radius']:.4g})")
    if diag.get("vertices_without_lyapunov_alone"):
        alone = diag["vertices_without_lyapunov_alone"]
        infeasible = sum("infeasible (" in a["reason"] for a in alone)
        return (f"for {len(alone)} of {box['cover']['plant_vertices']} lifted plant vertices no Lyapunov matrix over "
                f"the gain hull was found even alone, {infeasible} of them declared infeasible by the solver")
    return box["reason"]
