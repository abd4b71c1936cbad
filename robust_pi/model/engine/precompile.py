"""Compile the simulation engine in a background process while the caller does other work.

The engine's one-time compile (numba, ``cache=True``: kernel.run_one and everything it calls)
is independent of the design and certification that precede the first simulation of a tune run,
so on a first run ``start()`` launches ``python -m robust_pi.model.engine.warmup``, which
compiles the kernel by simulating one control period of the nominal robot and lets numba write
it to its on-disk cache. The parent never compiles the engine itself while that process runs:
``wait()``, called by robust_pi.model.experiments before every kernel call, blocks until the
process has finished, after which numba loads the kernel from the cache instead of compiling it.
The compiled code is the same either way, so the results are too; if the process fails or numba
cannot cache, the parent compiles on its first call, as it would without this module.

numba allows this: each process compiles on its own, and numba writes a cache file under a
temporary name and renames it, so a reader never sees a partial file. Threads would not help:
numba compiles under one process-wide lock, mostly in Python, holding the GIL.
"""

from __future__ import annotations

import atexit
import os
import subprocess
import sys
from pathlib import Path

_running: dict = {}   # "process": the Popen of the compile, "say": the progress callback, "stop_registered"


def engine_cached() -> bool:
    """True when numba's cache holds a ``run_one`` compiled for this source and this CPU: an entry of
    its index file (source stamp checked on load) whose key carries this machine's codegen tuple
    (numba.core.caching: IndexDataCacheFile, Cache._index_key)."""
    from robust_pi.model.engine.kernel import run_one

    try:
        magic = run_one.targetctx.codegen().magic_tuple()
        return any(key[1] == magic for key in run_one._cache._cache_file._load_index())
    except Exception:   # another numba layout: say not cached (then the process costs its start only)
        return False


def start(say=None) -> bool:
    """Launch the background compile unless the engine is cached or one already runs; True if launched.
    ``say`` (text -> None) is told when ``wait`` has to wait."""
    if _running.get("process") is not None or engine_cached():
        return False
    package_root = str(Path(__file__).resolve().parents[3])   # this robust_pi, not another on sys.path or in the cwd
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (package_root, env.get("PYTHONPATH")) if p)
    if env.get("NUMBA_CACHE_DIR"):   # the child runs elsewhere: the same cache folder, not one relative to its cwd
        env["NUMBA_CACHE_DIR"] = os.path.abspath(env["NUMBA_CACHE_DIR"])
    try:
        process = subprocess.Popen([sys.executable, "-m", "robust_pi.model.engine.warmup"], env=env,
                                   cwd=package_root, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                   stderr=subprocess.DEVNULL)
    except OSError:
        return False
    if "stop_registered" not in _running:    # first launch in this process
        atexit.register(_stop)
    _running.update(process=process, say=say, stop_registered=True)
    return True


def wait() -> None:
    """Block until a background compile started by ``start`` has finished (no-op otherwise)."""
    process = _running.pop("process", None)
    if process is None:
        return
    say = _running.pop("say", None)
    if process.poll() is None and say is not None:
        say("waiting for the one-time compilation of the simulation kernels (background process) ...")
    process.wait()


def _stop() -> None:
    """At exit: end a compile the run no longer needs (the next first run starts another)."""
    process = _running.pop("process", None)
    if process is not None and process.poll() is None:
        process.terminate()
        process.wait()
