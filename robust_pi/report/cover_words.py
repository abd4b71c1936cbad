"""What the tune report says about the weight W_d's cover of the sampled heading plant.

W_d is the rate-additive unmodelled-dynamics weight of robust_pi.uncertain.plant.discrete.

The certificate proves μ < β for the LFT it carries. That the LFT's uncertainty set contains the
sampled-data heading plant (delay range, neglected lag, class misfit) is a separate claim, proven
by robust_pi.uncertain (cover.py: exact Sturm sequences for the continuous envelope; sampled_proof.py:
interval branch-and-bound for the sampled-data error). This module turns that proof's status into
one sentence, so the report never implies more than both proofs together give.
"""

from __future__ import annotations


def cover_sentence(cover) -> str:
    """One sentence on the cover proof of a discrete plant's weight (``CoverProof`` or None)."""
    if cover is None:
        return "The weight W_d's cover of the sampled heading plant was not proven (no proof attached)."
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
