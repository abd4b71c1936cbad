"""The sampled-data relative error as a ratio of two cancellation-robust numerators.

Closed form of the exact sampled plant (sampled.py) without matrix exponentials: the step
response of 1/(s (tau s + 1)(tau_x s + 1)) is h(t) = t - tau - tau_x + alpha e^{-t/tau} -
beta e^{-t/tau_x}, alpha = tau^2/(tau - tau_x), beta = tau_x^2/(tau - tau_x) (t >= 0). With the
input held (ZOH), y_k = sum_i (u_i - u_{i-1}) h(k Tc - T - i Tc), so G_d(z) = (1 - q) sum_k
h(k Tc - T) q^k, q = z^-1 (Franklin, Powell & Workman, sec. 4.3, modified z-transform). For
T = (m + 1) Tc - g, 0 <= g <= Tc, the first non-zero sample is k = m + 1 and, a = e^{-Tc/tau},
b = e^{-Tc/tau_x},

    G_d = q^{m+1} N_t / ((1 - q)(1 - a q)),
    N_t = Tc q (1 - a q) + (g - tau - tau_x)(1 - q)(1 - a q)
          + (tau^2 e^{-g/tau} - tau_x^2 e^{-g/tau_x} (1 - a q)/(1 - b q)) (1 - q)^2/(tau - tau_x).

The model (discrete.py) is G_m = q^{n+1} N_m/((1 - q)(1 - a q)), N_m = Tc ((1 - c) + (c - a) q),
c = c(delta_a) the interpolating quadratic, with the SAME pole a (the model's pole is exact), so the
common factor (1 - q)(1 - a q) cancels analytically and the relative error is

    E = G_d/G_m - 1 = (q^{m-n} N_t - N_m)/N_m.

The discrete plant's uncertainty is rate-additive (discrete.py, rate_error.py): the weight must
exceed ((1 + c)|q^{m-n} N_t - N_m| + c|N_m|)/|N_ref| with the reference numerator
N_ref = Tc (1 - a q) (G_ref = q^{n+1} Tc/(1 - q) = q^{n+1} N_ref/((1 - q)(1 - a q))), which never
vanishes (|N_ref| >= Tc (1 - a)). Near Nyquist N_m and N_t are small differences of O(tau) terms
(N_m(q = -1) = Tc(1 + a - 2c), about Tc^3/(6 tau^2)); their enclosures are therefore taken in
centred (mean-value) form (dual.py), never as a quotient. tau_x -> 0 is a removable limit of the
closed form; for boxes with tau_x in [0, t] the tau_x-part is bounded separately (``lag_part_bound``).
"""

from __future__ import annotations

from dataclasses import dataclass

from flint import acb, arb


@dataclass(frozen=True, kw_only=True)
class ModelConstants:
    """Tc, the pole normalisation a = a0 + s delta_a and c(delta_a) = c0 + c1 delta_a + c2 delta_a^2."""

    Tc: float
    a0: float
    s: float
    c: tuple[float, float, float]
    n: int


def unit_q(theta):
    """q = e^{-j theta} (theta may be a Dual or an arb ball)."""
    return (theta * acb(0, -1)).exp()


def model_numerator(q, tau, k: ModelConstants):
    """N_m = Tc ((1 - c) + (c - a) q), a = e^{-Tc/tau}, c = c(delta_a(a))."""
    Tc = arb(k.Tc)
    a = (-Tc / tau).exp()
    d = (a - arb(k.a0)) / arb(k.s)
    c = arb(k.c[0]) + d * (arb(k.c[1]) + d * arb(k.c[2]))
    return Tc * ((1 - c) + (c - a) * q)


def reference_numerator(q, tau, k: ModelConstants):
    """N_ref = Tc (1 - a q), a = e^{-Tc/tau} (module docstring)."""
    Tc = arb(k.Tc)
    return Tc * (1 - (-Tc / tau).exp() * q)


def true_numerator(q, tau, g, tau_x, k: ModelConstants):
    """N_t of the module docstring; tau_x None means no extra lag (the tau_x -> 0 limit)."""
    Tc = arb(k.Tc)
    a = (-Tc / tau).exp()
    one_q, one_aq = 1 - q, 1 - a * q
    head = Tc * q * one_aq
    if tau_x is None:
        return head + (g - tau) * one_q * one_aq + tau * (-g / tau).exp() * one_q * one_q
    b = (-Tc / tau_x).exp()
    lag = tau_x * tau_x * (-g / tau_x).exp() * one_aq / (1 - b * q)
    lags = (tau * tau * (-g / tau).exp() - lag) * one_q * one_q / (tau - tau_x)
    return head + (g - tau - tau_x) * one_q * one_aq + lags


def shifted(value, q, power: int):
    """q^power value (power may be negative: q^-1 = conj(q) on the unit circle, computed as 1/q)."""
    for _ in range(abs(power)):
        value = value * q if power > 0 else value / q
    return value


def lag_part_bound(q: acb, tau: arb, g: arb, t: float, k: ModelConstants) -> arb:
    """Upper bound of |N_t(tau_x) - N_t(0)| for every tau_x in [0, t] (balls q, tau, g: boxes).

    N_t(tau_x) - N_t(0) = -tau_x (1 - q)(1 - a q) + tau tau_x e^{-g/tau} (1 - q)^2/(tau - tau_x)
    - tau_x^2 e^{-g/tau_x} (1 - a q)(1 - q)^2/((1 - b q)(tau - tau_x)); with tau_x <= t,
    tau_x e^{-g/tau_x} <= t e^{-g/t} (increasing in tau_x), |1 - b q| >= 1 - e^{-Tc/t}.
    """
    Tc, tt = arb(k.Tc), arb(t)
    a = (-Tc / tau).exp()
    one_q, one_aq = abs(1 - q), abs(1 - a * q)
    gap = tau - tt
    if not gap > 0:
        return arb("inf")
    first = one_q * one_aq
    second = tau * (-g / tau).exp() * one_q**2 / gap
    third = tt * (-g / tt).exp() * one_aq * one_q**2 / ((1 - (-Tc / tt).exp()) * gap)
    return (tt * (first + second + third)).upper()
