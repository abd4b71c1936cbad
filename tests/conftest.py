"""Suite-wide settings: the identified-plant disk cache lives in a per-session temporary folder,
so tests never read or write the user's ~/.cache/robust-pi (robust_pi.uncertain.cache); property
tests are derandomised (the same examples on every run, no example database), so CI on a clean
checkout is reproducible. HYPOTHESIS_PROFILE=explore draws fresh random examples instead."""

import os

import pytest
from hypothesis import settings

settings.register_profile("reproducible", derandomize=True, database=None)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "reproducible"))


@pytest.fixture(scope="session", autouse=True)
def isolated_plant_cache(tmp_path_factory):
    previous = os.environ.get("ROBUST_PI_CACHE")
    os.environ["ROBUST_PI_CACHE"] = str(tmp_path_factory.mktemp("robust-pi-cache"))
    yield
    if previous is None:
        os.environ.pop("ROBUST_PI_CACHE", None)
    else:
        os.environ["ROBUST_PI_CACHE"] = previous
