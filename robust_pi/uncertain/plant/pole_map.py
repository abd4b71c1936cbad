"""A rational map of the discrete wheel-loop pole that never reaches z = 1: no controller-independent mu floor.

The discrete heading plant (discrete.py) normalises the ZOH pole linearly, a = a0 + s phi, |phi| <= 1
for a in [a_lo, a_hi]. Scaling that set by 1/beta (what mu measures) moves the pole to 1 at
phi* = (1 - a0)/s. At z = 1 the incremental PI's integral action makes the closed loop's response
from the pole channel equal the plant's own: the characteristic polynomial of the heading loop at
z = 1 is Ki Tc k Tc (1 - a) for every PI (z_a1 = e = x_lag - v, and x_lag = (1 - a0) v + a0 x_lag +
s w_a1 at DC gives e = s/(1 - a0) w_a1), so mu at omega = 0 is at least s/(1 - a0) = 1/phi* for any
controller. On the covering set (a 0.32-0.97) that is 0.918, measured equal to the grid upper bound at
DC for four PIs (benchmarks/README.md "outcome: covering set, the verified mu"). It is a property of
the parameterisation, not of the set: the pole a = 1 (tau = infinity) is not in the set at all.

Here phi is itself a rational function of a new normalised real delta,

    x(delta) = x0 + xs delta,  a(delta) = x^2/(1 + x^2) = 1 - g(delta),  g = 1/(1 + x^2),
    phi(delta) = (a(delta) - a0)/s = (1 - a0)/s - g(delta)/s,

with x_lo = sqrt(a_lo/(1 - a_lo)), x_hi = sqrt(a_hi/(1 - a_hi)) (x0, xs: their midpoint and half
width, both x_lo, x_hi > 0 since 0 < a_lo < a_hi < 1). On |delta| <= 1, x runs over [x_lo, x_hi] and
a = x^2/(1 + x^2) increases monotonically from a_lo to a_hi, so phi([-1, 1]) = [-1, 1]: the set of
plants is exactly the one of discrete.py (same a, same interpolated c(phi), same weight and cover
proof). For every real delta, 0 <= a(delta) < 1: scaling the set never moves the pole to or across
the unit circle (a real Moebius map of the line cannot do that: it is onto R u {inf}, and the cross
ratio of (a_lo, a_hi; 1, -1) fixes how close one of a = 1, a = -1 comes).

LFT of g (Zhou, Doyle & Glover 1996, sec. 10.2, by "pulling out the deltas"): with
p0 = 1 + x0^2, p1 = 2 x0 xs, p2 = xs^2, y = g u solves p0 y = u - p1 (delta y) - p2 (delta^2 y);
channels z1 = y, w1 = delta z1, z2 = w1, w2 = delta z2 give

    z1 = (-p1 w1 - p2 w2 + u)/p0,  z2 = w1,  y = z1,

well posed for every real delta (det(I - N11 delta) = (1 + x^2)/p0 > 0). phi enters the plant's LFT
twice (w_a1 = phi e, w_a2 = phi^2 e = phi w_a1), each replaced by a copy of this 2-channel LFT:
the pole block becomes delta I_4 (mussv BLK row [-4, 0]).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np

from robust_pi.errors import BadInputError

#: Positions of the pole channels (w_a1, w_a2 / z_a1, z_a2) in discrete.py's LFT
#: (inputs [w_k, w_a1, w_a2, w_c, u], outputs [z_k, z_a1, z_a2, z_c, y]).
POLE_CHANNELS = (1, 2)


@dataclass(frozen=True, kw_only=True)
class RationalPoleMap:
    """phi(delta) of the module docstring for the linear pole coordinate (a0, s) and x = x0 + xs delta."""

    a0: float
    s: float
    x0: float
    xs: float

    @classmethod
    def of(cls, pole) -> "RationalPoleMap":
        """The map for discrete.py's pole parameter (lo, hi strictly inside (0, 1))."""
        if not 0.0 < pole.lo < pole.hi < 1.0:
            raise BadInputError(f"the pole range must lie strictly inside (0, 1) and not be a point, got "
                                f"[{pole.lo:g}, {pole.hi:g}]", key="pole")
        x_lo, x_hi = (math.sqrt(a / (1.0 - a)) for a in (pole.lo, pole.hi))
        return cls(a0=pole.centre, s=pole.scale, x0=0.5 * (x_lo + x_hi), xs=0.5 * (x_hi - x_lo))

    def pole(self, delta: float) -> float:
        """a(delta) = x^2/(1 + x^2), in [0, 1) for every real delta."""
        x = self.x0 + self.xs * delta
        return x * x / (1.0 + x * x)

    def phi(self, delta: float) -> float:
        """The linear coordinate (a(delta) - a0)/s of the same pole."""
        return (self.pole(delta) - self.a0) / self.s

    def delta_of_phi(self, phi: float) -> float:
        """Inverse on the branch x > 0: the delta whose pole is a0 + s phi (needs 0 < a0 + s phi < 1)."""
        a = self.a0 + self.s * phi
        if not 0.0 < a < 1.0:
            raise BadInputError(f"pole {a:g} is outside (0, 1)", key="pole")
        return (math.sqrt(a / (1.0 - a)) - self.x0) / self.xs

    def phi_lft(self) -> np.ndarray:
        """Constant N (3 x 3), inputs [w1, w2, u], outputs [z1, z2, phi u]: phi = F_u(N, delta I_2)."""
        p0, p1, p2 = 1.0 + self.x0**2, 2.0 * self.x0 * self.xs, self.xs**2
        g_row = np.array([-p1 / p0, -p2 / p0, 1.0 / p0])
        phi_star = (1.0 - self.a0) / self.s
        return np.array([g_row, [1.0, 0.0, 0.0], -g_row / self.s + np.array([0.0, 0.0, phi_star])])


def substitute_pole(lft: control.StateSpace, pole_map: RationalPoleMap) -> control.StateSpace:
    """discrete.py's LFT with each pole channel w_a = phi z_a replaced by F_u(N, delta I_2) (module docstring).

    New inputs [w_k, wd_1..wd_4, w_c, u], outputs [z_k, zd_1..zd_4, z_c, y]; the pole block is delta I_4.
    The loop w_a = N22 z_a, z_a = C_a x + D_aa w_a + ... is solved with Q = (I - N22 D_aa)^{-1}.
    """
    N = pole_map.phi_lft()
    A, B, C, D = (np.asarray(m, dtype=float) for m in (lft.A, lft.B, lft.C, lft.D))
    pa = list(POLE_CHANNELS)
    po = [i for i in range(B.shape[1]) if i not in pa]          # kept inputs: w_k, w_c, u
    qo = [i for i in range(C.shape[0]) if i not in pa]          # kept outputs: z_k, z_c, y
    Ba, Bo, Ca, Co = B[:, pa], B[:, po], C[pa, :], C[qo, :]
    Daa, Dao, Doa, Doo = D[np.ix_(pa, pa)], D[np.ix_(pa, po)], D[np.ix_(qo, pa)], D[np.ix_(qo, po)]
    eye2 = np.eye(2)
    N11, N12, N21, N22 = (np.kron(eye2, N[:2, :2]), np.kron(eye2, N[:2, 2:]), np.kron(eye2, N[2:, :2]),
                          np.kron(eye2, N[2:, 2:]))
    Q = np.linalg.inv(np.eye(2) - N22 @ Daa)
    # w_a = Q (N22 C_a x + N22 D_ao v + N21 wd); z_a = C_a x + D_ao v + D_aa w_a
    Wx, Wv, Wd = Q @ N22 @ Ca, Q @ N22 @ Dao, Q @ N21
    Zx, Zv, Zd = Ca + Daa @ Wx, Dao + Daa @ Wv, Daa @ Wd
    An, Bv, Bd = A + Ba @ Wx, Bo + Ba @ Wv, Ba @ Wd
    Cz, Dzv, Dzd = N12 @ Zx, N12 @ Zv, N11 + N12 @ Zd           # zd = N11 wd + N12 z_a
    Co2, Dov, Dod = Co + Doa @ Wx, Doo + Doa @ Wv, Doa @ Wd
    # reorder: inputs [w_k, wd(4), w_c, u]; outputs [z_k, zd(4), z_c, y]
    Bn = np.hstack([Bv[:, :1], Bd, Bv[:, 1:]])
    Cn = np.vstack([Co2[:1], Cz, Co2[1:]])
    Dn = np.block([[Dov[:1, :1], Dod[:1], Dov[:1, 1:]],
                   [Dzv[:, :1], Dzd, Dzv[:, 1:]],
                   [Dov[1:, :1], Dod[1:], Dov[1:, 1:]]])
    return control.ss(An, Bn, Cn, Dn, lft.dt)


@dataclass(frozen=True, kw_only=True)
class FloorFreeHeadingPlant:
    """discrete.py's plant with the rational pole map: the same set, the LFT of ``substitute_pole``.

    Everything about the set (ranges, c curve, weight, cover proof, ``closed``/``curve`` in the linear
    coordinate phi) is the base plant's; only ``lft``, ``blocks`` and ``delta_names`` differ.
    """

    base: object           # robust_pi.uncertain.plant.discrete.DiscreteUncertainHeadingPlant
    pole_map: RationalPoleMap

    @classmethod
    def of(cls, base) -> "FloorFreeHeadingPlant":
        return cls(base=base, pole_map=RationalPoleMap.of(base.pole))

    def __getattr__(self, name):
        if name in ("base", "pole_map"):
            raise AttributeError(name)
        return getattr(self.base, name)

    @property
    def pole(self):
        """The base plant's pole parameter (same range, a in [a_lo, a_hi]) entering 4 times: BLK row [-4, 0]."""
        from dataclasses import replace

        return replace(self.base.pole, repeats=4)

    @property
    def blocks(self) -> list[list[int]]:
        return [self.base.k.block, self.pole.block, [1, 1]]

    def description(self) -> dict:
        """The map as plain data (summary.discrete_summary)."""
        m = self.pole_map
        return {"kind": "rational", "pole": "a(delta) = x^2/(1 + x^2), x = x0 + xs delta (robust_pi.uncertain.pole_map)",
                "x0": m.x0, "xs": m.xs, "linear_coordinate": "phi = (a - a0)/s, the parameter's centre a0 and half width s"}

    @property
    def delta_names(self) -> tuple[str, ...]:
        return ("k", "pole", "pole", "pole", "pole", "unmodelled")

    def lft(self) -> control.StateSpace:
        return substitute_pole(self.base.lft(), self.pole_map)
