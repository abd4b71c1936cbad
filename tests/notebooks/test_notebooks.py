"""The notebooks of notebooks/ (notebooks/notebook_build.py describes how they are made).

* Each notebook with a generator script (``make_NAME.py``) is the one the script builds.
* Each saved notebook was executed top to bottom and carries its figures (image/png outputs of the
  inline backend), so that it shows its results where it is read.
* Each executes again without error on the installed package, in a fresh python3 kernel started in
  notebooks/, and draws its figures. A generator that defines ``SMOKE`` gets a fast run in the
  default suite (``SMOKE`` injected after the cell tagged ``parameters``) and its full run is slow.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import nbformat
import pytest

NOTEBOOKS = Path(__file__).resolve().parents[2] / "notebooks"


def _load(path: Path, name: str):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


build = _load(NOTEBOOKS / "notebook_build.py", "notebook_build")   # the scripts import it by this name
SCRIPTS = sorted(NOTEBOOKS.glob("make_*.py"))
SAVED = sorted(NOTEBOOKS.glob("*.ipynb"))
GENERATORS = {build.target(s).name: _load(s, s.stem) for s in SCRIPTS}
SMOKED = sorted(p for p in SAVED if hasattr(GENERATORS.get(p.name), "SMOKE"))


def _outputs(notebook):
    return [o for c in notebook.cells if c.cell_type == "code" for o in c.get("outputs", [])]


def _figures(notebook) -> int:
    return sum("image/png" in o.get("data", {}) for o in _outputs(notebook))


def _errors(notebook) -> list:
    return [f"{o.ename}: {o.evalue}" for o in _outputs(notebook) if o.output_type == "error"]


def _cells(notebook) -> list:
    return [(c.cell_type, c.source, list(c.metadata.get("tags", []))) for c in notebook.cells]


def test_there_are_notebooks_with_generators():
    assert len(SCRIPTS) >= 5 and all(build.target(s).exists() for s in SCRIPTS)


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.stem)
def test_saved_notebook_is_what_its_script_builds(script):
    saved = nbformat.read(build.target(script), as_version=4)
    assert _cells(saved) == _cells(build.build(GENERATORS[build.target(script).name].CELLS))


@pytest.mark.parametrize("path", SAVED, ids=lambda p: p.stem)
def test_saved_notebook_was_executed_with_its_figures(path):
    notebook = nbformat.read(path, as_version=4)
    code = [c for c in notebook.cells if c.cell_type == "code"]
    assert all(c.execution_count is not None for c in code), "saved without executing every cell"
    assert not _errors(notebook)
    assert _figures(notebook) >= 1, "no figure is embedded (a non-interactive backend shows nothing)"


def _run(notebook):
    build.execute(notebook, cwd=NOTEBOOKS, timeout=900)
    assert not _errors(notebook)
    assert _figures(notebook) >= 1
    return notebook


@pytest.mark.parametrize("path", SAVED, ids=lambda p: p.stem)
def test_notebook_executes(path, identified_default_plant):
    """The fast run where the generator defines one, else the notebook as saved."""
    notebook = nbformat.read(path, as_version=4)
    generator = GENERATORS.get(path.name)
    if hasattr(generator, "SMOKE"):
        notebook = build.with_parameters(notebook, generator.SMOKE)
        assert any(build.INJECTED in c.metadata.get("tags", ()) for c in notebook.cells)
    _run(notebook)


@pytest.mark.slow
@pytest.mark.parametrize("path", SMOKED, ids=lambda p: p.stem)
def test_notebook_executes_in_full(path, identified_default_plant):
    _run(build.build(GENERATORS[path.name].CELLS))


def test_injected_parameters_follow_the_parameters_cell():
    notebook = build.build([("code", "x = 1"), ("code", "N = 100", ["parameters"]), ("code", "print(N)")])
    smoke = build.with_parameters(notebook, "N = 3")
    assert [c.source for c in smoke.cells] == ["x = 1", "N = 100", "# parameters of a fast run\nN = 3", "print(N)"]
    assert notebook.cells[1].source == "N = 100" and len(notebook.cells) == 3   # the original is unchanged
