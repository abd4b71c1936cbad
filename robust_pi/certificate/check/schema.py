"""robust-pi/certificate@1: writer and strict reader (unknown keys, wrong types, shapes -> exit 2).

Layout (docs/formats.md §certificate)::

    {"schema": "robust-pi/certificate@1",
     "claim":  {"kind", "beta", "margin", "goal"?, "covers": "all-frequencies" | [[lo, hi|null], ...],
                "uncertainty": {"blocks": BLK, "names": [..]|null, "ranges": [[lo, hi]|null, ..]|null},
                "time": {"domain": "continuous"|"discrete", "dt": null|T}},
     "system": {"A", "B", "C", "D", "source"?: {...}, "controller"?: {...}},
     "proof":  {"method", "eps", "rounding": {"bits"}, "stability": {"P"},
                "pieces": [{"interval": "all"|[lo, hi|null], "D": [..], "G": [..|null], "P", "Q"|null,
                            "arc": {"c_re", "c_im", "r"}|null, "slack",
                            "dynamic"?: {"poles": [..], "positivity": [..]}}]}}

A piece with ``dynamic`` (every frequency only) carries the dynamic multipliers of
dynamic.py: D[i] / G[i] are X_i / Y_i ((r + 1) times the block size) and P is the matrix of
the augmented system (n + r (p + q) square).

Scalings are complex Hermitian {"re", "im"} matrices whose entries are short dyadic rationals, so
the JSON numbers are their exact values. ``names``/``ranges``/``source``/``controller`` are
descriptive (subject.py): the checker prints them but proves nothing about them. ``goal``
(optional, a margin) is what the claim was meant to reach: ``robust-pi check`` exits 0 only when
the proof is valid and margin >= goal at every frequency. Both keys were added within @1: a file
without them means what it always meant (no goal stated, no controller named).
"""

from __future__ import annotations

import numpy as np

from robust_pi.certificate.model import (ALL, ALL_FREQUENCIES, Certificate, Claim, ClaimKind, DynamicBasis, Piece, Proof,
                                         System, TimeDomain)
from robust_pi.certificate.check.structure import matrix_shape, parse_blk
from robust_pi.errors import BadInputError
from robust_pi.certificate.check.schema_fields import enum_value, intervals, names, ranges, square
from robust_pi.io.fields import at, integer, number, positive, table
from robust_pi.certificate.check.subject import controller_from_json, controller_to_json, source_from_json
from robust_pi.io.jsonio import check_keys, check_schema, complex_matrix, complex_to_json, real_matrix

SCHEMA = "robust-pi/certificate@1"


def certificate_to_json(cert: Certificate) -> dict:
    """The JSON document of a certificate (deterministic)."""
    c = cert.claim
    claim = {"kind": c.kind.value, "beta": c.beta, "margin": c.margin,
             "covers": c.covers if isinstance(c.covers, str) else [list(i) for i in c.covers],
             "uncertainty": {"blocks": [list(b) for b in c.blocks],
                             "names": None if c.names is None else list(c.names),
                             "ranges": None if c.ranges is None else [None if r is None else list(r) for r in c.ranges]},
             "time": {"domain": c.domain.value, "dt": c.dt}}
    if c.goal is not None:
        claim["goal"] = c.goal
    s = cert.system
    system = {k: np.asarray(getattr(s, k), dtype=float).tolist() for k in "ABCD"}
    if s.source is not None:
        system["source"] = s.source
    if s.controller is not None:
        system["controller"] = controller_to_json(s.controller)
    p = cert.proof
    proof = {"method": p.method, "eps": p.eps, "rounding": {"bits": p.rounding_bits},
             "stability": {"P": np.asarray(p.lyapunov, dtype=float).tolist()},
             "pieces": [_piece_to_json(piece) for piece in p.pieces]}
    return {"schema": SCHEMA, "claim": claim, "system": system, "proof": proof}


def _piece_to_json(piece: Piece) -> dict:
    return {"interval": piece.interval if isinstance(piece.interval, str) else list(piece.interval),
            "D": [complex_to_json(d) for d in piece.d_blocks],
            "G": [None if g is None else complex_to_json(g) for g in piece.g_blocks],
            "P": complex_to_json(piece.P), "Q": None if piece.Q is None else complex_to_json(piece.Q),
            "arc": None if piece.arc is None else dict(zip(("c_re", "c_im", "r"), piece.arc)),
            "slack": piece.slack} | ({} if piece.dynamic is None else {"dynamic": {
                "poles": list(piece.dynamic.poles), "positivity": [complex_to_json(x) for x in piece.dynamic.positivity]}})


def certificate_from_json(doc: dict, source: str = "<certificate>") -> Certificate:
    """Strict reader: every error is a BadInputError naming ``source`` and the key path."""
    check_schema(doc, "certificate", (1,), source)
    check_keys(doc, ("schema", "claim", "system", "proof"), ("schema", "claim", "system", "proof"), source)
    claim = _claim(table(doc["claim"], at(source, "claim")), source)
    p, q = matrix_shape(parse_blk(list(map(list, claim.blocks)), source, "claim.uncertainty.blocks"))
    system = _system(table(doc["system"], at(source, "system")), source, p, q)
    proof = _proof(table(doc["proof"], at(source, "proof")), source, claim, system.A.shape[0])
    return Certificate(claim=claim, system=system, proof=proof)


def _claim(c: dict, src: str) -> Claim:
    check_keys(c, ("kind", "beta", "margin", "covers", "uncertainty", "time", "goal"),
               ("kind", "beta", "margin", "covers", "uncertainty", "time"), src, "claim")
    kind = enum_value(ClaimKind, c["kind"], at(src, "claim.kind"))
    u = table(c["uncertainty"], at(src, "claim.uncertainty"))
    check_keys(u, ("blocks", "names", "ranges"), ("blocks",), src, "claim.uncertainty")
    blocks = parse_blk(u["blocks"], src, "claim.uncertainty.blocks")
    t = table(c["time"], at(src, "claim.time"))
    check_keys(t, ("domain", "dt"), ("domain", "dt"), src, "claim.time")
    domain = enum_value(TimeDomain, t["domain"], at(src, "claim.time.domain"))
    dt = None if domain is TimeDomain.CONTINUOUS else positive(t["dt"], at(src, "claim.time.dt"))
    if domain is TimeDomain.CONTINUOUS and t["dt"] is not None:
        raise BadInputError("continuous time needs dt null", source=src, key="claim.time.dt")
    covers = c["covers"] if c["covers"] == ALL_FREQUENCIES else intervals(c["covers"], at(src, "claim.covers"))
    return Claim(kind=kind, beta=positive(c["beta"], at(src, "claim.beta")),
                 margin=positive(c["margin"], at(src, "claim.margin")), covers=covers,
                 blocks=tuple(tuple(row) for row in u["blocks"]),
                 names=names(u.get("names"), len(blocks), at(src, "claim.uncertainty.names")),
                 ranges=ranges(u.get("ranges"), len(blocks), at(src, "claim.uncertainty.ranges")),
                 domain=domain, dt=dt, goal=None if c.get("goal") is None else positive(c["goal"], at(src, "claim.goal")))


def _system(s: dict, src: str, p: int, q: int) -> System:
    check_keys(s, ("A", "B", "C", "D", "source", "controller"), ("A", "B", "C", "D"), src, "system")
    A, B, C, D = (real_matrix(s[k], src, f"system.{k}", allow_empty=(k != "A")) for k in "ABCD")
    n = A.shape[0]
    for key, mat, shape in (("A", A, (n, n)), ("B", B, (n, q)), ("C", C, (p, n)), ("D", D, (p, q))):
        if mat.shape != shape:
            raise BadInputError(f"expected shape {shape} (from A and the blocks), got {mat.shape}",
                                source=src, key=f"system.{key}")
    source = None if s.get("source") is None else source_from_json(s["source"], src)
    controller = None if s.get("controller") is None else controller_from_json(s["controller"], src)
    return System(A=A, B=B, C=C, D=D, source=source, controller=controller)


def _proof(pr: dict, src: str, claim: Claim, n: int) -> Proof:
    check_keys(pr, ("method", "eps", "rounding", "stability", "pieces"),
               ("method", "eps", "rounding", "stability", "pieces"), src, "proof")
    rounding = table(pr["rounding"], at(src, "proof.rounding"))
    check_keys(rounding, ("bits",), ("bits",), src, "proof.rounding")
    stab = table(pr["stability"], at(src, "proof.stability"))
    check_keys(stab, ("P",), ("P",), src, "proof.stability")
    lyap = square(real_matrix(stab["P"], src, "proof.stability.P"), n, at(src, "proof.stability.P"))
    if not isinstance(pr["pieces"], list) or not pr["pieces"]:
        raise BadInputError("expected a non-empty list of pieces", source=src, key="proof.pieces")
    blocks = parse_blk([list(b) for b in claim.blocks], src, "claim.uncertainty.blocks")
    pieces = tuple(_piece(table(x, at(src, f"proof.pieces[{i}]")), src, f"proof.pieces[{i}]", blocks, n, claim)
                   for i, x in enumerate(pr["pieces"]))
    if not isinstance(pr["method"], str):
        raise BadInputError("expected a string", source=src, key="proof.method")
    return Proof(method=pr["method"], lyapunov=lyap, pieces=pieces,
                 eps=positive(pr["eps"], at(src, "proof.eps")),
                 rounding_bits=integer(rounding["bits"], at(src, "proof.rounding.bits")))


def _piece(x: dict, src: str, key: str, blocks, n: int, claim: Claim) -> Piece:
    check_keys(x, ("interval", "D", "G", "P", "Q", "arc", "slack", "dynamic"),
               ("interval", "D", "G", "P", "Q", "arc", "slack"), src, key)
    interval = ALL if x["interval"] == ALL else intervals([x["interval"]], at(src, f"{key}.interval"))[0]
    dynamic = None if x.get("dynamic") is None else dynamic_basis(x["dynamic"], blocks, src, f"{key}.dynamic")
    if dynamic is not None and interval != ALL:
        raise BadInputError("dynamic multipliers are only for an 'all' piece", source=src, key=f"{key}.interval")
    r = 0 if dynamic is None else len(dynamic.poles)
    p, q = sum(b.n for b in blocks), sum(b.m for b in blocks)
    n_P = n + r * (p + q)
    for name in ("D", "G"):
        if not isinstance(x[name], list) or len(x[name]) != len(blocks):
            raise BadInputError(f"expected a list of {len(blocks)} per-block matrices", source=src, key=f"{key}.{name}")
    d = tuple(square(complex_matrix(v, src, f"{key}.D[{i}]"), (r + 1) * b.d_size, at(src, f"{key}.D[{i}]"))
              for i, (v, b) in enumerate(zip(x["D"], blocks)))
    g = tuple(_g_block(v, b, r, src, f"{key}.G[{i}]") for i, (v, b) in enumerate(zip(x["G"], blocks)))
    P = square(complex_matrix(x["P"], src, f"{key}.P"), n_P, at(src, f"{key}.P"))
    needs_q = interval != ALL
    if needs_q == (x["Q"] is None):
        raise BadInputError("an interval piece needs Q; an 'all' piece has Q null", source=src, key=f"{key}.Q")
    Q = None if x["Q"] is None else square(complex_matrix(x["Q"], src, f"{key}.Q"), n, at(src, f"{key}.Q"))
    arc = _arc(x["arc"], src, f"{key}.arc", needs_q and claim.domain is TimeDomain.DISCRETE)
    return Piece(interval=interval, d_blocks=d, g_blocks=g, P=P, Q=Q, arc=arc,
                 slack=number(x["slack"], at(src, f"{key}.slack")), dynamic=dynamic)


def _g_block(v, block, r: int, src: str, key: str):
    if block.kind != "real":
        if v is not None:
            raise BadInputError("G is only defined on real blocks: expected null", source=src, key=key)
        return None
    return None if v is None else square(complex_matrix(v, src, key), (r + 1) * block.m, at(src, key))


def dynamic_basis(v, blocks, src: str, key: str) -> DynamicBasis:
    """{"poles": [p_1..p_r] (r >= 1), "positivity": [P_i (r d_i square) per block]}."""
    v = table(v, at(src, key))
    check_keys(v, ("poles", "positivity"), ("poles", "positivity"), src, key)
    if not isinstance(v["poles"], list) or not v["poles"]:
        raise BadInputError("expected a non-empty list of real poles", source=src, key=f"{key}.poles")
    poles = tuple(number(x, at(src, f"{key}.poles[{i}]")) for i, x in enumerate(v["poles"]))
    if not isinstance(v["positivity"], list) or len(v["positivity"]) != len(blocks):
        raise BadInputError(f"expected {len(blocks)} matrices, one per block", source=src, key=f"{key}.positivity")
    r = len(poles)
    positivity = tuple(square(complex_matrix(m, src, f"{key}.positivity[{i}]"), r * b.d_size,
                              at(src, f"{key}.positivity[{i}]")) for i, (m, b) in enumerate(zip(v["positivity"], blocks)))
    return DynamicBasis(poles=poles, positivity=positivity)


def _arc(v, src: str, key: str, required: bool):
    if v is None:
        if required:
            raise BadInputError("a discrete-time interval piece needs its arc", source=src, key=key)
        return None
    if not required:
        raise BadInputError("only discrete-time interval pieces carry an arc: expected null", source=src, key=key)
    v = table(v, at(src, key))
    check_keys(v, ("c_re", "c_im", "r"), ("c_re", "c_im", "r"), src, key)
    return tuple(number(v[k], at(src, f"{key}.{k}")) for k in ("c_re", "c_im", "r"))
