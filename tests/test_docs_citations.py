"""Every document the repository cites is in the repository.

* Every ``docs/<file>.md`` cited anywhere in robust_pi/, tests/, benchmarks/, notebooks/,
  scenarios/, formulations/ or README.md exists, and a cited ``§anchor`` is an anchor of that file
  (``<a id="anchor">``).
* The relative links between the documents of docs/ (a Markdown link to another docs/ document, with or
  without an anchor) resolve.
* Every repository path (``robust_pi/...``, ``tests/...``, ...) and every ``robust_pi.x.y`` module
  (with the name after it) that docs/ names exists.
* Nothing cites a document the repository does not have: the project's former background notes
  (the interface contract, the common conventions, the design and style notes, the reference
  pages on mathematics, reliability, anchors and the slip plant) are cited only through docs/.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
SCANNED = ("robust_pi", "tests", "benchmarks", "notebooks", "scenarios", "formulations")
SUFFIXES = (".py", ".md", ".toml", ".ipynb", ".txt", ".cfg")
CITATION = re.compile(r"docs/([a-z][a-z0-9_-]*\.md)(?:\s*§([a-z0-9][a-z0-9-]*))?")
ANCHOR = re.compile(r"<a id=\"([a-z0-9-]+)\"></a>")
LINK = re.compile(r"\]\(([a-z][a-z0-9_-]*\.md)?(?:#([a-z0-9-]+))?\)")

#: citations of documents outside the repository (built from parts so this file does not match)
_MD = r"\.md"
FORBIDDEN = {
    "the interface contract": r"\bCONTRACT(?:" + _MD + r"|'s)",
    "the common conventions": r"\bCOMMON(?:" + _MD + r"| conventions)",
    "the design notes": r"\bDESIGN(?:" + _MD + r"| \")",
    "the style notes": r"\bSTYLE" + _MD,
    "math.md outside docs/": r"(?<![\w/])(?:reference/)?math" + _MD,
    "the reliability notes": r"\breliability" + _MD,
    "the anchors notes": r"\banchors" + _MD,
    "the slip-plant notes": r"slip-plant(?:" + _MD + r"| reference)",
    "a reference section number": r"\b[Rr]eference(?:'s)?,? A[1-7]\b",
}


def _anchors() -> dict[str, set[str]]:
    return {path.name: set(ANCHOR.findall(path.read_text(encoding="utf-8"))) for path in DOCS.glob("*.md")}


def _scanned_files() -> list[Path]:
    files = [ROOT / "README.md"]
    for name in SCANNED:
        files += [p for p in sorted((ROOT / name).rglob("*")) if p.is_file() and p.suffix in SUFFIXES
                  and "__pycache__" not in p.parts and ".ipynb_checkpoints" not in p.parts]
    return [p for p in files if p.resolve() != Path(__file__).resolve()]


def _text(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        return ""


def test_the_documents_exist_and_define_anchors():
    anchors = _anchors()
    for name in ("formats.md", "scenarios.md", "math.md", "certificates.md", "firmware.md", "cli.md",
                 "architecture.md"):
        assert name in anchors, f"docs/{name} is missing"
    assert all(anchors[name] for name in anchors if name != "README.md")


def test_every_cited_document_and_anchor_exists():
    anchors = _anchors()
    missing = []
    for path in _scanned_files():
        for match in CITATION.finditer(_text(path)):
            name, anchor = match.groups()
            if name not in anchors:
                missing.append(f"{path.relative_to(ROOT)}: docs/{name} does not exist")
            elif anchor and anchor not in anchors[name]:
                missing.append(f"{path.relative_to(ROOT)}: docs/{name} has no anchor §{anchor}")
    assert not missing, "\n".join(missing)


def test_links_between_the_documents_resolve():
    anchors = _anchors()
    broken = []
    for path in sorted(DOCS.glob("*.md")):
        for target, anchor in LINK.findall(path.read_text(encoding="utf-8")):
            name = target or path.name
            if name not in anchors:
                broken.append(f"docs/{path.name}: link to missing {name}")
            elif anchor and anchor not in anchors[name]:
                broken.append(f"docs/{path.name}: link to missing anchor {name}#{anchor}")
    assert not broken, "\n".join(broken)


@pytest.mark.parametrize("what", sorted(FORBIDDEN))
def test_nothing_cites_a_document_outside_the_repository(what):
    pattern = re.compile(FORBIDDEN[what])
    found = []
    for path in _scanned_files():
        for number, line in enumerate(_text(path).splitlines(), start=1):
            if pattern.search(line):
                found.append(f"{path.relative_to(ROOT)}:{number}: {line.strip()[:100]}")
    assert not found, f"{what} cited outside docs/ (run the citation rewrite):\n" + "\n".join(found)


#: a repository path named in the documents: robust_pi/..., tests/..., ... (a file, or a folder
#: ending in /); a template such as robust_pi/cli/<verb>_cmd.py is checked up to its "<"
PACKAGE_PATH = re.compile(r"(?<![\w/.])(?:robust_pi|tests|benchmarks|scenarios|formulations|notebooks)/"
                          r"[A-Za-z0-9_./-]*[A-Za-z0-9_/]")
#: a dotted module (optionally followed by attributes) named in the documents
DOTTED = re.compile(r"\brobust_pi(?:\.[A-Za-z_][A-Za-z0-9_]*)+")


def _module_file(parts: list[str]) -> Path | None:
    """The file of module robust_pi.<parts> (a .py file or a package's __init__.py), if any."""
    base = ROOT.joinpath("robust_pi", *parts)
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def _defines(path: Path, name: str) -> bool:
    """``name`` is defined in, or imported into, the module at ``path``."""
    text = path.read_text(encoding="utf-8")
    pattern = (rf"(?m)^\s*(?:async\s+)?(?:def|class)\s+{name}\b|^\s*{name}\s*[:=]|^\s*{name}\s*,|"
               rf"\bimport\b[^\n]*\b{name}\b|^\s+{name},?\s*$|[\"']{name}[\"']")
    return re.search(pattern, text) is not None


def _named_in_docs(pattern: re.Pattern) -> list[tuple[str, str]]:
    return [(path.name, match.group(0)) for path in sorted(DOCS.glob("*.md"))
            for match in pattern.finditer(path.read_text(encoding="utf-8"))]


def test_every_repository_path_named_in_the_documents_exists():
    found = _named_in_docs(PACKAGE_PATH)
    assert len(found) >= 20, "the documents name the package's folders and files"
    missing = sorted({f"docs/{doc}: {name}" for doc, name in found
                      if not (ROOT / name.rstrip("/")).exists() or (name.endswith("/") and not (ROOT / name).is_dir())})
    assert not missing, "paths named in docs/ that are not in the repository:\n" + "\n".join(missing)


def test_every_module_named_in_the_documents_exists():
    """robust_pi.a.b.name: the longest prefix is a module of the package, and what follows is
    defined in (or imported into) it; a class's method is looked up in the same file."""
    found = _named_in_docs(DOTTED)
    assert len(found) >= 20, "the documents name the package's modules"
    missing = []
    for doc, name in sorted(set(found)):
        parts = name.split(".")[1:]
        cut = next((k for k in range(len(parts), -1, -1) if _module_file(parts[:k]) is not None), None)
        rest = parts[cut:]
        path = _module_file(parts[:cut])
        if cut == 0 and rest:
            missing.append(f"docs/{doc}: {name}: no module robust_pi.{rest[0]}")
        elif rest and not all(_defines(path, attr) for attr in rest):
            missing.append(f"docs/{doc}: {name}: {'.'.join(rest)} is not defined in {path.relative_to(ROOT)}")
    assert not missing, "modules named in docs/ that are not in the package:\n" + "\n".join(missing)
