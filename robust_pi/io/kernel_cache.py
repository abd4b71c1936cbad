"""Say so when the numba kernels are about to be compiled (the one-time cost of a first run).

numba compiles every ``cache=True`` kernel on its first call and writes it to its cache: the
``__pycache__`` folder beside the source, or ``$NUMBA_CACHE_DIR`` when set (numba documentation,
"Cache sharing" / NUMBA_CACHE_DIR). A kernel with an index file (``*.nbi``) there is loaded, not
compiled, unless its source changed. So when no index file exists for the simulation engine and
the μ kernels, the next steps will compile them; this module only looks, it never compiles.
"""

from __future__ import annotations

import os
from pathlib import Path

#: the folders of the package's compiled kernels (the simulation engine, the μ bounds)
KERNEL_FOLDERS = ("model/engine", "mu/jit")


def kernels_cached() -> bool:
    """True when every kernel folder has at least one numba index file in the cache numba uses."""
    root = Path(__file__).resolve().parents[1]
    env = os.environ.get("NUMBA_CACHE_DIR")
    return all(_has_index(Path(env) if env else root / folder / "__pycache__") for folder in KERNEL_FOLDERS)


def first_run_note() -> str | None:
    """The line to print before a run that will compile the kernels, else None."""
    if kernels_cached():
        return None
    return ("first run on this installation: compiling the simulation and μ kernels (numba), once; "
            "later runs load them from the cache ...")


def _has_index(folder: Path) -> bool:
    return folder.is_dir() and any(folder.rglob("*.nbi"))
