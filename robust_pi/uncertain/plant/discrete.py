"""The heading plant at the control period Tc: exact ZOH, integer-sample delay, LFT.

Exact ZOH of k/(s (tau s + 1)) at period Tc (input held, output sampled): with a = e^{-Tc/tau}
and c = tau (1 - a)/Tc, and e_k = x_k - u_k (lag state minus held input),

    x_{k+1} = u_k + a e_k,   psi_{k+1} = psi_k + Tc u_k + Tc c e_k,   y_k = k psi_k,

i.e. G(z) = k Tc ((1 - c) z + (c - a))/((z - 1)(z - a)) (checked against control.sample_system).
Both a and c multiply the same signal e_k. The pole is normalised exactly, a = a_c + s_a delta_a
(delta_a(tau) = (e^{-Tc/tau} - a_c)/s_a), and c, a smooth function of a, is replaced by the
quadratic c(delta_a) = c0 + c1 delta_a + c2 delta_a^2 interpolating the exact values at
delta_a = -1, +1 (tau_lo, tau_hi) and at the nominal tau. delta_a then enters twice (delta_a e_k
and delta_a^2 e_k): a repeated real scalar delta_a I_2, BLK row [-2, 0]. The corners and the
nominal model are exact ZOH models; in between, the interpolation error of c (about 1.5e-4 for the
ranges of docs/math.md §reference-prototype) is part of the mismatch the complex block must cover (design.py checks it). A straight
segment in (a, c) instead would be off by ~60 % near Nyquist, where (1 - c) z + (c - a) nearly
cancels. The normalised parameter is the discrete wheel-loop pole a, not tau itself.

The nominal delay is n = round(T_mid/Tc) samples, exact z^-n (no Pade); the residual delay
T - n Tc, the neglected lag, the class misfit and the ZOH-vs-model mismatch go into Delta_c with
weight W_d, entering as an error of the *per-period yaw-rate response* (rate-additive form):

    G_true(z) = k G_ref(z) (R_a(z) + W_d(z) Delta_c),   G_ref = Tc z^-n/(z - 1),
    R_a(z) = ((1 - c) z + (c - a))/(z - a)  (so G_a = k G_ref R_a is the model).

Not input-multiplicative (G_a (1 + W Delta)): near Nyquist R_a nearly vanishes for slow lags
(the ZOH sampling zero near z = -1) and a fractional delay moves that zero, so the *relative*
error there is huge (|W| ~ 145 at pi/Tc for mecanum-heading-v1), and a multiplicative weight sized
for the slowest lag would be applied to the fastest one too: an absolute error ~5x larger than any
member has, which capped the loop gain (robust-stability mu ~ 1 at Nyquist for Kp ~ 29). The
rate-additive error (G_true - G_a)/(k G_ref) has no such cancellation (|1 - a q| >= 1 - a > 0) and
equals the relative error times R_a, so below ~pi/(2 Tc), where R_a ~ 1, it is the same weight.
Since c >= a and c <= 1 (exact ZOH: (1 - e^{-x})/x >= e^{-x}), |R_a(e^{jwTc})| <= 1 for every w
(|(1-c) z + (c-a)|^2 - |z - a|^2 = -2 (a + (1-c)(c-a)) (1 - cos w Tc) <= 0), so a weight that
exceeds the continuous relative envelope env(w) also covers env(w) |R_a| (bisection.py's proof is
unchanged; ``check_rate_bound`` verifies c(delta_a) >= a(delta_a) and c <= 1 on [-1, 1] exactly for
the interpolating quadratic). What is proven: |W_d| exceeds the continuous-frequency envelope of
cover.py on [0, pi/Tc] (bisection.py), and (``prove_sampled``, default) that it exceeds the exact
sampled-data rate error ((1 + c)|G_d - G_a| + c|G_a|)/|G_ref| (ZOH with fractional delay and lag, plus
the c interpolation and the class misfit c) for every tau, T, tau_x in their ranges, at the
frequencies of ``cover.sampled_data_pieces`` marked proven (sampled_proof.py;
``cover.sampled_data_status`` is PROVEN when that is all of [0, pi/Tc]). The design itself fits
that error on a grid with 5 % to spare (design.py).
States: [x_lag, psi, d_1..d_n (input delay line), x_w (the weight's states)]; inputs
[w_k, w_a1, w_a2, w_c, u]; outputs [z_k, z_a1, z_a2, z_c, y]; v = u_{k-n}, z_a1 = e = x_lag - v, z_a2 = w_a1,
z_c = W_d u_{k-n}, psi+ gets Tc w_c; closing w_a = delta_a z_a gives w_a1 = delta_a e, w_a2 = delta_a^2 e.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import control
import numpy as np

from robust_pi.errors import BadInputError, NumericalFailure
from robust_pi.uncertain.plant.heading import DELTA_NAMES, Corner, UncertainHeadingPlant, keep_states
from robust_pi.uncertain.plant.lft import Realisation, upper_lft
from robust_pi.uncertain.plant.parameters import UncertainParameter
from robust_pi.uncertain.plant.rate_error import rate_bound_holds
from robust_pi.uncertain.weighting.weights import DiscreteWeight


def zoh_coefficients(tau: float, Tc: float) -> tuple[float, float]:
    """(a, c) of the exact ZOH of 1/(s (tau s + 1)): a = e^{-Tc/tau}, c = tau (1 - a)/Tc."""
    a = math.exp(-Tc / tau)
    return a, -tau * math.expm1(-Tc / tau) / Tc


def discrete_heading_model(k: float, a: float, c: float, Tc: float, n: int) -> control.TransferFunction:
    """G(z) z^-n = k Tc ((1 - c) z + (c - a)) / ((z - 1)(z - a)) z^-n, built directly."""
    den = np.polymul([1.0, -1.0], [1.0, -a])
    return control.tf([k * Tc * (1.0 - c), k * Tc * (c - a)], np.concatenate([den, np.zeros(n)]), Tc)


@dataclass(frozen=True, kw_only=True)
class DiscreteUncertainHeadingPlant:
    """Discrete heading plant: k real, wheel-loop pole a real (segment), Delta_c with W_d."""

    continuous: UncertainHeadingPlant
    Tc: float
    delay_samples: int
    pole: UncertainParameter
    c_coeffs: tuple[float, float, float]
    weight: DiscreteWeight
    cover: object = None

    @property
    def k(self) -> UncertainParameter:
        return self.continuous.k

    @property
    def residual_delay(self) -> tuple[float, float]:
        """[T_lo - n Tc, T_hi - n Tc]: the delay variation left to Delta_c."""
        shift = self.delay_samples * self.Tc
        return self.continuous.delay_lo - shift, self.continuous.delay_hi - shift

    @property
    def W_m(self) -> control.StateSpace:
        """The rate-additive weight W_d as a system (sample time Tc; module docstring)."""
        return self.weight.ss()

    @property
    def blocks(self) -> list[list[int]]:
        return [self.k.block, self.pole.block, [1, 1]]

    @property
    def delta_names(self) -> tuple[str, ...]:
        """One name per Delta channel (w_k, w_a1, w_a2, w_c): the complex block is the rate-additive unmodelled part."""
        return ("k", "pole", "pole", "unmodelled")

    def delta_for_tau(self, tau: float) -> float:
        """delta_a at which the discrete pole equals the exact ZOH pole e^{-Tc/tau}."""
        return self.pole.to_delta(math.exp(-self.Tc / tau))

    def curve(self, delta_a: float) -> tuple[float, float]:
        """(a, c) of the model at delta_a (a exact, c the interpolating quadratic)."""
        c0, c1, c2 = self.c_coeffs
        return self.pole.value(delta_a), c0 + c1 * delta_a + c2 * delta_a**2

    def lft(self) -> control.StateSpace:
        """M with inputs [w_k, w_a1, w_a2, w_c, u], outputs [z_k, z_a1, z_a2, z_c, y]."""
        n, Tc = self.delay_samples, self.Tc
        a0, sa = self.pole.centre, self.pole.scale
        c0, c1, c2 = self.c_coeffs
        w = self.weight.ss()
        nw = w.nstates
        nx = 2 + n + nw
        ev_x, ev_u = np.zeros(nx), 0.0  # v = ev_x x + ev_u u (the delayed input u_{k-n})
        if n:
            ev_x[1 + n] = 1.0
        else:
            ev_u = 1.0
        A, B = np.zeros((nx, nx)), np.zeros((nx, 5))
        C, D = np.zeros((5, nx)), np.zeros((5, 5))
        # x_lag+ = (1 - a0) v + a0 x_lag + s_a w_a1
        A[0], B[0] = (1.0 - a0) * ev_x, [0.0, sa, 0.0, 0.0, (1.0 - a0) * ev_u]
        A[0, 0] += a0
        # psi+ = psi + Tc (1 - c0) v + Tc c0 x_lag + Tc (c1 w_a1 + c2 w_a2) + Tc w_c
        A[1], B[1] = Tc * (1.0 - c0) * ev_x, [0.0, Tc * c1, Tc * c2, Tc, Tc * (1.0 - c0) * ev_u]
        A[1, 0] += Tc * c0
        A[1, 1] += 1.0
        if n:
            B[2, 4] = 1.0
        for i in range(1, n):
            A[2 + i, 1 + i] = 1.0
        # weight states driven by the delayed input u_{k-n} = ev_x x + ev_u u
        iw = slice(2 + n, nx)
        A[iw] = np.outer(w.B[:, 0], ev_x)
        A[iw, iw] += w.A
        B[iw, 4] = w.B[:, 0] * ev_u
        C[0, 1] = self.k.scale
        C[1], D[1] = -ev_x, [0.0, 0.0, 0.0, 0.0, -ev_u]
        C[1, 0] += 1.0
        D[2, 1] = 1.0
        C[3], D[3, 4] = w.D[0, 0] * ev_x, w.D[0, 0] * ev_u
        C[3, iw] += w.C[0]
        C[4, 1], D[4, 0] = self.k.centre, 1.0
        return control.ss(A, B, C, D, Tc)

    def closed(self, delta_k: float, delta_a: float, delta_c: complex = 0.0) -> Realisation:
        """F_u(M, diag(delta_k, delta_a, delta_c)); delta_c may be complex."""
        for name, d in zip(("k", "pole", DELTA_NAMES[2]), (delta_k, delta_a, delta_c)):
            if abs(d) > 1.0 + 1e-12:
                raise BadInputError(f"|delta| must be <= 1, got {d}", key=name)
        dtype = complex if np.iscomplexobj(delta_c) else float
        return upper_lft(self.lft(), np.diag(np.array([delta_k, delta_a, delta_a, delta_c], dtype=dtype)))

    def at(self, delta_k: float, delta_a: float, delta_c: float = 0.0) -> control.StateSpace:
        """Real discrete plant; with delta_c = 0 the weight state is dropped."""
        system = self.closed(delta_k, delta_a, delta_c).to_statespace()
        return system if delta_c != 0 else keep_states(system, 2 + self.delay_samples)

    def nominal(self) -> control.StateSpace:
        """k nominal, pole at the exact ZOH pole of the nominal tau, Delta_c = 0."""
        return self.at(self.k.nominal_delta, self.delta_for_tau(self.continuous.tau.nominal))

    def corners(self) -> tuple[Corner, ...]:
        """The four (k, pole) vertices; they are the exact ZOH models of the (k, tau) corners."""
        out = []
        taus = {-1.0: self.continuous.tau.lo, 1.0: self.continuous.tau.hi}
        for dk, da in itertools.product((-1.0, 1.0), repeat=2):
            values = {"k": self.k.value(dk), "tau": taus[da], "pole": self.pole.value(da)}
            out.append(Corner(deltas=(dk, da), values=values, system=self.at(dk, da)))
        return tuple(out)


def discretise(plant: UncertainHeadingPlant, Tc: float, *, weight: DiscreteWeight | None = None,
               delay_samples: int | None = None, prove_sampled: bool = True,
               shaped: bool = False) -> DiscreteUncertainHeadingPlant:
    """Discretise at Tc; without ``weight`` one is designed and its cover checked (design.py).

    ``shaped``: design a lag-shaped weight whose rigorous sampled-data cover is the whole proof
    (shaped.py; for cells of slow wheel loops); ``prove_sampled`` is then always on.

    ``prove_sampled``: also prove the sampled-data cover rigorously (cover.sampled_data_status;
    tens of seconds, cached per plant); False leaves it at the grid evidence (status None).
    """
    if not Tc > 0.0:
        raise BadInputError(f"control period must be > 0, got {Tc}", key="Tc")
    n = round(0.5 * (plant.delay_lo + plant.delay_hi) / Tc) if delay_samples is None else int(delay_samples)
    if n < 0:
        raise BadInputError(f"delay samples must be >= 0, got {n}", key="delay_samples")
    (a_lo, c_lo), (a_hi, c_hi) = zoh_coefficients(plant.tau.lo, Tc), zoh_coefficients(plant.tau.hi, Tc)
    a_nom, c_nom = zoh_coefficients(plant.tau.nominal, Tc)
    pole = UncertainParameter(name="pole", nominal=a_nom, lo=a_lo, hi=a_hi, unit="1", repeats=2)
    coeffs = _interpolating_quadratic((-1.0, c_lo), (pole.nominal_delta, c_nom), (1.0, c_hi))
    if not rate_bound_holds(pole, coeffs):
        raise NumericalFailure("discrete heading plant", "the interpolated c(delta_a) leaves [a, 1], so |R_a| <= 1 "
                               "(which the envelope cover relies on) is not guaranteed",
                               "narrow the tau range or raise the control rate")
    fields = dict(continuous=plant, Tc=Tc, delay_samples=n, pole=pole, c_coeffs=coeffs)
    if weight is not None:
        return DiscreteUncertainHeadingPlant(weight=weight, **fields)
    from robust_pi.uncertain.weighting.design import design_discrete_weight

    draft = DiscreteUncertainHeadingPlant(weight=DiscreteWeight(num=(1.0,), den=(), dt=Tc), **fields)
    if shaped:
        from robust_pi.uncertain.weighting.shaped import design_shaped_weight

        designed, proof = design_shaped_weight(draft)
        return DiscreteUncertainHeadingPlant(weight=designed, cover=proof, **fields)
    designed, proof = design_discrete_weight(draft, prove_sampled=prove_sampled)
    return DiscreteUncertainHeadingPlant(weight=designed, cover=proof, **fields)


def _interpolating_quadratic(*points: tuple[float, float]) -> tuple[float, float, float]:
    """(c0, c1, c2) of c0 + c1 d + c2 d^2 through three points (d, c); a line if two coincide."""
    ds = np.array([p[0] for p in points])
    cs = np.array([p[1] for p in points])
    if min(abs(ds[1] - ds[0]), abs(ds[2] - ds[1])) < 1e-9:
        slope = (cs[2] - cs[0]) / 2.0
        return float(0.5 * (cs[0] + cs[2])), float(slope), 0.0
    c2, c1, c0 = np.polyfit(ds, cs, 2)
    return float(c0), float(c1), float(c2)
