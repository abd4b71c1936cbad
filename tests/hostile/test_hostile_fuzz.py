"""Property: every loader, given a mutated valid document, either accepts it or raises
``BadInputError`` naming the file and a key; never another exception.

Mutations (one to three per example, anywhere in the document tree): drop a key, rename it, give
a value of another type (None, bool, int, float including nan and inf, text, list, table), or
change the shape of a list (drop, repeat or wrap an entry, flatten a matrix). The documents are
the valid inputs of the corpus generator (make_corpus.py) and the shipped scenario and
formulation. Examples are derandomised (tests/conftest.py).
"""

from __future__ import annotations

import copy
import json
import sys
import tomllib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from robust_pi.certificate.check.schema import certificate_from_json
from robust_pi.errors import BadInputError
from robust_pi.export.controller import read_controller
from robust_pi.io.jsonio import load_json
from robust_pi.mu.problem import parse_mu_problem
from robust_pi.scenario.loader import parse_scenario
from robust_pi.synthesis.plant_io import plant_from_json
from robust_pi.formulation import parse_formulation
from robust_pi.export.gains_reader import read_gains

sys.path.insert(0, str(Path(__file__).resolve().parent))
import make_corpus as base  # noqa: E402  (the valid documents the corpus is made from)

SOURCE = "fuzzed.json"
EXAMPLES = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])

SCALARS = st.one_of(st.none(), st.booleans(), st.integers(-10**30, 10**30),
                    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=4))
VALUES = st.one_of(SCALARS, st.lists(SCALARS, max_size=3), st.lists(st.lists(st.floats(), max_size=3), max_size=3),
                   st.dictionaries(st.text(max_size=3), SCALARS, max_size=2))


def _paths(node, prefix=()):
    """Every position in a JSON-like tree, as a tuple of keys and indices."""
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    for key, child in items:
        yield prefix + (key,)
        yield from _paths(child, prefix + (key,))


def _parent(doc, path):
    for step in path[:-1]:
        doc = doc[step]
    return doc


@st.composite
def mutated(draw, valid: dict) -> dict:
    doc = copy.deepcopy(valid)
    for _ in range(draw(st.integers(1, 3))):
        paths = list(_paths(doc))
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent, last = _parent(doc, path), path[-1]
        operation = draw(st.sampled_from(("drop", "rename", "value", "shape")))
        if operation == "drop":
            del parent[last]
        elif operation == "rename" and isinstance(parent, dict):
            parent[draw(st.text(min_size=1, max_size=6))] = parent.pop(last)
        elif operation == "shape" and isinstance(parent[last], list) and parent[last]:
            entries = parent[last]
            parent[last] = draw(st.sampled_from((entries[1:], entries + entries[-1:], [entries],
                                                 entries[0] if isinstance(entries[0], list) else [entries[0]])))
        else:
            parent[last] = draw(VALUES)
    return doc


def _refused_properly(load, doc) -> None:
    try:
        load(doc)
    except BadInputError as exc:
        assert exc.source == SOURCE and exc.key, f"BadInputError without file or key: {exc}"


def _toml_doc(path: Path) -> dict:
    return tomllib.loads(path.read_text(encoding="utf-8"))


@EXAMPLES
@given(doc=st.one_of(mutated(base.MU_MATRIX), mutated(base.MU_SYSTEM)))
def test_mu_problem_loader(doc):
    _refused_properly(lambda d: parse_mu_problem(d, SOURCE), doc)


@EXAMPLES
@given(doc=mutated(base.PLANT))
def test_plant_loader(doc):
    _refused_properly(lambda d: plant_from_json(d, SOURCE), doc)


@EXAMPLES
@given(doc=mutated(_toml_doc(base.ROOT / "scenarios" / "mecanum-heading-v1.toml")))
def test_scenario_loader(doc):
    _refused_properly(lambda d: parse_scenario(d, SOURCE), doc)


@EXAMPLES
@given(doc=mutated(_toml_doc(base.ROOT / "formulations" / "robust-pi-v1.toml")))
def test_formulation_loader(doc):
    _refused_properly(lambda d: parse_formulation(d, source=SOURCE), doc)


@EXAMPLES
@given(doc=mutated(base.CERTIFICATE))
def test_certificate_reader(doc):
    _refused_properly(lambda d: certificate_from_json(d, SOURCE), doc)


@pytest.fixture(scope="module")
def fuzz_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz")


def _file_loader(folder: Path, reader):
    def load(doc):
        path = folder / SOURCE
        path.write_text(json.dumps(doc), encoding="utf-8")
        try:
            return reader(str(path))
        except BadInputError as exc:   # the file readers name the path they were given
            assert exc.source == str(path), exc
            raise BadInputError(str(exc), source=SOURCE, key=exc.key) from None

    return load


@EXAMPLES
@given(doc=mutated(base.GAINS))
def test_gains_reader(fuzz_dir, doc):
    _refused_properly(_file_loader(fuzz_dir, lambda p: read_gains(p, control_period=0.005)), doc)


@EXAMPLES
@given(doc=mutated(base.CONTROLLER))
def test_controller_reader(fuzz_dir, doc):
    _refused_properly(_file_loader(fuzz_dir, read_controller), doc)


@EXAMPLES
@given(text=st.binary(max_size=60).map(lambda b: b.decode("utf-8", "replace")),
       valid=st.sampled_from([json.dumps(base.GAINS), json.dumps(base.MU_MATRIX)]), cut=st.integers(0, 200))
def test_json_text_mutations(fuzz_dir, text, valid, cut):
    """Text spliced into a valid document: load_json accepts only an object of finite numbers."""
    path = fuzz_dir / "spliced.json"
    path.write_text(valid[:cut] + text + valid[cut:], encoding="utf-8")
    try:
        document = load_json(path)
    except BadInputError as exc:
        assert exc.source == str(path)
        return
    assert isinstance(document, dict)
    json.dumps(document, allow_nan=False)   # raises ValueError on a NaN or an infinity
