"""The notebooks share the default scenario's identified plant through the package's disk cache
(robust_pi.uncertain.cache; tests/conftest.py points ``ROBUST_PI_CACHE`` at a per-session folder,
which the notebook kernels and their subprocesses inherit). Identifying it once here, as the first
``robust-pi tune`` on a machine does, keeps that one-time cost out of each notebook's run."""

import pytest


@pytest.fixture(scope="session")
def identified_default_plant():
    from robust_pi.formulation import default_formulation_path, load_formulation
    from robust_pi.io.digest import sha256_file
    from robust_pi.scenario import default_scenario_path, load_scenario
    from robust_pi.uncertain.cache import identified_discrete_plant

    path = default_scenario_path()
    spec = load_formulation(default_formulation_path()).identification
    disc, use, _ = identified_discrete_plant(load_scenario(path), scenario_sha256=sha256_file(path), runs=spec.runs,
                                             seed=0, corners=spec.corners)
    return use
