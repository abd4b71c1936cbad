"""single_threaded_blas keeps a thread count the user chose and sets 1 otherwise."""

from __future__ import annotations

from robust_pi.io.threads import VARIABLES, single_threaded_blas


def test_user_choice_is_kept_and_the_default_is_one(monkeypatch):
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "3")
    for name in VARIABLES[1:]:
        monkeypatch.delenv(name, raising=False)
    import os
    import sys

    assert single_threaded_blas() is ("numpy" not in sys.modules)    # can it still take effect?

    assert os.environ["OPENBLAS_NUM_THREADS"] == "3"
    assert all(os.environ[name] == "1" for name in VARIABLES[1:])
