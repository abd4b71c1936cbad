"""``robust-pi certify`` on the gains ``robust-pi tune`` wrote: the same loop (the identified plant
from the validated disk cache), exit 0 and a certificate the exact checker accepts (slow: identifies
the plant once per session)."""

from __future__ import annotations

import json

import pytest

from robust_pi.cli.main import run
from robust_pi.scenario import default_scenario_path


@pytest.mark.slow
def test_certify_accepts_the_tuned_gains(tmp_path):
    tuned = tmp_path / "tuned"
    assert run(["tune", "--out", str(tuned), "--quiet"]) == 0
    cert = tmp_path / "certify" / "certificate.json"
    code = run(["certify", str(default_scenario_path()), "--gains", str(tuned / "gains.json"),
                "--out", str(cert.parent), "--quiet"])
    assert code == 0
    assert run(["check", str(cert), "--quiet"]) == 0
    doc = json.loads(cert.read_text())
    gains = json.loads((tuned / "gains.json").read_text())
    assert doc["schema"] == "robust-pi/certificate@1"
    assert gains["margin"] >= 1.0
