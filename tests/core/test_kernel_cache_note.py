"""The first-run note: printed exactly when numba's cache holds no index for the kernel folders."""

from robust_pi.io.kernel_cache import first_run_note, kernels_cached


def test_empty_numba_cache_dir_means_a_compile_note(tmp_path, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    assert not kernels_cached() and "compiling" in first_run_note()


def test_cache_with_indexes_means_no_note(tmp_path, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    (tmp_path / "engine").mkdir()
    (tmp_path / "engine" / "kernel.step-10.py311.nbi").write_bytes(b"")
    assert kernels_cached() and first_run_note() is None
