"""The joint claim (**) at one parameter point, from independent numerics (a test oracle; tests import it from tests/).

At frequency w, wheel-loop lag tau, neglected lag tau_x and total delay T, the sampled heading plant's exact
rate response (robust_pi.uncertain.proofs.sampled, matrix exponential) against the discrete model's first-order
ZOH response with its integer delay: the need ((1 + c)|G_true − G_m| + c|G_m|)/|G_ref| and the cover
|W_d| + |W_r| |G_m/G_ref| (docs/math.md §relative-misfit). Claim (**) holds at the point iff need < cover.
"""

from __future__ import annotations

import numpy as np

from robust_pi.uncertain.proofs.sampled import sampled_response


def need_and_cover(disc, w_r, w_d, w: float, tau: float, tau_x: float, T: float) -> tuple[float, float]:
    """(need, cover) of the module docstring for the discrete plant ``disc`` (its period, model delay, pole
    curve and class misfit) and the weights ``w_r`` (relative) and ``w_d`` (rate-additive)."""
    Tc = disc.Tc
    true = sampled_response(tau, tau_x, T, Tc, np.array([w]))[0]
    a, c = disc.curve(disc.delta_for_tau(tau))
    z = np.exp(1j * w * Tc)
    model = Tc * ((1 - c) * z + (c - a)) / ((z - 1) * (z - a)) * z ** (-disc.delay_samples)
    reference = Tc * z ** (-disc.delay_samples) / (z - 1)
    creep = disc.continuous.creep
    need = ((1 + creep) * abs(true - model) + creep * abs(model)) / abs(reference)
    cover = abs(w_d.response(np.array([w]))[0]) + abs(w_r.response(np.array([w]))[0]) * abs(model / reference)
    return need, cover
