"""The full-order D-K heading controller as ``robust-pi tune`` designs it, for ``robust-pi compare``.

Steps 1-3 of robust_pi.fullorder.run on the shipped formulation ``full-order-dk-v1``: the
uncertain plant and generalised plant G of the scenario (the identified plant from the disk cache,
robust_pi.uncertain.cache), the structured PI of the first D step, the classical D-K iteration
(robust_pi.fullorder.iteration). The controller is designed in discrete time at G's sample time,
the scenario's control period (the firmware's MCU rate), so K(z) is what the firmware runs; its
continuous w-plane image is recorded alongside. The design comes from the D-K cache
(robust_pi.fullorder.cache) when a valid entry exists, written by an earlier ``tune`` or
``compare`` on the same inputs. Neither certified nor re-verified beyond the cache's checks here:
the every-frequency certificate is ``robust-pi tune --formulation full-order-dk-v1.toml``'s.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

FORMULATION = "full-order-dk-v1.toml"


@dataclass(frozen=True, kw_only=True)
class DesignedController:
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    period: float
    order: int
    formulation: str
    seed: int
    cached: Path | None       #: the cache entry it came from, None when designed now


def formulation_path() -> Path:
    """The shipped full-order formulation."""
    from robust_pi.formulation.loader import default_formulation_path

    return default_formulation_path().parent / FORMULATION


def designed_controller(scenario, scenario_path: Path, *, log=None) -> DesignedController:
    """The full-order D-K controller of the shipped formulation on ``scenario`` (module docstring)."""
    from robust_pi.fullorder import cache
    from robust_pi.io.digest import sha256_file

    say = log or (lambda text: None)
    problem, form, key = design_inputs(scenario, scenario_path)
    seed, form_sha, scenario_sha = key["seed"], key["formulation_sha256"], sha256_file(scenario_path)
    hit = cache.load(key, problem)
    if hit is not None:
        say(f"full-order D-K controller from the cache ({hit.path})")
        A, B, C, D, where = hit.A, hit.B, hit.C, hit.D, hit.path
    else:
        say(f"no cached full-order controller: designing it as robust-pi tune --formulation {FORMULATION} does "
            "(structured PI, then classical D-K; about a minute) ...")
        A, B, C, D, document = design_now(problem, form, scenario_sha256=scenario_sha, formulation_sha256=form_sha,
                                          seed=seed)
        cache.store(key, document)
        where = None
    return DesignedController(A=A, B=B, C=C, D=D, period=float(problem.gp.period), order=int(np.shape(A)[0]),
                              formulation=form.name, seed=seed, cached=where)


def design_inputs(scenario, scenario_path: Path):
    """(problem, formulation, D-K cache key): the tuning problem of the shipped full-order formulation on
    ``scenario`` (identified plant from the disk cache) and the key its design is cached under."""
    from robust_pi.formulation.loader import load_formulation
    from robust_pi.fullorder import cache
    from robust_pi.io.digest import sha256_file
    from robust_pi.tuning.pipeline import build_problem

    path = formulation_path()
    form = load_formulation(path)
    seed = int(form.solver.seed)
    problem = build_problem(scenario, form, seed=seed, scenario_sha256=sha256_file(scenario_path))
    return problem, form, cache.cache_key(problem, formulation_sha256=sha256_file(path), seed=seed)


def design_now(problem, form, *, scenario_sha256: str, formulation_sha256: str, seed: int):
    """(A, B, C, D, controller@1 document) of steps 2-3 of robust_pi.fullorder.run (PI, then D-K)."""
    from robust_pi.export.controller import controller_document
    from robust_pi.fullorder.iteration import full_order_controller
    from robust_pi.fullorder.run import continuous_image, dk_options
    from robust_pi.tuning.pipeline import design_problem

    designed, d, _ = design_problem(problem, seed=seed)
    result, A, B, C, D = full_order_controller(designed, options=dk_options(form, (d.kp, d.ki), progress=False))
    T = designed.gp.period
    provenance = {"method": "full-order classical D-K (robust_pi.fullorder)", "scenario": problem.scenario.name,
                  "scenario_sha256": scenario_sha256, "formulation": form.name,
                  "formulation_sha256": formulation_sha256, "seed": int(seed), "note": result.note}
    document = controller_document(A, B, C, D, dt=T, mu_peak=result.mu_peak, provenance=provenance,
                                   continuous=continuous_image(A, B, C, D, T))
    return A, B, C, D, document
