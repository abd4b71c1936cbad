"""Solve one certificate piece: the KYP (every frequency) or GKYP (one interval) LMI, rounded.

A ``PieceSolver`` builds the problem (kyp.py) for the piece's power-of-two block scaling of M
(io_scaling.py, from Osborne balancing of M at frequencies of the piece), in balanced coordinates of
the scaled system (balance.py), caches it per scaling, and re-solves it for each interval and level
beta (cvxpy Parameters). A piece is accepted when the
solve ends with status optimal and slack t <= -eps (normalisation D >= I); its multipliers are
mapped back to the certificate's coordinates and scaling and each entry rounded to ``bits`` significant bits,
a dyadic rational that JSON stores exactly. Whether the rounded piece is valid is decided only by
the exact checker.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from robust_pi.certificate.solve.balance import Coordinates, balancing_coordinates
from robust_pi.certificate.check.exact import round_significant, to_fmpq
from robust_pi.certificate.solve.io_scaling import IoScaling, osborne_scaling
from robust_pi.certificate.solve.kyp import KypOptions, KypProblem, KypScalings, build_kyp_problem
from robust_pi.certificate.model import ALL, Piece, System
from robust_pi.certificate.solve.pointwise import frequency_response
from robust_pi.mu.blocks import BlockStructure
from robust_pi.certificate.check.regions import continuous_psi, discrete_arc, discrete_psi
from robust_pi.errors import NegativeVerdict, NumericalFailure


#: A built problem is reused for a piece whose Osborne exponents differ by at most this per block
#: (a factor 4 in the block's channel scaling; the scaling only conditions the solve).
NEARBY_EXPONENT = 2


@dataclass(frozen=True, kw_only=True)
class ScaledProblems:
    """The complex and real-form problems for one block scaling, in balanced coordinates."""

    problem: KypProblem
    real_problem: KypProblem
    coords: Coordinates
    scaling: IoScaling


@dataclass(frozen=True, kw_only=True)
class PieceSolver:
    system: System
    structure: BlockStructure
    dt: float | None
    eps: float
    bits: int
    options: KypOptions = KypOptions()
    scale_io: bool = True
    cache: dict = field(default_factory=dict)
    compiled: set = field(default_factory=set)     # (exponents, real form) already solved once (compiled)

    def problems_for(self, interval) -> ScaledProblems:
        """Built problems for the scaling of this piece (cached per exponent tuple)."""
        return self.problems_for_scaling(self.scaling_for(interval))

    def problems_for_scaling(self, scaling: IoScaling) -> ScaledProblems:
        if scaling.exponents not in self.cache:
            s = self.system
            B, C, D = scaling.system(s.B, s.C, s.D, self.structure)
            coords = balancing_coordinates(s.A, B, C, discrete=self.dt is not None)
            balanced = (*coords.system(s.A, B, C), D, self.structure)
            built = [build_kyp_problem(*balanced, discrete=self.dt is not None, real=real, options=self.options)
                     for real in (False, True)]
            self.cache[scaling.exponents] = ScaledProblems(problem=built[0], real_problem=built[1], coords=coords,
                                                           scaling=scaling)
        return self.cache[scaling.exponents]

    def nearby(self, scaling: IoScaling, real: bool) -> ScaledProblems | None:
        """A built problem whose exponents differ from ``scaling``'s by at most NEARBY_EXPONENT each,
        or None: preferably one whose ``real`` (or complex) form is already compiled, then the closest.
        Building and compiling (cvxpy's DPP compile, per form) costs ~10x a re-solve."""
        close = [((key, real) not in self.compiled, max(abs(a - b) for a, b in zip(key, scaling.exponents)), key)
                 for key in self.cache]
        close = [c for c in close if c[1] <= NEARBY_EXPONENT]
        return self.cache[min(close)[2]] if close else None

    def scaling_for(self, interval) -> IoScaling:
        """Osborne exponents averaged over frequencies of the piece (io_scaling.py)."""
        if not self.scale_io:
            return IoScaling(exponents=tuple(0 for _ in self.structure.blocks))
        return osborne_scaling([frequency_response(self.system.A, self.system.B, self.system.C, self.system.D, w, self.dt)
                                for w in sample_frequencies(interval, self.system.A, self.dt)], self.structure)

    def solve(self, interval, beta: float, *, retry_own: bool = True) -> Piece:
        """The rounded piece for ``interval`` ("all" or (lo, hi)); NegativeVerdict if t > -eps.

        A problem already built for a nearby block scaling (``nearby``) is tried first. If the solver
        fails on it, the piece's own scaling is built and solved; if it solves but does not certify,
        so does ``retry_own`` (set it False when the caller will split the piece anyway: building
        costs ~10x a solve, and the halves are tried again)."""
        scaling = self.scaling_for(interval)
        near = None if scaling.exponents in self.cache else self.nearby(scaling, self._region(interval)[0])
        if near is not None:
            try:
                scalings, arc = self._scalings(near, interval, beta)
                if scalings.slack <= -self.eps:
                    return self._rounded(near, scalings, interval, arc)
                if not retry_own:
                    raise self._negative(interval, beta, scalings.slack)
            except NumericalFailure:
                pass
        built = self.problems_for_scaling(scaling)
        scalings, arc = self._scalings(built, interval, beta)
        if scalings.slack > -self.eps:
            raise self._negative(interval, beta, scalings.slack)
        return self._rounded(built, scalings, interval, arc)

    def _negative(self, interval, beta: float, slack: float) -> NegativeVerdict:
        where = "every frequency" if interval == ALL else f"interval {list(interval)} rad/s"
        return NegativeVerdict(f"cannot certify mu < {beta:.6g} on {where} with constant D, G: "
                               f"best LMI slack t = {slack:.3g} (needs <= -{self.eps:g})")

    def _region(self, interval) -> tuple[bool, tuple[float, ...] | None, tuple[float, float, float] | None]:
        """(real form?, Psi values, discrete arc) of a piece; "all" (Psi = 0) uses the real form."""
        if interval == ALL:
            return True, None, None
        lo, hi = interval
        arc = None
        if self.dt is None:
            psi = continuous_psi(to_fmpq(lo), None if hi is None else to_fmpq(hi))
        else:
            arc = discrete_arc(lo * self.dt, np.pi if hi is None else hi * self.dt)
            psi = discrete_psi(*(to_fmpq(x) for x in arc))
        values = tuple(float(x) for x in psi)
        return values[2] == 0, values, arc       # real Psi: the real form (kyp.py)

    def _scalings(self, built: ScaledProblems, interval, beta: float) -> tuple[KypScalings, tuple[float, float, float] | None]:
        real, values, arc = self._region(interval)
        self.compiled.add((built.scaling.exponents, real))
        return (built.real_problem if real else built.problem).solve(beta, values), arc

    def _rounded(self, built: ScaledProblems, s: KypScalings, interval, arc) -> Piece:
        """Multipliers back in the certificate's coordinates and scaling (D_i, G_i times 4^k_i), rounded."""
        pull, bits = built.coords.pull_back, self.bits
        d_blocks = built.scaling.unscale(s.d_blocks, self.structure)
        g_blocks = built.scaling.unscale(s.g_blocks, self.structure)
        return Piece(interval=interval if interval == ALL else (float(interval[0]), _opt(interval[1])),
                     d_blocks=tuple(round_hermitian(d, bits) for d in d_blocks),
                     g_blocks=tuple(None if g is None else round_hermitian(g, bits) for g in g_blocks),
                     P=round_hermitian(pull(s.P), bits), Q=None if s.Q is None else round_hermitian(pull(_clip_psd(s.Q)), bits),
                     arc=arc, slack=s.slack)


def sample_frequencies(interval, A: np.ndarray, dt: float | None) -> list[float]:
    """A few frequencies of a piece: its ends and middle (Nyquist for an open discrete end; for an
    open continuous end ten times lo; for [0, hi] a quarter, half and all of hi); for "all", a log
    grid over the modes' range."""
    if interval == ALL:
        mags = np.abs(np.log(np.abs(np.linalg.eigvals(A))) / dt) if dt is not None else np.abs(np.linalg.eigvals(A))
        mags = mags[np.isfinite(mags) & (mags > 0)]
        top = np.pi / dt if dt is not None else 10.0 * (mags.max() if mags.size else 1.0)
        low = 0.1 * (mags.min() if mags.size else 1.0)
        return [float(w) for w in np.geomspace(min(low, top / 10), top, 7)]
    lo, hi = interval
    hi = (np.pi / dt if dt is not None else 10.0 * max(lo, 1.0)) if hi is None else hi
    if lo == 0:   # not 0 itself: with integral action blocks of M(1) vanish and Osborne's factors diverge
        return [0.25 * hi, 0.5 * hi, float(hi)]
    return [float(lo), 0.5 * (lo + hi), float(hi)]


def _opt(value) -> float | None:
    return None if value is None else float(value)


def round_hermitian(matrix: np.ndarray, bits: int) -> np.ndarray:
    """Hermitian part, each entry rounded to ``bits`` significant bits (stays exactly Hermitian:
    rounding is odd-symmetric, so Re stays symmetric and Im antisymmetric)."""
    h = 0.5 * (matrix + matrix.conj().T)
    return round_significant(h.real, bits) + 1j * round_significant(h.imag, bits)


def _clip_psd(Q: np.ndarray, floor: float = 1e-9) -> np.ndarray:
    """Q with eigenvalues raised to at least floor * max(eig): Q >= 0 survives rounding (the exact
    check re-proves Q >= 0 and the LMI with the changed Q, so this costs nothing in rigour)."""
    w, V = np.linalg.eigh(0.5 * (Q + Q.conj().T))
    top = max(float(w.max()), 1e-300)
    return (V * np.maximum(w, floor * top)) @ V.conj().T
