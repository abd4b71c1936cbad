"""A stored certificate (tests/certificate/data/heading-dev-cert.json, see its README) keeps
checking valid, through the library and through `robust-pi check`; tampering breaks it."""

from __future__ import annotations

import copy
import json
from pathlib import Path

from robust_pi.certificate.check.certificate import check_certificate
from robust_pi.cli.main import run

GOLDEN = Path(__file__).parent / "data" / "heading-dev-cert.json"


def test_stored_discrete_heading_certificate_is_valid(capsys):
    doc = json.loads(GOLDEN.read_text())
    report = check_certificate(doc, str(GOLDEN))
    assert report.valid and len(doc["proof"]["pieces"]) > 1
    assert doc["claim"]["covers"] == "all-frequencies" and doc["claim"]["margin"] > 1
    assert run(["check", str(GOLDEN), "--quiet"]) == 0
    assert capsys.readouterr().out.startswith("VALID")


def test_stored_certificate_with_a_piece_removed_is_invalid():
    """Dropping a middle piece leaves a gap in the cover of [0, pi/dt]."""
    doc = json.loads(GOLDEN.read_text())
    broken = copy.deepcopy(doc)
    del broken["proof"]["pieces"][len(broken["proof"]["pieces"]) // 2]
    report = check_certificate(broken)
    assert not report.valid and any("cover the claimed interval" in f for f in report.failures)


def test_standalone_verifier_imports_no_solver(tmp_path):
    """`python -m robust_pi.certificate CERT`: exit 0 / 1 / 2 and no solver module loaded."""
    import subprocess
    import sys

    bad = json.loads(GOLDEN.read_text())
    bad["claim"]["beta"] *= 0.5
    (tmp_path / "bad.json").write_text(json.dumps(bad))
    (tmp_path / "broken.json").write_text("{}")
    probe = ("import runpy, sys\n"
             "sys.argv = ['x', sys.argv[1]]\n"
             "try:\n    runpy.run_module('robust_pi.certificate', run_name='__main__')\n"
             "except SystemExit as e:\n    code = e.code\n"
             "solvers = [m for m in sys.modules if m.split('.')[0] in ('cvxpy', 'clarabel', 'casadi', 'scs', 'scipy')]\n"
             "print('SOLVERS', solvers, file=sys.stderr)\n"
             "sys.exit(code)\n")
    codes = []
    for path in (GOLDEN, tmp_path / "bad.json", tmp_path / "broken.json"):
        out = subprocess.run([sys.executable, "-c", probe, str(path)], capture_output=True, text=True, timeout=120)
        assert "SOLVERS []" in out.stderr
        codes.append(out.returncode)
    assert codes == [0, 1, 2]
