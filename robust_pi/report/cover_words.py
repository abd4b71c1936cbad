"""What the tune report says about the weight W_d's cover of the sampled heading plant.

W_d is the rate-additive unmodelled-dynamics weight of robust_pi.uncertain.plant.discrete.

The certificate proves μ < β for the LFT it carries. That the LFT's uncertainty set contains the
sampled-data heading plant (delay range, neglected lag, class misfit) is a separate claim, proven
by robust_pi.uncertain (cover.py: exact Sturm sequences for the continuous envelope; sampled_proof.py:
interval branch-and-bound for the sampled-data error). This module turns that proof's status into
one sentence, so the report never implies more than both proofs together give.
"""

from __future__ import annotations


#: the proven claim of each form of the set (robust_pi.tuning.split_misfit; docs/math.md §relative-misfit, §relative-delay)
SPLIT_CLAIMS = {
    "relative": ("The uncertainty set is G = k G_ref (R_a (1 + c Δ_r) + (1 + c) W_0 Δ_c), the class misfit c relative to "
                 "the wheel loop's rate response R_a and calibrated so that the set holds every identified run; W_0 "
                 "provably covers the sampled heading plant's delay range and neglected lag without misfit at every "
                 "frequency in [0, π/T_c] (interval sampled-data proof), so the set contains every plant of the ranges "
                 "whose first-order class misfit is at most c."),
    "relative-delay": ("The uncertainty set is G = k G_ref (R_a (1 + W_r Δ_r) + W_d Δ_c): the pair (W_r, W_d) provably "
                       "covers the sampled heading plant's delay range, neglected lag and class misfit c (calibrated so "
                       "that the set holds every identified run) at every frequency in [0, π/T_c] (interval branch and "
                       "bound of the joint claim)."),
}


def cover_sentence(cover, *, form: str = "rate-additive") -> str:
    """One sentence on the cover proof of a discrete plant's weight (``CoverProof`` or None) for the set's ``form``."""
    if cover is None:
        return "The weight W_d's cover of the sampled heading plant was not proven (no proof attached)."
    if getattr(cover, "fully_proven", False) and form in SPLIT_CLAIMS:
        return SPLIT_CLAIMS[form]
    if getattr(cover, "fully_proven", False):
        return ("The unmodelled-dynamics weight W_d (rate-additive: G = k G_ref (R_a + W_d Δ)) provably covers the "
                "sampled heading plant's delay range, neglected lag and class misfit at every frequency in [0, π/T_c] "
                "(exact envelope proof and interval sampled-data proof).")
    open_pieces = [p for p in getattr(cover, "sampled_data_pieces", ()) if not p.proven]
    if open_pieces:
        spans = ", ".join(f"[{p.lo:.4g}, {p.hi:.4g}]" if p.hi is not None else f"[{p.lo:.4g}, ∞)" for p in open_pieces)
        return ("**Caveat:** the weight W_d's sampled-data cover is proven only outside " + spans + " rad/s; there it is "
                "checked on a grid, not proven, so the certificate's uncertainty set is not proven to contain the "
                "sampled plant at those frequencies.")
    status = getattr(cover, "sampled_data_status", None)
    return (f"**Caveat:** the weight W_d's cover is not fully proven (envelope: {getattr(cover, 'status', None)}; "
            f"sampled-data: {status}).")
