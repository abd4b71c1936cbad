"""Rigorous sampled-data cover of a relative weight W_r and a rate-additive weight W_d together.

The plant of split_misfit.py is G_true = k G_ref (R_a (1 + W_r Delta_r) + W_d Delta_c). A true plant
with rate error E = (G_true - G_a)/(k G_ref) lies in that set at a frequency if |E| <= |W_r| |R_a| + |W_d|
(take Delta_r = Delta_c = E/(|W_r| |R_a| + |W_d|) times the phases of W_r R_a and W_d). With the bound
|E| <= ((1 + c)|q^{m-n} N_t - N_m| + c|N_m|)/|N_ref| of sampled_proof.py (the numerators of
sampled_terms.py; R_a = N_m/N_ref) it suffices that

    (1 + c) |q^{m-n} N_t - N_m| + c |N_m|  <  |W_d| |N_ref| + |W_r| |N_m|        (**)

for every theta = w Tc in [0, pi], tau, T, tau_x in the set's ranges. W_r = 0 is sampled_proof.py's (*).
(docs/math.md §relative-misfit.) (**) is decided by the same branch and bound (centred forms of
dual.py on boxes of (theta, tau, g[, tau_x]), split along the widest contribution), with the lower
bound of |N_m| now on the right side.
The delay pieces are sampled_proof.py's; the box evaluation uses the same numerators (sampled_terms.py).
"""

from __future__ import annotations

from flint import arb

from robust_pi.uncertain.proofs.dual import Dual, modulus_bounds
from robust_pi.uncertain.proofs.sampled_proof import (THETA_MAX, SampledProofResult, centre_radius, delay_pieces,
                                                     error_numerators, merge_intervals, weight_value)
from robust_pi.uncertain.proofs.sampled_terms import ModelConstants, lag_part_bound, unit_q


def _weight_bounds(weight, theta_duals, theta_mid, radii):
    """(lower bound of |W| on the theta range, |W| at the centre) of a DiscreteWeight."""
    w_box = weight_value(weight, unit_q(theta_duals))
    if not isinstance(w_box, Dual):
        w_box = Dual(w_box, tuple(arb(0) for _ in radii))
    w_mid = weight_value(weight, unit_q(theta_mid))
    return modulus_bounds(w_mid, w_box, radii[:1])[0], w_mid


def check_split_box(box, m: int, k: ModelConstants, weight_d, weight_r, creep: float):
    """'proven', 'refuted' or the index of the variable to split, for (**) (module docstring)."""
    lag_from_zero = box[3][1] if len(box) > 3 and box[3][0] == 0.0 else None
    parts = [centre_radius(lo, hi) for lo, hi in (box[:3] if lag_from_zero is not None else box)]
    mids, radii = [arb(x0) for x0, _ in parts], [r for _, r in parts]
    duals = [Dual.variable(arb(x0, r), i, len(parts)) for i, (x0, r) in enumerate(parts)]
    d_box, n_box, r_box = error_numerators(m, k, duals)
    d_mid, n_mid, r_mid = error_numerators(m, k, mids)
    wd_lo, wd_mid = _weight_bounds(weight_d, duals[0], mids[0], radii)
    wr_lo, wr_mid = _weight_bounds(weight_r, duals[0], mids[0], radii)
    extra = arb(0)
    if lag_from_zero is not None and lag_from_zero > 0.0:
        extra = lag_part_bound(unit_q(arb(*parts[0])), arb(*parts[1]), arb(*parts[2]), lag_from_zero, k)
    c = arb(creep)
    _, d_hi, d_share = modulus_bounds(d_mid, d_box, radii)
    n_lo, n_hi, n_share = modulus_bounds(n_mid, n_box, radii)
    r_lo, _, r_share = modulus_bounds(r_mid, r_box, radii)
    wd_lo, wr_lo, n_lo, r_lo = (b if b > 0 else arb(0) for b in (wd_lo, wr_lo, n_lo, r_lo))  # moduli are >= 0
    if (wd_lo * r_lo + wr_lo * n_lo - (1 + c) * (d_hi + extra) - c * n_hi) > 0:
        return "proven"
    if ((1 + c) * abs(d_mid) + c * abs(n_mid) - abs(wd_mid) * abs(r_mid) - abs(wr_mid) * abs(n_mid)) > 0:
        return "refuted"
    sd_w, sr_w = float(abs(wd_mid).upper()), float(abs(wr_mid).upper())
    wide = [(1 + creep) * sd + (creep + sr_w) * sn + sd_w * sr for sd, sn, sr in zip(d_share, n_share, r_share)]
    if extra > 0:
        wide.append(float(extra.upper()))
    return max(range(len(wide)), key=wide.__getitem__)


def prove_split_cover(weight_d, weight_r, constants: ModelConstants, *, tau: tuple[float, float],
                      delay: tuple[float, float], tau_x_max: float, creep: float, bands: int = 64,
                      band_boxes: int = 8_000, max_boxes: int = 150_000) -> SampledProofResult:
    """Decide (**) on [0, pi] x tau x delay x [0, tau_x_max], as sampled_proof.prove_sampled_cover does (*)."""
    Tc, count, open_bands = constants.Tc, 0, []
    pieces = delay_pieces(delay[0], delay[1], Tc)
    edges = [THETA_MAX * i / bands for i in range(bands)] + [THETA_MAX]
    for lo, hi in zip(edges[:-1], edges[1:]):
        if count >= max_boxes:
            open_bands.append((lo, hi))
            continue
        stack = [(m, tuple([(lo, hi), tau, (g_lo, g_hi)] + ([(0.0, tau_x_max)] if tau_x_max > 0.0 else [])))
                 for m, g_lo, g_hi in pieces]
        used = 0
        while stack:
            m, box = stack.pop()
            used += 1
            verdict = check_split_box(box, m, constants, weight_d, weight_r, creep)
            if verdict == "proven":
                continue
            if verdict == "refuted":
                theta, tau_c, g = (centre_radius(a, b)[0] for a, b in box[:3])
                tau_x = 0.0 if len(box) < 4 or box[3][0] == 0.0 else centre_radius(*box[3])[0]
                return SampledProofResult(proven=False, boxes=count + used, open_theta=(),
                                          witness=(theta / Tc, tau_c, tau_x, (m + 1) * Tc - g))
            a, b = box[verdict]
            mid = 0.5 * (a + b)
            if used + len(stack) >= band_boxes or not a < mid < b:
                open_bands.append((lo, hi))
                break
            stack += [(m, box[:verdict] + (half,) + box[verdict + 1:]) for half in ((mid, b), (a, mid))]
        count += used
    return SampledProofResult(proven=not open_bands, boxes=count, open_theta=merge_intervals(open_bands), witness=None)
