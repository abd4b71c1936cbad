"""The rigorous sampled-data cover of a discrete plant's weight, as CoverProof fields.

Runs sampled_proof.prove_sampled_cover on the ranges the discrete plant claims: tau in
[tau_lo, tau_hi] (the pole a = e^{-Tc/tau} exact, c from the interpolating quadratic, so the
interpolation error is inside the proof), total delay T in [T_lo, T_hi] (fractional part
included), tau_x in [0, neglected_lag], class misfit |eps| <= creep, and theta = w Tc in [0, pi].
The result is cached per (weight, plant data, budget): the proof is deterministic.
"""

from __future__ import annotations

import dataclasses

from robust_pi.uncertain.weighting.cover import CoverPiece, CoverProof, CoverStatus
from robust_pi.uncertain.proofs.sampled_proof import THETA_MAX, SampledProofResult, prove_sampled_cover
from robust_pi.uncertain.proofs.sampled_terms import ModelConstants

BANDS = 64
BAND_BOXES = 8_000
MAX_BOXES = 100_000  # about 40 s at worst; the default scenario needs about half of it
_CACHE: dict = {}


def constants_of(draft) -> ModelConstants:
    return ModelConstants(Tc=draft.Tc, a0=draft.pole.centre, s=draft.pole.scale, c=tuple(draft.c_coeffs),
                          n=draft.delay_samples)


def sampled_result(draft, weight, *, bands: int = BANDS, band_boxes: int = BAND_BOXES,
                   max_boxes: int = MAX_BOXES) -> SampledProofResult:
    """prove_sampled_cover for the discrete plant ``draft`` (its weight field is ignored) and ``weight``."""
    plant = draft.continuous
    key = (weight.num, weight.den, weight.dt, constants_of(draft), plant.tau.lo, plant.tau.hi, plant.delay_lo,
           plant.delay_hi, plant.neglected_lag, plant.creep, bands, band_boxes, max_boxes)
    if key not in _CACHE:
        _CACHE[key] = prove_sampled_cover(weight, constants_of(draft), tau=(plant.tau.lo, plant.tau.hi),
                                          delay=(plant.delay_lo, plant.delay_hi), tau_x_max=plant.neglected_lag,
                                          creep=plant.creep, bands=bands, band_boxes=band_boxes,
                                          max_boxes=max_boxes)
    return _CACHE[key]


def region(draft) -> str:
    plant = draft.continuous
    return (f"tau in [{plant.tau.lo!r}, {plant.tau.hi!r}] s, T in [{plant.delay_lo!r}, {plant.delay_hi!r}] s "
            f"(model delay {draft.delay_samples} samples), tau_x in [0, {plant.neglected_lag!r}] s, "
            f"|eps| <= {plant.creep!r}, c interpolated (discrete.py), w Tc in [0, pi]")


def frequency_pieces(result: SampledProofResult, Tc: float) -> tuple[CoverPiece, ...]:
    """Proven and open (only sampled) frequency pieces covering [0, pi/Tc], in rad/s."""
    pieces, start = [], 0.0
    for lo, hi in result.open_theta:
        if lo > start:
            pieces.append(_piece(start, lo, Tc, True, result))
        pieces.append(_piece(lo, hi, Tc, False, result))
        start = hi
    if start < THETA_MAX:
        pieces.append(_piece(start, THETA_MAX, Tc, True, result))
    return tuple(pieces)


def _piece(lo: float, hi: float, Tc: float, proven: bool, result) -> CoverPiece:
    what = (f"|E| + (1 + |E|) c < |W_d| on every parameter box (arb centred forms, {result.boxes} boxes)"
            if proven else "open after the box budget: only sampled (grid with 5 % to spare)")
    return CoverPiece(lo=lo / Tc, hi=hi / Tc, condition=f"theta = w Tc in [{lo!r}, {hi!r}]: {what}",
                      proven=proven)


def with_sampled_claim(proof: CoverProof, draft, weight, **budget) -> CoverProof:
    """``proof`` with the sampled_data_* fields of the rigorous sampled-data cover filled in."""
    result = sampled_result(draft, weight, **budget)
    if result.witness is not None:
        status, pieces = CoverStatus.REFUTED, ()
    else:
        status = CoverStatus.PROVEN if result.proven else CoverStatus.UNDECIDED
        pieces = frequency_pieces(result, draft.Tc)
    return dataclasses.replace(proof, sampled_data_status=status, sampled_data_pieces=pieces,
                               sampled_data_witness=result.witness, sampled_data_region=region(draft))
