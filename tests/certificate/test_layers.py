"""The layer rule of robust_pi.certificate: the exact checker (check/) imports no solver.

Read statically: every module under robust_pi/certificate/check/ is parsed (ast) and every
``import`` / ``from ... import`` in it, at any depth (also inside functions), is followed through
robust_pi's own modules (and the packages that contain them, whose __init__ runs on import). No
module reached may import a solver, an optimiser, a JIT-compiled numerical kernel, or the code that
produces proofs. Then, dynamically, a fresh interpreter imports the checker, checks a certificate,
and reports which of those modules got loaded.
"""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
CHECK = ROOT / "robust_pi" / "certificate" / "check"
GOLDEN = Path(__file__).parent / "data" / "heading-dev-cert.json"

#: Module prefixes the checker must not reach: solvers and optimisers (cvxpy, Clarabel, CasADi,
#: scipy, whose optimize and sparse solvers are floating-point decisions), numba (robust_pi.mu's
#: compiled kernels), and the packages that produce proofs or designs.
FORBIDDEN = ("cvxpy", "clarabel", "casadi", "scs", "scipy", "numba", "control", "slycot",
             "robust_pi.mu", "robust_pi.certificate.solve", "robust_pi.tuning", "robust_pi.synthesis")


def _forbidden(name: str) -> bool:
    return any(name == f or name.startswith(f + ".") for f in FORBIDDEN)


def _module_file(name: str) -> Path | None:
    """robust_pi.a.b -> robust_pi/a/b.py or robust_pi/a/b/__init__.py (None if not a module)."""
    base = ROOT.joinpath(*name.split("."))
    for path in (base.with_suffix(".py"), base / "__init__.py"):
        if path.is_file():
            return path
    return None


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path) -> set[str]:
    """Absolute names of everything ``path`` imports (``from p import x`` gives p and p.x)."""
    package = _module_name(path) if path.name == "__init__.py" else _module_name(path).rpartition(".")[0]
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            names.add(base)
            names.update(f"{base}.{alias.name}" for alias in node.names)
    return names


def _parents(name: str) -> list[str]:
    parts = name.split(".")
    return [".".join(parts[:i]) for i in range(1, len(parts))]


def reached_imports(start: list[Path]) -> dict[str, str]:
    """Every imported name reachable from ``start`` -> the robust_pi module that imports it."""
    seen_files: set[Path] = set()
    found: dict[str, str] = {}
    todo = list(start)
    for path in start:
        todo += [f for f in map(_module_file, _parents(_module_name(path))) if f is not None]
    while todo:
        path = todo.pop()
        if path in seen_files:
            continue
        seen_files.add(path)
        for name in _imports(path):
            found.setdefault(name, _module_name(path))
            if name.split(".")[0] != "robust_pi":
                continue
            for module in [name, *_parents(name)]:
                file = _module_file(module)
                if file is not None and file not in seen_files:
                    todo.append(file)
    return found


def test_checker_folder_exists_and_is_not_empty():
    modules = sorted(CHECK.rglob("*.py"))
    assert len(modules) >= 10, modules


def test_checker_imports_no_solver_statically():
    found = reached_imports(sorted(CHECK.rglob("*.py")))
    assert "robust_pi.certificate.check.exact" in found        # the walk does follow the package's imports
    assert "flint" in found
    bad = {name: importer for name, importer in found.items() if _forbidden(name)}
    assert not bad, f"the checker reaches forbidden imports (name: imported by): {bad}"


def test_static_walk_detects_a_forbidden_import():
    """The walk is not vacuous: from the solver side's cover search, which imports no cvxpy itself,
    it reaches cvxpy through other robust_pi modules (which one first depends on the walk order:
    solve/kyp.py, solve/pointwise.py and mu/lmi.py all import it)."""
    found = reached_imports([ROOT / "robust_pi" / "certificate" / "solve" / "cover.py"])
    assert found["cvxpy"] in ("robust_pi.certificate.solve.kyp", "robust_pi.certificate.solve.pointwise",
                              "robust_pi.mu.lmi")
    assert _forbidden("cvxpy") and _forbidden("robust_pi.tuning.fast_dstep") and not _forbidden("robust_pi.io")


@pytest.mark.parametrize("entry", ["import robust_pi.certificate.check as c; c.check_certificate",
                                   "from robust_pi.certificate import check_certificate"])
def test_checker_imports_no_solver_at_run_time(entry):
    probe = (f"import json, sys\n{entry}\n"
             "from robust_pi.certificate.check import check_certificate\n"
             f"report = check_certificate(json.load(open({str(GOLDEN)!r})))\n"
             "assert report.valid, report.failures\n"
             f"bad = sorted(m for m in sys.modules if any(m == f or m.startswith(f + '.') for f in {FORBIDDEN!r}))\n"
             "assert 'cvxpy' not in sys.modules\n"
             "print('LOADED', bad)\n")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=300, cwd=ROOT,
                         env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert out.returncode == 0, out.stderr
    assert "LOADED []" in out.stdout, out.stdout

