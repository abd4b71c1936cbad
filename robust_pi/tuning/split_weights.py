"""Design of a relative weight W_r and a rate-additive weight W_d that cover the identified set together.

The claim (split_proof.py, (**)): (1 + c)|q^{m-n} N_t - N_m| + c|N_m| < |W_d||N_ref| + |W_r||N_m| for
every tau, T, tau_x of the set's ranges and every w in [0, pi/Tc]. Divided by |N_ref| this is
need < |W_d| + |W_r| |R_a| with design.py's need = (1 + c) D + c |R_a|.

Where the first-order model's relative error is moderate (below the heading loop's crossover band
and through it) the relative block carries it: W_r is the Tustin map of one of design.py's continuous
fits of the continuous relative envelope c + w D + lag (cover.py), so a slow wheel loop (|R_a| ~ 0.45
at crossover) is charged only its own relative error. Near Nyquist the ZOH model's numerator nearly
vanishes for slow lags (|R_a| small, discrete.py) and a relative weight cannot cover a fractional
delay there; W_d = gamma ((1 - z^-1)/2)^p (p = 1, 2, 3: |W_d| = gamma sin^p(w Tc/2), negligible at
crossover) takes that part, gamma the smallest scale with need <= |W_d| + |W_r||R_a| on design.py's
parameter x frequency grid with 5 % to spare.

Ranking (a heuristic among candidates, not an optimum): the largest over-cover
max (|W_r| |R_a| + |W_d|)/need over the grid's plants on the crossover band [pi/(100 Tc), pi/(10 Tc)]
(shaped.py's band), smallest first. The best candidates are proven in turn (split_proof.py), a weight
pair whose proof stays open or is refuted raised by RAISE_STEP up to RAISES times.
"""

from __future__ import annotations

import dataclasses
import itertools
import json
import math
from pathlib import Path

import numpy as np

from robust_pi.errors import NumericalFailure

SCHEMA = "robust-pi/split-weights@1"
POWERS = (1, 2, 3)
HEADROOM = 1.05
MARGIN = 0.01
RAISE_STEP = 1.05
RAISES = 4
CANDIDATES = 3
GAMMA_FLOOR = 1e-3


def high_pass(p: int, Tc: float):
    """((1 - z^-1)/2)^p as a DiscreteWeight (an FIR filter: den of zeros)."""
    from robust_pi.uncertain.weights import DiscreteWeight

    num = np.polynomial.polynomial.polypow([0.5, -0.5], p)
    return DiscreteWeight(num=tuple(float(v) for v in num), den=(0.0,) * p, dt=Tc)


def candidates(disc):
    """[(score, W_r, W_d)] sorted by score (module docstring); grid evidence only."""
    from robust_pi.uncertain.design import continuous_fits, discrete_envelope, sampled_errors, sampled_need

    envelope, Tc = discrete_envelope(disc), disc.Tc
    sampled = sampled_errors(disc)
    omega, N = sampled[0], sampled[2]
    need = sampled_need(sampled, envelope.creep)
    band = (omega >= math.pi / (100 * Tc)) & (omega <= math.pi / (10 * Tc))
    out = []
    for fit, p in itertools.product(continuous_fits(envelope, MARGIN), POWERS):
        w_r = fit.tustin(Tc)
        r = np.abs(w_r.response(omega))
        hp = high_pass(p, Tc)
        rest = need - r * N
        gamma = max(GAMMA_FLOOR, HEADROOM * float(np.max(rest / np.abs(hp.response(omega)))))
        w_d = hp.scaled(gamma * (1 + MARGIN))
        cover = r * N + np.abs(w_d.response(omega))
        score = float(np.max((cover / need)[:, band]))
        out.append((score, w_r, w_d))
    return sorted(out, key=lambda t: t[0])


def joint_weights(disc, *, use_cache: bool = True):
    """(W_r, W_d, CoverProof) for the calibrated discrete plant ``disc`` (module docstring)."""
    key = _key(disc)
    if use_cache:
        hit = _load(key, disc)
        if hit is not None:
            return hit
    for _, w_r, w_d in candidates(disc)[:CANDIDATES]:
        for _ in range(RAISES + 1):
            proof = split_cover_proof(disc, w_r, w_d)
            if proof.fully_proven:
                if use_cache:
                    _store(key, w_r, w_d, proof)
                return w_r, w_d, proof
            w_r, w_d = w_r.scaled(RAISE_STEP), w_d.scaled(RAISE_STEP)
    raise NumericalFailure("split weight design", "no relative + rate-additive weight pair could be proven",
                           "use the rate-additive form ([identification] misfit)")


def split_cover_proof(disc, w_r, w_d):
    """A CoverProof whose status and pieces are those of split_proof.prove_split_cover."""
    from robust_pi.uncertain.cover import CoverProof, CoverStatus
    from robust_pi.uncertain.design import discrete_envelope, sampled_errors, sampled_need
    from robust_pi.uncertain.sampled_claim import constants_of, frequency_pieces, region
    from robust_pi.tuning.split_proof import prove_split_cover

    plant = disc.continuous
    result = prove_split_cover(w_d, w_r, constants_of(disc), tau=(plant.tau.lo, plant.tau.hi),
                               delay=(plant.delay_lo, plant.delay_hi), tau_x_max=plant.neglected_lag,
                               creep=plant.creep)
    sampled = sampled_errors(disc)
    need = sampled_need(sampled, plant.creep)
    ratio = float(np.max(need / (np.abs(w_r.response(sampled[0])) * sampled[2] + np.abs(w_d.response(sampled[0])))))
    if result.witness is not None:
        status, pieces = CoverStatus.REFUTED, ()
    else:
        status = CoverStatus.PROVEN if result.proven else CoverStatus.UNDECIDED
        pieces = tuple(dataclasses.replace(p, condition=p.condition.replace(
            "|E| + (1 + |E|) c < |W_d|", "(1 + c)|E_N| + c|N_m| < |W_d||N_ref| + |W_r||N_m|"))
            for p in frequency_pieces(result, disc.Tc))
    return CoverProof(status=status, method="relative + rate-additive sampled-data cover (robust_pi.tuning.split_proof)",
                      domain=f"discrete, w in [0, pi/Tc], Tc = {disc.Tc}", envelope=discrete_envelope(disc),
                      pieces=pieces, margin=1.0 / ratio - 1.0, witness=None, sampled_data_ratio=ratio,
                      sampled_data_status=status, sampled_data_pieces=pieces,
                      sampled_data_witness=result.witness, sampled_data_region=region(disc))


def _key(disc) -> dict:
    from robust_pi.io.digest import sha256_bytes, sources_sha256

    p = disc.continuous
    here = Path(__file__).resolve().parent
    return {"schema": SCHEMA, "Tc": disc.Tc, "delay_samples": disc.delay_samples,
            "tau": [p.tau.lo, p.tau.hi, p.tau.nominal], "delay": [p.delay_lo, p.delay_hi],
            "neglected_lag": p.neglected_lag, "creep": p.creep,
            "pole": [disc.pole.lo, disc.pole.hi, disc.pole.nominal], "c_coeffs": list(disc.c_coeffs),
            "code": sources_sha256(("uncertain",)),
            "modules": [sha256_bytes((here / m).read_bytes()) for m in ("split_weights.py", "split_proof.py")]}


def _path(key: dict) -> Path:
    from robust_pi.io.atomic import dumps_json
    from robust_pi.io.digest import sha256_bytes
    from robust_pi.uncertain.cache import cache_dir

    return cache_dir() / f"split-weights-{sha256_bytes(dumps_json(key).encode())[:32]}.json"


def _weight_doc(w) -> dict:
    return {"num": list(w.num), "den": list(w.den)}


def _store(key: dict, w_r, w_d, proof) -> None:
    from robust_pi.io.atomic import atomic_write_text, dumps_json
    from robust_pi.uncertain.summary import cover_summary

    doc = {"key": key, "relative": _weight_doc(w_r), "rate_additive": _weight_doc(w_d), "cover": cover_summary(proof)}
    try:
        path = _path(key)
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(path, dumps_json(doc))
    except OSError:
        pass


def _load(key: dict, disc):
    """A stored pair with the same key: the grid ratio recomputed; the proof's status and pieces are the stored ones
    (the branch and bound is deterministic for the same key, which includes the code's hash)."""
    from robust_pi.uncertain.cover import CoverPiece, CoverProof, CoverStatus
    from robust_pi.uncertain.design import discrete_envelope, sampled_errors, sampled_need
    from robust_pi.uncertain.weights import DiscreteWeight

    try:
        doc = json.loads(_path(key).read_text())
    except (OSError, ValueError):
        return None
    if doc.get("key") != key or doc["cover"]["sampled_data_status"] != CoverStatus.PROVEN.value:
        return None
    w_r, w_d = (DiscreteWeight(num=tuple(doc[k]["num"]), den=tuple(doc[k]["den"]), dt=disc.Tc)
                for k in ("relative", "rate_additive"))
    sampled = sampled_errors(disc)
    need = sampled_need(sampled, disc.continuous.creep)
    ratio = float(np.max(need / (np.abs(w_r.response(sampled[0])) * sampled[2] + np.abs(w_d.response(sampled[0])))))
    sc = doc["cover"]
    if not math.isclose(ratio, sc["sampled_data_ratio"], rel_tol=1e-9):
        return None
    pieces = tuple(CoverPiece(**p) for p in sc["sampled_data_pieces"])
    return w_r, w_d, CoverProof(status=CoverStatus.PROVEN, method=sc["method"], domain=sc["domain"],
                                envelope=discrete_envelope(disc), pieces=pieces, margin=sc["margin"], witness=None,
                                sampled_data_ratio=ratio, sampled_data_status=CoverStatus.PROVEN,
                                sampled_data_pieces=pieces, sampled_data_witness=None,
                                sampled_data_region=sc["sampled_data_region"])
