"""Every file of the hostile-input corpus, through the CLI in process: exit 2, one line naming the
file and the key path, no traceback, nothing written (corpus/MANIFEST.toml, make_corpus.py).

A hostile file must be refused before any computation starts: the verbs' computations (tuning,
simulation, mu sweep, synthesis, the plant identification of compare) are replaced by a stub that
raises ``ComputationStarted``, so an accepted file fails its case at once instead of running a
tuning for minutes.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import pytest

from robust_pi.cli.main import run

CORPUS = Path(__file__).resolve().parent / "corpus"
CASES = tomllib.loads((CORPUS / "MANIFEST.toml").read_text(encoding="utf-8"))["case"]


class ComputationStarted(Exception):
    """The hostile file was accepted: the verb went on to compute."""


#: (module, attribute) of each verb's computation, called only after its inputs were read.
COMPUTATIONS = (("robust_pi.tuning.run", "run_tune"), ("robust_pi.cli.simulate_cmd", "run_job"),
                ("robust_pi.cli.mu_cmd", "mu_bounds"), ("robust_pi.cli.mu_cmd", "mu_sweep"),
                ("robust_pi.cli.hinfstruct_cmd", "hinfstruct"), ("robust_pi.cli.compare_cmd", "_problem"))


@pytest.fixture
def no_computation(monkeypatch):
    import importlib

    def started(*args, **kwargs):
        raise ComputationStarted("the hostile file was accepted and the computation started")

    for module, name in COMPUTATIONS:
        monkeypatch.setattr(importlib.import_module(module), name, started)


def _param(case: dict):
    marks = [pytest.mark.xfail(strict=True, reason=case["known_failure"])] if "known_failure" in case else []
    return pytest.param(case, id=case["file"], marks=marks)


def test_corpus_is_large_and_covers_every_kind():
    kinds = {case["kind"] for case in CASES}
    assert len(CASES) >= 40
    assert kinds == {"mu", "plant", "scenario", "formulation", "gains", "controller", "certificate"}
    assert {p.relative_to(CORPUS).as_posix() for p in CORPUS.rglob("*") if p.is_file()} - {"MANIFEST.toml"} \
        == {case["file"] for case in CASES}


@pytest.mark.parametrize("case", [_param(c) for c in CASES])
def test_hostile_file_exits_2_naming_file_and_key(case, tmp_path, capsys, no_computation):
    path = CORPUS / case["file"]
    out = tmp_path / "out"
    before = sorted(CORPUS.rglob("*"))
    code = run([arg.replace("{file}", str(path)).replace("{out}", str(out)) for arg in case["args"]])
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    message = captured.err.strip()
    assert code == case["exit"], message
    assert "\n" not in message, message
    assert re.search(case["match"].replace(r"\{file\}", re.escape(str(path))), message), message
    assert case["key"] in message
    assert captured.out == ""
    assert list(tmp_path.iterdir()) == [] and sorted(CORPUS.rglob("*")) == before


@pytest.mark.parametrize("text, key", [
    ('{"x": 1e308, "y": -1e-308, "z": 5e-324}', None),        # huge and tiny finite numbers are JSON numbers
    ('{"x": [1, NaN]}', "x[1]"), ('{"x": {"y": -Infinity}}', "x.y"), ('{"x": 1e309}', "x"),
    ('{"a": {"b": 1, "b": 2}}', "a.b"), ('{"a": [{"b": 1}, {"c": 1, "c": 1}]}', "a[1].c"),
])
def test_load_json_number_and_key_policy(tmp_path, text, key):
    """Python's json accepts NaN, Infinity, 1e309 (= inf) and repeated keys; load_json refuses them
    at their key path. Finite magnitudes, however huge or tiny, are left to each loader's limits."""
    from robust_pi.errors import BadInputError
    from robust_pi.io.jsonio import load_json

    path = tmp_path / "doc.json"
    path.write_text(text, encoding="utf-8")
    if key is None:
        assert load_json(path) == {"x": 1e308, "y": -1e-308, "z": 5e-324}
        return
    with pytest.raises(BadInputError) as caught:
        load_json(path)
    assert caught.value.source == str(path) and caught.value.key == key
