"""robust_pi.io.fields: one key-path convention (dotted keys, [i] indices) and typed readers whose
errors name the file and the path."""

import math

import pytest

from robust_pi.errors import BadInputError
from robust_pi.io import fields as F
from robust_pi.io.jsonio import check_keys


def test_key_paths_join_keys_with_dots_and_indices_with_brackets():
    where = F.at("f.toml").at("objective").at("level_range").at(1)
    assert where.path == "objective.level_range[1]"
    assert str(where.error("bad")) == "f.toml: objective.level_range[1]: bad"
    assert str(F.at("f.toml").error("bad")) == "f.toml: bad"


@pytest.mark.parametrize("reader,value,message", [
    (F.number, "6", "expected a number, got a string ('6')"),
    (F.number, True, "expected a number, got a boolean"),
    (F.number, math.nan, "expected a finite number, got nan"),
    (F.positive, 0.0, "must be > 0, got 0.0"),
    (F.non_negative, -1.0, "must be >= 0, got -1.0"),
    (F.fraction, 0.5, "expected a small positive tolerance (< 0.5), got 0.5"),
    (F.string, "  ", "expected a non-empty string, got a string ('  ')"),
    (F.table, [1], "expected a table, got a list"),
    (F.positive_range, [2.0, 1.0], "empty range: lo = 2.0 is not below hi = 1.0"),
    (F.breakpoints, [0.0, 0.0], "breakpoints must be non-negative and strictly increasing"),
])
def test_readers_name_file_and_path(reader, value, message):
    with pytest.raises(BadInputError) as info:
        reader(value, F.at("x.json", "a.b"))
    assert (info.value.source, info.value.key) == ("x.json", "a.b")
    assert str(info.value) == f"x.json: a.b: {message}"


def test_list_entries_and_bounded_integers():
    with pytest.raises(BadInputError, match=r"x: r\[1\]: expected a number"):
        F.numbers([1.0, "y"], F.at("x", "r"))
    with pytest.raises(BadInputError, match=r"expected an integer in \[1, 20\], got 21"):
        F.integer(21, F.at("x", "n"), lo=1, hi=20)
    assert F.integer(3, F.at("x", "n")) == 3
    assert F.string("", F.at("x", "d"), empty=True) == ""


def test_json_and_toml_readers_share_the_key_check():
    with pytest.raises(BadInputError) as info:
        check_keys({"a": 1, "zz": 2}, ("a",), (), "g.json", "provenance")
    assert info.value.key == "provenance.zz" and "unknown key" in str(info.value)
    with pytest.raises(BadInputError, match="g.json: need: missing required key"):
        F.keys({}, ("need",), ("need",), F.at("g.json"))
