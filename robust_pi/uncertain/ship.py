"""Write the package's shipped identified-plant entries: ``python -m robust_pi.uncertain.ship``.

For the default scenario and the shipped formulations, identify (identify.py, calibrate) with
each formulation's ``[identification]`` runs and corners and its solver seed (tune's default),
and write the ``robust-pi/plant-cache@1`` entry into ``robust_pi/data/plants/`` under the same key
and name the user's cache uses (cache.py). Entries from an earlier source are removed: their key
carries the old source hash, so they could never be used. Run it after any change to
robust_pi/model, robust_pi/scenario or robust_pi/uncertain (tests/uncertain/test_shipped_plants.py
says when they are stale).
"""

from __future__ import annotations

import sys

from robust_pi.io.atomic import atomic_write_text, dumps_json

#: the shipped formulations (robust_pi/data/formulations/) whose identification is shipped
FORMULATIONS = ("robust-pi-v1.toml", "robust-pi-maxkp-v1.toml")


def shipped_keys() -> list[dict]:
    """The cache key of every shipped (default scenario, formulation) pair, with the current source
    hash; pairs with the same identification share one key."""
    from robust_pi.formulation.loader import default_formulation_path, load_formulation
    from robust_pi.io.digest import sha256_file
    from robust_pi.scenario import load_scenario
    from robust_pi.scenario.registry import default_scenario_path
    from robust_pi.uncertain.cache import cache_key

    path = default_scenario_path()
    scenario = load_scenario(path)
    keys = []
    for name in FORMULATIONS:
        formulation = load_formulation(default_formulation_path().parent / name)
        spec = formulation.identification
        key = cache_key(scenario_sha256=sha256_file(path), runs=spec.runs, seed=formulation.solver.seed,
                        period=float(scenario.firmware.control_period.value), corners=spec.corners)
        if key not in keys:
            keys.append(key)
    return keys


def write_shipped() -> list[str]:
    """Identify and write every shipped entry; remove stale ones. Returns the written file names."""
    from robust_pi.scenario import load_scenario
    from robust_pi.scenario.registry import default_scenario_path
    from robust_pi.uncertain.cache import SCHEMA, SHIPPED_DIR, entry_name
    from robust_pi.uncertain.identification.identify import calibrate, identify_heading_ranges
    from robust_pi.uncertain.summary import identification_document

    SHIPPED_DIR.mkdir(parents=True, exist_ok=True)
    scenario = load_scenario(default_scenario_path())
    written = []
    for key in shipped_keys():
        ranges = identify_heading_ranges(scenario, runs=key["runs"], seed=key["seed"], corners=key["corners"])
        document = identification_document(ranges, calibrate(ranges))
        name = entry_name(key)
        atomic_write_text(SHIPPED_DIR / name, dumps_json({"schema": SCHEMA, "key": key, "plant": document}))
        written.append(name)
    for stale in SHIPPED_DIR.glob("plant-*.json"):
        if stale.name not in written:
            stale.unlink()
    return written


if __name__ == "__main__":
    for name in write_shipped():
        print(f"wrote robust_pi/data/plants/{name}")
    sys.exit(0)
