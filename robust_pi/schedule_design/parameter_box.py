r"""Vertex matrices whose convex hull contains the scheduled loop over the real parameter box and the gain hull.

The identified plant is an upper LFT in Δ = diag(δ_1 I_{r_1}, …, Δ_c) (robust_pi.tuning.loop); with Δ_c = 0
and a real block repeated r_i times, the closed plant, and so the loop matrix A_cl(δ, Kp, Ki) of hull.py,
is in general polynomial in δ_i (for the identified heading plant: the wheel-loop pole enters twice, so
A is quadratic in δ_pole, and the gyro-scale/efficiency parameter enters C once, so A_cl has the products
Kp·δ_k). Vertices of the box alone therefore do not bound the set.

**Structure.** For each gain pair, A_cl is interpolated on a tensor grid of Chebyshev points of degree
D_i = 2(r_i + 1) in each δ_i (the plant's matrices have degree ≤ r_i + 1 when (I − ΔD₁₁)⁻¹ is a
polynomial, and A_cl holds products of two of them), coefficients below 1e-12 of the largest are
dropped, and the polynomial is confirmed against the LFT at random points of the box (relative
error ≤ 1e-9; a rational dependence fails there and the box is reported as not covered). These are
floating-point steps: the exact check is about the vertex matrices they produce.

**Covering.** Lift each δ_i to φ_i = (δ_i, δ_i², …, δ_i^{d_i}) (d_i its degree in A_cl, at most 2 here).
A_cl is affine in each φ_i separately (multi-affine in (φ_1, …, φ_q)), and affine in (Kp, Ki) for a fixed
plant. For d_i = 1, φ_i ∈ [−1, 1]; for d_i = 2, the arc {(δ, δ²) : |δ| ≤ 1} lies in the polygon with
vertices (−1, 1), (−½, 0), (½, 0), (1, 1) (bounded by the chord θ = 1 and the tangents of θ = δ² at
δ = −1, 0, 1; a convex function lies above its tangents). A multi-affine map of a product of polytopes
takes each point to a convex combination of its values at the product of their vertices (expand one
factor at a time), so every A_cl(δ, Kp_k, Ki_k) with δ in the box and (Kp_k, Ki_k) in the hull of the
node pairs lies in the convex hull of the vertex matrices returned here. Most lifted vertices are not
plants (θ ≠ δ²): the cover is a superset, so a proof over it is conservative, never optimistic.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from robust_pi.tuning.loop import close_upper

MAX_DEGREE = 2
TANGENT_POLYGON = ((-1.0, 1.0), (-0.5, 0.0), (0.5, 0.0), (1.0, 1.0))


class NotCovered(Exception):
    """The loop's dependence on the real parameters is not a polynomial of degree ≤ 2 this module covers."""


@dataclass(frozen=True, kw_only=True)
class ParameterCover:
    names: tuple[str, ...]          # one per real block
    degrees: tuple[int, ...]        # d_i of δ_i in A_cl
    lifted: tuple[tuple[tuple[float, ...], ...], ...]  # per parameter, its polygon's vertices φ_i

    def describe(self) -> dict:
        return {"parameters": list(self.names), "degrees": list(self.degrees),
                "lifted_vertices": [[list(v) for v in vs] for vs in self.lifted],
                "plant_vertices": int(np.prod([len(vs) for vs in self.lifted]))}


def real_blocks(loop) -> list[tuple[int, str, int]]:
    """(block index, name, repetition r_i) of each real scalar block of the loop's Δ."""
    return [(i, loop.names[i], b.rows) for i, b in enumerate(loop.blocks.blocks) if b.kind == "real"]


def plant_at(loop, deltas) -> object:
    """The plant F_u(lft, Δ) with the real blocks at ``deltas`` and every other block 0."""
    values, it = [], iter(deltas)
    for b in loop.blocks.blocks:
        values.append(float(next(it)) if b.kind == "real" else (0.0 if b.kind == "complex" else np.zeros((b.rows, b.cols))))
    return close_upper(loop.lft, loop.blocks.assemble_delta(values).real)


def _chebyshev(degree: int) -> np.ndarray:
    return np.cos(np.pi * (np.arange(degree + 1) + 0.5) / (degree + 1))


def loop_polynomial(matrix_at, bounds: tuple[int, ...]) -> dict[tuple[int, ...], np.ndarray]:
    """Monomial coefficients {exponents: matrix} of ``matrix_at(δ)``, a polynomial of degree ≤ bounds[i] in δ_i."""
    grids = [_chebyshev(d) for d in bounds]
    inverses = [np.linalg.inv(np.vander(g, len(g), increasing=True)) for g in grids]
    values = np.array([matrix_at(point) for point in itertools.product(*grids)])
    coeffs = values.reshape(*(len(g) for g in grids), *values.shape[1:])
    for axis, inv in enumerate(inverses):
        coeffs = np.moveaxis(np.tensordot(inv, coeffs, axes=([1], [axis])), 0, axis)
    scale = float(np.max(np.abs(values)))
    return {e: coeffs[e] for e in itertools.product(*(range(d + 1) for d in bounds))
            if np.max(np.abs(coeffs[e])) > 1e-12 * scale}


def evaluate(poly: dict, phis) -> np.ndarray:
    """Σ_m c_m Π_i φ_i[m_i] with φ_i[0] = 1: the polynomial at a point, or at a lifted vertex."""
    return sum(c * np.prod([1.0 if k == 0 else phi[k - 1] for k, phi in zip(e, phis)]) for e, c in poly.items())


def confirm(poly: dict, matrix_at, n_params: int, seed: int = 0) -> None:
    """NotCovered unless the polynomial reproduces ``matrix_at`` at random points of the box."""
    rng = np.random.default_rng(seed)
    for _ in range(6):
        delta = rng.uniform(-1.0, 1.0, n_params)
        direct = matrix_at(delta)
        top = max((max(e) for e in poly), default=0)
        model = evaluate(poly, [tuple(d ** k for k in range(1, top + 1)) for d in delta])
        if np.max(np.abs(model - direct)) > 1e-9 * max(1.0, float(np.max(np.abs(direct)))):
            raise NotCovered("the loop matrix is not a polynomial of the assumed degree in the real parameters "
                             "(rational dependence): the parameter box is not covered by vertices")


def lifted_polygon(degree: int) -> tuple[tuple[float, ...], ...]:
    if degree == 0:
        return ((),)
    if degree == 1:
        return ((-1.0,), (1.0,))
    if degree == 2:
        return TANGENT_POLYGON
    raise NotCovered(f"a real parameter enters the loop matrix with degree {degree} > {MAX_DEGREE}")


def box_vertices(loop, loop_matrix, pairs) -> tuple[ParameterCover, list[list[np.ndarray]]]:
    """The cover and the vertex matrices [plant vertex][gain pair] of the module docstring.

    ``loop_matrix(plant, kp, ki)`` is A_cl (affine in kp, ki for a fixed plant)."""
    blocks = real_blocks(loop)
    bounds = tuple(2 * (r + 1) for _, _, r in blocks)
    polys = []
    for kp, ki in pairs:
        at = lambda d, kp=kp, ki=ki: loop_matrix(plant_at(loop, d), kp, ki)  # noqa: E731
        poly = loop_polynomial(at, bounds)
        confirm(poly, at, len(blocks))
        polys.append(poly)
    degrees = tuple(max((e[i] for p in polys for e in p), default=0) for i in range(len(blocks)))
    lifted = tuple(lifted_polygon(d) for d in degrees)
    cover = ParameterCover(names=tuple(name for _, name, _ in blocks), degrees=degrees, lifted=lifted)
    vertices = [[evaluate(p, phis) for p in polys] for phis in itertools.product(*lifted)]
    return cover, vertices
