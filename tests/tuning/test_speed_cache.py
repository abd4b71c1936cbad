"""The disk cache of the identified plant (robust_pi.uncertain.cache) and the tune speed-ups.

The cache tests use a small hand-built uncertain plant (no identification, no sampled-data proof)
so they run in seconds; they write only under tmp_path (ROBUST_PI_CACHE). The cold/warm tune run
is a slow test.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from robust_pi.uncertain import UncertainHeadingPlant, UncertainParameter
from robust_pi.uncertain.cache import CacheUse, cache_dir, cache_key, entry_path, load, store
from robust_pi.uncertain.weighting.cover import Envelope
from robust_pi.uncertain.weighting.design import design_continuous_weight
from robust_pi.uncertain.summary import continuous_summary, discrete_summary
from robust_pi.uncertain.plant.discrete import discretise

TC = 0.005


@pytest.fixture(scope="module")
def plant_doc():
    envelope = Envelope(delay_deviation=0.009, neglected_lag=0.004, creep=0.05)
    weight, proof = design_continuous_weight(envelope)
    plant = UncertainHeadingPlant(k=UncertainParameter(name="k", nominal=0.85, lo=0.7, hi=1.0, unit="1"),
                                  tau=UncertainParameter(name="tau", nominal=0.03, lo=0.02, hi=0.04, unit="s"),
                                  delay_lo=0.005, delay_hi=0.009, neglected_lag=0.004, creep=0.05,
                                  weight=weight, cover=proof)
    disc = discretise(plant, TC, prove_sampled=False)
    doc = {"schema": "robust-pi/uncertain-plant@1", "identification": {"evidence": {"plants": 1}}, "calibration": {},
           "continuous": continuous_summary(plant), "discrete": discrete_summary(disc)}
    return disc, doc


@pytest.fixture()
def key(tmp_path, monkeypatch):
    monkeypatch.setenv("ROBUST_PI_CACHE", str(tmp_path / "cache"))
    return cache_key(scenario_sha256="ab" * 32, runs=16, seed=0, period=TC)


def test_cache_dir_follows_the_environment(key, tmp_path):
    assert cache_dir() == tmp_path / "cache"
    assert entry_path(key).parent == tmp_path / "cache"


def test_roundtrip_is_a_validated_hit(key, plant_doc):
    disc, doc = plant_doc
    assert load(key) == (None, CacheUse.MISS, None)
    store(key, doc)
    loaded, use, evidence = load(key)
    assert use is CacheUse.HIT and evidence == {"plants": 1}
    assert loaded.weight == disc.weight and loaded.delay_samples == disc.delay_samples
    assert loaded.cover.status is disc.cover.status and loaded.cover.proven
    a, b = loaded.lft(), disc.lft()
    for name in "ABCD":
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


def test_corrupt_entry_is_rejected(key, plant_doc):
    store(key, plant_doc[1])
    path = entry_path(key)
    path.write_text(path.read_text()[:-40])
    assert load(key) == (None, CacheUse.REJECTED, None)


def test_entry_for_another_key_is_rejected(key, plant_doc):
    path = store(key, plant_doc[1])
    doc = json.loads(path.read_text())
    doc["key"]["version"] = "0.0.0-other"
    path.write_text(json.dumps(doc))
    assert load(key) == (None, CacheUse.REJECTED, None)


@pytest.mark.parametrize("edit", ["weight", "status", "margin", "refuted"])
def test_tampered_entry_is_rejected(key, plant_doc, edit):
    path = store(key, plant_doc[1])
    doc = json.loads(path.read_text())
    d = doc["plant"]["discrete"]
    if edit == "weight":       # a smaller W_d no longer covers the envelope / the stored summary
        d["weight"]["num"] = [0.5 * v for v in d["weight"]["num"]]
    elif edit == "status":
        d["cover"]["sampled_data_ratio"] = 0.5 * d["cover"]["sampled_data_ratio"]
    elif edit == "margin":
        d["cover"]["margin"] = d["cover"]["margin"] + 0.1
    else:
        d["cover"]["sampled_data_status"] = "refuted"
    path.write_text(json.dumps(doc))
    assert load(key) == (None, CacheUse.REJECTED, None)


@pytest.mark.slow
def test_tune_cold_then_warm_cache_same_gains(tmp_path, monkeypatch):
    from robust_pi.cli.main import run

    import robust_pi.uncertain.cache as cache

    monkeypatch.setenv("ROBUST_PI_CACHE", str(tmp_path / "shipped-cache"))
    assert run(["tune", "--quiet", "--out", str(tmp_path / "shipped")]) == 0     # the package's entry
    monkeypatch.setenv("ROBUST_PI_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(cache, "SHIPPED_DIR", tmp_path / "no-shipped-plants")
    assert run(["tune", "--quiet", "--out", str(tmp_path / "cold")]) == 0
    assert run(["tune", "--quiet", "--out", str(tmp_path / "warm")]) == 0
    cold, warm, shipped = ((tmp_path / d / "gains.json").read_bytes() for d in ("cold", "warm", "shipped"))
    assert cold == warm == shipped
    assert "no disk cache entry" in (tmp_path / "cold" / "report.md").read_text()
    assert "loaded from the disk cache" in (tmp_path / "warm" / "report.md").read_text()
    assert "shipped entry" in (tmp_path / "shipped" / "report.md").read_text()


def test_key_changes_with_the_identification_code(key, monkeypatch):
    import robust_pi.uncertain.cache as cache

    assert key["code_sha256"] == cache.code_sha256()
    monkeypatch.setattr(cache, "CODE_PACKAGES", ("uncertain",))
    assert cache.code_sha256() != key["code_sha256"]
