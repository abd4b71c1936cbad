"""The package's shipped identified plants (robust_pi/data/plants/): current for this source,
loaded only after the same validation as the user's cache, never used when tampered with.

When this fails after an edit of robust_pi/model, robust_pi/scenario or robust_pi/uncertain, run
``python -m robust_pi.uncertain.ship`` to re-identify and rewrite the entries.
"""

from __future__ import annotations

import json
import shutil

import pytest

import robust_pi.uncertain.cache as cache
from robust_pi.uncertain.cache import SHIPPED_DIR, CacheUse, entry_name, load
from robust_pi.uncertain.ship import shipped_keys


@pytest.fixture
def empty_user_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("ROBUST_PI_CACHE", str(tmp_path / "user-cache"))


def test_shipped_entries_are_those_of_this_source():
    shipped = {p.name for p in SHIPPED_DIR.glob("plant-*.json")}
    expected = {entry_name(key) for key in shipped_keys()}
    assert shipped == expected, "stale shipped plants: run python -m robust_pi.uncertain.ship"


def test_shipped_entry_is_loaded_validated(empty_user_cache):
    for key in shipped_keys():
        disc, use, evidence = load(key)
        assert use is CacheUse.SHIPPED and disc.cover.proven and evidence["plants"] >= key["runs"]


def test_tampered_shipped_entry_is_not_used(empty_user_cache, tmp_path, monkeypatch):
    key = shipped_keys()[0]
    copy = tmp_path / "plants"
    copy.mkdir()
    shutil.copy(SHIPPED_DIR / entry_name(key), copy / entry_name(key))
    path = copy / entry_name(key)
    doc = json.loads(path.read_text())
    weight = doc["plant"]["discrete"]["weight"]
    weight["num"] = [0.5 * v for v in weight["num"]]       # a weight too small to cover the envelope
    path.write_text(json.dumps(doc))
    monkeypatch.setattr(cache, "SHIPPED_DIR", copy)
    assert load(key) == (None, CacheUse.MISS, None)
