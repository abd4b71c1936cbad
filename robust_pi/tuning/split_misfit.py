"""The class misfit as a relative block of its own: the rate-additive weight in the right units.

discrete.py writes the true heading plant as G_true = k G_ref (R_a + W_d Delta_c) (rate-additive),
and its weight must cover the exact sampled-data need ((1 + c)|G_d - G_a| + c|G_a|)/|G_ref|
(rate_error.py), where G_d is the exact ZOH of the first-order plant with its fractional delay
and lag and |eps| <= c the relative misfit of the first-order class (cover.py). The term c|G_a|/|G_ref|
= c|R_a| is relative: for a slow wheel loop |R_a| ~ 1/(w tau) ~ 0.45 at crossover, yet one W_d for the
whole set must cover it for the fastest member (|R_a| ~ 1), so on the slow plants it stands for
about twice their misfit (benchmarks/README.md "outcome: cells", negative result 1).

Split. With G_true = G_d (1 + eps) the error is exactly

    G_true - G_a = (G_d - G_a)(1 + eps) + G_a eps,

so for every plant of the set |(G_true - G_a)/(k G_ref) - R_a eps| <= (1 + c) |G_d - G_a|/|k G_ref|.
Hence, with W_0 proven to cover the misfit-free need |G_d - G_a|/|k G_ref| (sampled_proof.py for
every tau, T, tau_x of the ranges and every w in [0, pi/Tc]; proven there for the class misfit
PROOF_FLOOR, which implies c = 0, see below),

    G_true = k G_ref (R_a (1 + c Delta_r) + (1 + c) W_0 Delta_c),   |Delta_r| <= 1, |Delta_c| <= 1,

at every frequency (Delta_r = eps/c, Delta_c = the remainder over (1 + c) W_0, both of modulus <= 1):
two complex scalar blocks, one relative on the wheel loop's rate response R_a (it scales with the
plant's own |R_a|), one rate-additive. This is the frequency-wise cover that the mu test uses
(docs/math.md §relative-misfit), the same argument as for the single block, with one more block
in the structure.
It rests on the same evidence as the single block (k, pole and delay ranges, the class misfit c of
the identified plants: every plant that claim covers is in this set too), and for a slow wheel loop
it is tighter wherever c dominates the need: on the covering set c = 0.15 against a residual delay
of 6.6 ms (w D = 0.1 at 15 rad/s).

LFT. The rate r = R_a(delta_a) v (v the delayed input) is the signal that discrete.py's psi state
integrates: psi+ = psi + Tc r + Tc w_c. The added channel is z_r = c r, and w_r enters psi+ as
Tc w_r; nothing else changes (a frequency-dependent W_r filters r the same way, add_relative_channel).
With the rational pole map (pole_map.py) the pole channels are substituted after the channel is added.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import control
import numpy as np

from robust_pi.errors import BadInputError, NumericalFailure

#: index of the psi state and of the w_c input in discrete.py's LFT (module docstring there)
PSI, W_C = 1, 3
#: cache schema of the misfit-free weight (disk entries under robust_pi.uncertain.cache.cache_dir())
SCHEMA = "robust-pi/misfit-free-weight@1"


def add_relative_channel(lft: control.StateSpace, weight, Tc: float) -> control.StateSpace:
    """discrete.py's LFT with the relative channel (w_r, z_r = W_r r) inserted before u / y.

    Inputs [w_k, w_a1, w_a2, w_c, u] -> [w_k, w_a1, w_a2, w_c, w_r, u]; outputs likewise with z_r.
    r = (psi+ - psi - Tc w_c)/Tc is read off the psi row of (A, B); ``weight`` (a DiscreteWeight at
    Tc) filters it, its states appended after the LFT's.
    """
    A, B, C, D = (np.asarray(m, dtype=float) for m in (lft.A, lft.B, lft.C, lft.D))
    nx, nu = B.shape
    e_psi = np.zeros(nx)
    e_psi[PSI] = 1.0
    e_wc = np.zeros(nu)
    e_wc[W_C] = Tc
    C_r, D_r = (A[PSI] - e_psi) / Tc, (B[PSI] - e_wc) / Tc       # r = C_r x + D_r [w; u]
    w = weight.ss()
    Aw, Bw, Cw, Dw = (np.asarray(m, dtype=float) for m in (w.A, w.B, w.C, w.D))
    nw, at = Aw.shape[0], nu - 1                 # the new input and output go before u and y
    An = np.block([[A, np.zeros((nx, nw))], [Bw @ C_r[None, :], Aw]])
    Bn = np.insert(np.vstack([B, Bw @ D_r[None, :]]), at, np.concatenate([Tc * e_psi, np.zeros(nw)]), axis=1)
    Cn = np.insert(np.hstack([C, np.zeros((C.shape[0], nw))]), C.shape[0] - 1,
                   np.concatenate([Dw[0, 0] * C_r, Cw[0]]), axis=0)
    Dn = np.insert(np.insert(D, C.shape[0] - 1, Dw[0, 0] * D_r, axis=0), at, 0.0, axis=1)
    return control.ss(An, Bn, Cn, Dn, lft.dt)


#: the class misfit W_0 is designed and proven for instead of 0: a floor that keeps the sampled-data
#: proof decidable near w = 0, where the misfit-free need vanishes (with c = 0 the band [0, 9.8 rad/s]
#: stayed open after the box budget on the covering set). Proving more than needed is sound: the need
#: (1 + c) D + c |R_a| grows with c, so W_0 covers D.
PROOF_FLOOR = 0.02
#: raise of a weight whose sampled-data proof was left open (a weight within 5 % of the need can
#: exhaust the branch and bound's box budget), and how many raises (1.05^4 = 1.22)
RAISE_STEP = 1.05
RAISES = 4


def misfit_free_draft(disc):
    """The same discrete plant with creep PROOF_FLOOR (at most its own) and no weight: what W_0 covers."""
    from robust_pi.uncertain.plant.discrete import DiscreteUncertainHeadingPlant
    from robust_pi.uncertain.weighting.weights import DiscreteWeight

    continuous = dataclasses.replace(disc.continuous, creep=min(PROOF_FLOOR, disc.continuous.creep))
    fields = {f.name: getattr(disc, f.name) for f in dataclasses.fields(DiscreteUncertainHeadingPlant)}
    fields.update(continuous=continuous, weight=DiscreteWeight(num=(1.0,), den=(), dt=disc.Tc), cover=None)
    return DiscreteUncertainHeadingPlant(**fields)


def misfit_free_weight(disc, *, use_cache: bool = True):
    """(W_0, CoverProof): design.py's weight for the plant with c = PROOF_FLOOR, its sampled-data cover proven.

    A weight whose proof is left open is raised by RAISE_STEP up to RAISES times.

    Cached on disk (key: the draft's ranges and the code of robust_pi.uncertain and this module);
    a warm entry is re-checked on the envelope (arb bisection, cheap) and on the sampled grid; the
    rigorous sampled-data status is the stored one (deterministic for the same key).
    """
    from robust_pi.uncertain.weighting.design import (design_discrete_weight, discrete_envelope, prove_discrete_cover,
                                            sampled_errors)
    from robust_pi.uncertain.proofs.sampled_claim import with_sampled_claim

    draft = misfit_free_draft(disc)
    key = _key(draft)
    if use_cache:
        hit = _load(key, draft)
        if hit is not None:
            return hit
    weight, proof = design_discrete_weight(draft, prove_sampled=True)
    for _ in range(RAISES):
        if proof.fully_proven:
            break
        weight = weight.scaled(RAISE_STEP)
        proof = with_sampled_claim(prove_discrete_cover(weight, discrete_envelope(draft), sampled_errors(draft)),
                                   draft, weight)
    if use_cache and proof.fully_proven:
        _store(key, weight, proof)
    return weight, proof


def _key(draft) -> dict:
    from robust_pi.io.digest import sha256_bytes, sources_sha256
    from pathlib import Path

    p = draft.continuous
    return {"schema": SCHEMA, "Tc": draft.Tc, "delay_samples": draft.delay_samples,
            "tau": [p.tau.lo, p.tau.hi, p.tau.nominal], "delay": [p.delay_lo, p.delay_hi],
            "neglected_lag": p.neglected_lag, "pole": [draft.pole.lo, draft.pole.hi, draft.pole.nominal],
            "c_coeffs": list(draft.c_coeffs), "code": sources_sha256(("uncertain",)),
            "module": sha256_bytes(Path(__file__).read_bytes())}


#: the proven weights' file-name prefix in the plant cache's folder (robust_pi.io.keyed_cache)
PREFIX = "misfit-free-weight"


def _store(key: dict, weight, proof) -> None:
    from robust_pi.io import keyed_cache
    from robust_pi.uncertain.cache import cache_dir
    from robust_pi.uncertain.summary import cover_summary

    keyed_cache.store(cache_dir(), PREFIX, key, {"weight": {"num": list(weight.num), "den": list(weight.den)},
                                                 "cover": cover_summary(proof)})


def _load(key: dict, draft):
    from robust_pi.uncertain.weighting.cover import CoverPiece, CoverStatus
    from robust_pi.uncertain.weighting.design import SAMPLED_HEADROOM, discrete_envelope, prove_discrete_cover, sampled_errors
    from robust_pi.uncertain.weighting.weights import DiscreteWeight

    from robust_pi.io import keyed_cache
    from robust_pi.uncertain.cache import cache_dir

    doc = keyed_cache.load(cache_dir(), PREFIX, key)
    if doc is None:
        return None
    weight = DiscreteWeight(num=tuple(doc["weight"]["num"]), den=tuple(doc["weight"]["den"]), dt=draft.Tc)
    proof = prove_discrete_cover(weight, discrete_envelope(draft), sampled_errors(draft))
    sc = doc["cover"]
    if (not proof.proven or proof.sampled_data_ratio > 1.0 / SAMPLED_HEADROOM
            or sc["sampled_data_status"] != CoverStatus.PROVEN.value):
        return None
    proof = dataclasses.replace(proof, sampled_data_status=CoverStatus.PROVEN,
                                sampled_data_pieces=tuple(CoverPiece(**p) for p in sc["sampled_data_pieces"]),
                                sampled_data_witness=None, sampled_data_region=sc["sampled_data_region"])
    return weight, proof


def relative_delay_weights(disc, *, use_cache: bool = True):
    """(W_r, W_d, CoverProof) of robust_pi.tuning.relative_delay, the joint claim (**) as the proof's pieces."""
    import math

    from robust_pi.tuning.relative_delay import prove_pair
    from robust_pi.uncertain.proofs.sampled_claim import region
    from robust_pi.uncertain.weighting.cover import CoverPiece, CoverProof, CoverStatus
    from robust_pi.uncertain.weighting.design import discrete_envelope

    cover = prove_pair(disc, use_cache=use_cache)
    status = CoverStatus.PROVEN if cover.proven else CoverStatus.UNDECIDED
    piece = CoverPiece(lo=0.0, hi=math.pi / disc.Tc, proven=cover.proven,
                       condition=("(1 + c)|q^{m-n} N_t - N_m| + c|N_m| < |W_d||N_ref| + |W_r||N_m| on every parameter "
                                  f"box (arb centred forms, {cover.boxes} boxes, raises (W_r, W_d) {cover.raises})"
                                  if cover.proven else "open after the box budget: only gridded"))
    proof = CoverProof(status=status, method="arb branch and bound, claim (**) of robust_pi.uncertain.proofs.sampled_proof",
                       domain=f"discrete, w in [0, pi/Tc], Tc = {disc.Tc}", envelope=discrete_envelope(disc),
                       pieces=(piece,), margin=1.0 / cover.grid_ratio - 1.0, witness=None,
                       sampled_data_ratio=cover.grid_ratio, sampled_data_status=status, sampled_data_pieces=(piece,),
                       sampled_data_region=region(disc))
    return cover.weight_r, cover.weight_d, proof


def lifted_proof(proof, calibration):
    """The CoverProof of a pair lifted to a larger class misfit (relative_delay.lift): the same proof, its pieces
    saying what was lifted."""
    from robust_pi.uncertain.weighting.cover import CoverPiece

    def piece(p):
        return CoverPiece(lo=p.lo, hi=p.hi, proven=p.proven, condition=(
            f"{p.condition}; proven for the class misfit {calibration.identified!r}, lifted to "
            f"{calibration.creep!r}: W_d x (1 + c')/(1 + c), W_r x ((1 + c')/(1 + c) + (c' - (1 + c') c/(1 + c))/min|W_r|) "
            "(robust_pi.tuning.relative_delay.lift)"))

    return dataclasses.replace(proof, pieces=tuple(piece(p) for p in proof.pieces),
                               sampled_data_pieces=tuple(piece(p) for p in proof.sampled_data_pieces))


@dataclass(frozen=True, kw_only=True)
class SplitMisfitPlant:
    """The identified set as G_true = k G_ref (R_a (1 + W_r Delta_r) + W_d Delta_c) (module docstring).

    ``base``: discrete.py's plant with the rate-additive weight W_d and the CoverProof of the claim;
    ``relative``: W_r (a DiscreteWeight); ``misfit``: the identified class misfit c; ``form``:
    "relative" (W_r = c, W_d = (1 + c) W_0) or "relative-delay" (a frequency-dependent W_r that carries the
    delay's error too and a high-pass W_d, proven together: robust_pi.tuning.relative_delay); ``pole_map``:
    robust_pi.uncertain.plant.pole_map.RationalPoleMap or None (linear map).
    """

    base: object
    relative: object
    misfit: float
    form: str
    pole_map: object = None
    calibration: object = None    # relative_delay.Calibration of the class misfit, or None (the identified c)

    @classmethod
    def of(cls, disc, *, rational: bool, form: str = "relative", use_cache: bool = True,
           measured=None) -> "SplitMisfitPlant":
        """From the calibrated discrete plant (its creep c, ranges); the weights designed and proven here.

        ``measured`` = (omega, G rows) of the identified runs: the class misfit is then calibrated for this set
        (relative_delay.calibrated_creep: the smallest c' >= c whose set holds every run with rho <= 1/1.1; for
        "relative" the lift gives exactly W_r = c', W_d = (1 + c') W_0, W_0 being proven for no misfit at all),
        else the identified c is used.
        """
        from robust_pi.uncertain.weighting.weights import DiscreteWeight

        c, calibration = float(disc.continuous.creep), None
        if not c > 0.0:
            raise BadInputError("the identified plant has no class misfit (creep 0): nothing to split",
                                key="identification.misfit")
        from robust_pi.tuning.relative_delay import calibrated_creep, with_creep

        if form == "relative":
            w0, proof = misfit_free_weight(disc, use_cache=use_cache)
            w_d, w_r = w0.scaled(1.0 + c), DiscreteWeight(num=(c,), den=(), dt=disc.Tc)
        elif form == "relative-delay":
            w_r, w_d, proof = relative_delay_weights(disc, use_cache=use_cache)
        else:
            raise BadInputError(f"unknown misfit form {form!r}", key="identification.misfit")
        if measured is not None and proof.fully_proven:
            calibration = calibrated_creep(disc, w_r, w_d, *measured, pair_membership)
            if calibration.creep > c:
                w_r, w_d = calibration.weight_r, calibration.weight_d
                disc, c = with_creep(disc, calibration.creep), calibration.creep
                from robust_pi.uncertain.proofs.sampled_claim import region

                proof = dataclasses.replace(lifted_proof(proof, calibration), sampled_data_region=region(disc))
        if not proof.fully_proven:
            raise NumericalFailure("split uncertainty weights", "their cover is not proven on all of [0, pi/Tc]",
                                   "use the rate-additive form")
        base = dataclasses.replace(disc, weight=w_d, cover=proof)
        pole_map = None
        if rational:
            from robust_pi.uncertain.plant.pole_map import RationalPoleMap

            pole_map = RationalPoleMap.of(disc.pole)
        return cls(base=base, relative=w_r, misfit=c, form=form, pole_map=pole_map, calibration=calibration)

    def __getattr__(self, name):
        if name in ("base", "relative", "misfit", "form", "pole_map", "calibration"):
            raise AttributeError(name)
        return getattr(self.base, name)

    @property
    def pole(self):
        return dataclasses.replace(self.base.pole, repeats=4 if self.pole_map is not None else 2)

    @property
    def blocks(self) -> list[list[int]]:
        return [self.base.k.block, self.pole.block, [1, 1], [1, 1]]

    @property
    def delta_names(self) -> tuple[str, ...]:
        return ("k",) + ("pole",) * self.pole.repeats + ("unmodelled", "misfit")

    def lft(self) -> control.StateSpace:
        lft = add_relative_channel(self.base.lft(), self.relative, self.base.Tc)
        if self.pole_map is None:
            return lft
        from robust_pi.uncertain.plant.pole_map import substitute_pole

        return substitute_pole(lft, self.pole_map)

    def summary(self) -> dict:
        """discrete_summary of the base, with the model, blocks and the relative block stated."""
        from robust_pi.uncertain.summary import discrete_summary

        out = discrete_summary(self.base)
        claim = ("W_d = (1 + c) W_0, W_r = c; the cover is W_0's (design.py, proven for the class misfit "
                 f"{PROOF_FLOOR}, which implies 0)") if self.form == "relative" else (
                 "(1 + c)|q^{m-n} N_t - N_m| + c|N_m| < |W_d||N_ref| + |W_r||N_m| for every parameter of the ranges "
                 "and w in [0, pi/Tc], W_r and W_d proven together (robust_pi.tuning.relative_delay)")
        out.update(model="k Tc z^-n/(z - 1) (R_a(z) (1 + W_r(z) Delta_r) + W_d(z) Delta_c), R_a = ((1 - c) z + "
                         "(c - a))/(z - a): the exact ZOH of k/(s (tau s + 1)) z^-n, a block relative to the wheel "
                         "loop's rate response R_a and a rate-additive block (robust_pi.tuning.split_misfit)",
                   parameters=[out["parameters"][0], {**out["parameters"][1], "block": self.pole.block}],
                   blocks=self.blocks,
                   relative={"form": self.form, "creep": self.misfit, "claim": claim,
                             **({} if self.calibration is None else {"creep_calibration": {
                                 "what": "the smallest class misfit whose set holds every identified run with rho <= "
                                         "1/1.1 (robust_pi.tuning.relative_delay.calibrated_creep: the pair proven for "
                                         "the identified c, lifted)",
                                 "identified": self.calibration.identified,
                                 "tried": [list(t) for t in self.calibration.tried],
                                 "membership_ratios": [float(r) for r in self.calibration.ratios]}}),
                             "weight": {"form": "sum num_i z^-i / (1 + sum den_i z^-i)",
                                        "num": list(self.relative.num), "den": list(self.relative.den),
                                        "dt": self.relative.dt}})
        if self.pole_map is not None:
            m = self.pole_map
            out["pole_map"] = {"kind": "rational", "pole": "a(delta) = x^2/(1 + x^2), x = x0 + xs delta "
                               "(robust_pi.uncertain.plant.pole_map)", "x0": m.x0, "xs": m.xs,
                               "linear_coordinate": "phi = (a - a0)/s, the parameter's centre a0 and half width s"}
        return out


def membership_ratios(plant: SplitMisfitPlant, omega: np.ndarray, G: np.ndarray, *, k_points: int = 41) -> np.ndarray:
    """rho per run (rows of G at omega) for the split set; rho <= 1: the run is in the family.

    As robust_pi.uncertain.identification.membership for the rate-additive form, with the admissible deviation
    of a measured response from the model k G_ref R_a(a) now k |G_ref| (|W_d| + |W_r| |R_a(a)|):
    rho = min over the (k, a) grid of max_f |G - k G_ref R_a| / (k |G_ref| (|W_d| + |W_r| |R_a|)).
    A grid minimum is >= the true minimum, so rho <= 1 is a sound conclusion at the measured frequencies.
    """
    from robust_pi.uncertain.identification.membership import family_responses
    from robust_pi.uncertain.plant.rate_error import reference_response

    base = plant.base
    ref = np.abs(reference_response(omega, base.Tc, base.delay_samples))
    family = family_responses(base, omega)                           # G_ref R_a at k = 1, (points, f)
    allowed = (np.abs(base.weight.response(omega))[None, :] * ref[None, :]
               + np.abs(plant.relative.response(omega))[None, :] * np.abs(family))
    ks = np.linspace(base.k.lo, base.k.hi, k_points)
    model = ks[None, None, :, None] * family[None, :, None, :]
    ratio = np.abs(G[:, None, None, :] - model) / (ks[None, None, :, None] * allowed[None, :, None, :])
    return ratio.max(axis=3).min(axis=(1, 2))


def pair_membership(disc, weight_r, weight_d, omega: np.ndarray, G: np.ndarray) -> np.ndarray:
    """membership_ratios of the split set of ``disc`` with W_r = ``weight_r`` and W_d = ``weight_d``."""
    split = SplitMisfitPlant(base=dataclasses.replace(disc, weight=weight_d), relative=weight_r,
                             misfit=float(disc.continuous.creep), form="relative-delay")
    return membership_ratios(split, omega, G)
