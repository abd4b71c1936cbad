"""Build a notebook from a generator script's cells, execute it, and save it with its outputs.

Each ``make_NAME.py`` in this folder lists its notebook's cells as ``CELLS`` and calls ``main``:
``python notebooks/make_NAME.py`` writes ``notebooks/NAME.ipynb`` (``_`` in NAME becomes ``-``)
executed top to bottom in a fresh ``python3`` kernel whose working directory is this folder, so
that the saved notebook carries its printed results and its figures (inline backend, image/png);
``--no-execute`` writes the cells alone. tests/notebooks checks that every saved notebook is the
one its script builds, that it was saved executed with figures, and executes it again.

A cell is ``(kind, text)`` or ``(kind, text, tags)`` with kind "md" or "code". A code cell tagged
``parameters`` holds the notebook's run sizes; a script may define ``SMOKE``, the assignments that
replace them in a fast run (the tests inject it as a cell right after the parameters cell).
"""

from __future__ import annotations

import sys
from pathlib import Path

import nbformat
from nbclient import NotebookClient

FOLDER = Path(__file__).resolve().parent
KERNEL = {"name": "python3", "display_name": "Python 3", "language": "python"}
PARAMETERS, INJECTED = "parameters", "injected-parameters"


def build(cells) -> nbformat.NotebookNode:
    """The unexecuted notebook of ``cells`` (module docstring)."""
    notebook = nbformat.v4.new_notebook()
    notebook.metadata["kernelspec"] = dict(KERNEL)
    make = {"md": nbformat.v4.new_markdown_cell, "code": nbformat.v4.new_code_cell}
    for kind, text, *tags in cells:
        cell = make[kind](text)
        if tags:
            cell.metadata["tags"] = list(tags[0])
        notebook.cells.append(cell)
    return notebook


def with_parameters(notebook: nbformat.NotebookNode, assignments: str) -> nbformat.NotebookNode:
    """A copy without outputs, with ``assignments`` injected after the cell tagged ``parameters``."""
    copy = nbformat.from_dict(notebook)
    for cell in copy.cells:
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
    index = next(i for i, c in enumerate(copy.cells) if PARAMETERS in c.metadata.get("tags", ()))
    injected = nbformat.v4.new_code_cell("# parameters of a fast run\n" + assignments)
    injected.metadata["tags"] = [INJECTED]
    copy.cells.insert(index + 1, injected)
    return copy


def execute(notebook: nbformat.NotebookNode, *, cwd: Path = FOLDER, timeout: int = 1200) -> nbformat.NotebookNode:
    """Run every cell in a fresh python3 kernel started in ``cwd``; raises on the first error."""
    NotebookClient(notebook, timeout=timeout, kernel_name="python3",
                   resources={"metadata": {"path": str(cwd)}}).execute()
    return notebook


def target(script: Path) -> Path:
    """notebooks/make_NAME.py -> notebooks/NAME.ipynb with '_' -> '-'."""
    return script.with_name(script.stem.removeprefix("make_").replace("_", "-") + ".ipynb")


def main(cells, script: str, argv: list[str] | None = None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    notebook = build(cells)
    if "--no-execute" not in argv:
        execute(notebook)
    path = target(Path(script))
    nbformat.write(notebook, path)
    print(f"wrote {path}")
