"""robust-pi-covering-v1 (random draws + the box's corners, the rational pole map): tune -> check exits 0, and the
certificate's set is the covering one (issue 9 items 1, 2, 6; slow: identification with corners, a 60-point
level search and a certificate with the pole block delta I_4, several minutes)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from robust_pi.cli.main import run

COVERING = Path(__file__).resolve().parents[2] / "formulations" / "robust-pi-covering-v1.toml"


@pytest.mark.slow
def test_covering_formulation_tunes_and_its_certificate_checks(tmp_path):
    out = tmp_path / "tuned"
    assert run(["tune", "--formulation", str(COVERING), "--out", str(out), "--quiet"]) == 0
    cert = out / "certificate.json"
    assert run(["check", str(cert), "--quiet"]) == 0
    doc = json.loads(cert.read_text())
    gains = json.loads((out / "gains.json").read_text())
    assert gains["margin"] >= 1.0
    source = doc["system"]["source"]
    assert source["uncertain_plant"]["pole_map"]["kind"] == "rational"
    assert [-4, 0] in source["uncertain_plant"]["blocks"]
    evidence = source["identification_evidence"]
    assert len(evidence["corners"]) == 8 and evidence["in_set"] < evidence["plants"]
    for plant in evidence["left_out"]:   # every plant outside the claim says which and why
        assert plant["reason"]
