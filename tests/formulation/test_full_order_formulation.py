"""The shipped full-order D-K formulation: byte-identical to the packaged copy, loads with its documented
values, maps onto the D-K options, and every misuse of ``[full_order]`` is bad input naming its key."""

from __future__ import annotations

from pathlib import Path

import pytest

from robust_pi.errors import BadInputError
from robust_pi.formulation.loader import FullOrderSpec, default_formulation_path, load_formulation
from robust_pi.fullorder.run import dk_options

REPO = Path(__file__).resolve().parents[2]
FULL = REPO / "formulations" / "full-order-dk-v1.toml"
DEFAULT = REPO / "formulations" / "robust-pi-v1.toml"


def test_shipped_full_order_formulation_is_byte_identical_to_the_repository_file():
    assert (default_formulation_path().parent / FULL.name).read_bytes() == FULL.read_bytes()


def test_full_order_formulation_loads_with_its_documented_values():
    f, pi = load_formulation(FULL), load_formulation(DEFAULT)
    assert f.is_full_order and not pi.is_full_order and pi.full_order is None
    assert (f.name, f.kind, f.controller.structure, f.objective.kind) == (
        "full-order-dk-v1", "fixed", "full-order", "robust-performance-mu")
    assert f.full_order == FullOrderSpec(first_d="tuned-pi", patience=2, fit_order=2, reduce=True)
    # the same problem as the default PI formulation: weights, grid and identification (so the same plant)
    assert (f.weights, f.frequency, f.identification) == (pi.weights, pi.frequency, pi.identification)


def test_dk_options_follow_the_formulation():
    f = load_formulation(FULL)
    o = dk_options(f, (15.0, 19.0), progress=False)
    assert (o.iterations, o.stall, o.patience, o.fit_order, o.reduce, o.initial_pi) == (
        f.solver.dk_iterations, f.solver.tolerance, 2, 2, True, (15.0, 19.0))


def _variant(tmp_path: Path, base: Path, old: str, new: str) -> Path:
    text = base.read_text()
    assert old in text
    path = tmp_path / "f.toml"
    path.write_text(text.replace(old, new, 1))
    return path


def test_identity_first_d_starts_unscaled(tmp_path):
    f = load_formulation(_variant(tmp_path, FULL, 'first_d = "tuned-pi"', 'first_d = "identity"'))
    assert dk_options(f, (15.0, 19.0), progress=False).initial_pi is None


def test_full_order_table_is_optional(tmp_path):
    text = FULL.read_text()
    path = tmp_path / "f.toml"
    path.write_text(text[:text.index("[full_order]")])
    assert load_formulation(path).full_order == FullOrderSpec()


@pytest.mark.parametrize("base,old,new,key,match", [
    (DEFAULT, "[solver]", "[full_order]\nfirst_d = \"identity\"\n\n[solver]", "full_order", "only allowed"),
    (FULL, 'kind = "robust-performance-mu"', 'kind = "multi-model-hinf"', "objective.kind", "robust-performance-mu"),
    (FULL, "goal = 1.0", "goal = 1.0\nperformance = \"maximise\"", "objective.performance", "performance 'fixed'"),
    (FULL, 'first_d = "tuned-pi"', 'first_d = "random"', "full_order.first_d", "unknown value"),
    (FULL, "fit_order = 2", "fit_order = 3", "full_order.fit_order", r"in \[0, 2\], got 3"),
    (FULL, "patience = 2", "patience = 0", "full_order.patience", r"in \[1, 50\], got 0"),
    (FULL, "reduce = true", "reduce = 1", "full_order.reduce", "true or false"),
    (FULL, "reduce = true", "reduce = true\nbogus = 1", "full_order.bogus", "unknown key"),
    (FULL, 'structure = "full-order"', 'structure = "full-order-pid"', "controller.structure", "unknown value"),
])
def test_bad_full_order_formulations_name_the_key(tmp_path, base, old, new, key, match):
    path = _variant(tmp_path, base, old, new)
    with pytest.raises(BadInputError, match=match) as info:
        load_formulation(path)
    assert info.value.key == key and info.value.source == str(path)
