"""Formulations: what is asked of the heading PI, as data (docs/scenarios.md §formulation-file).

A formulation TOML file (``schema = "robust-pi/formulation@1"``) holds the controller structure
(the study's incremental PI at the scenario's control period), the weights (W_p on the heading's
response to the slip disturbance at the plant input, W_u on the control effort, a scale on the
identified unmodelled-dynamics weight W_d, rate-additive at the control period), the objective kind, the frequency range, and solver
settings, and how the uncertain plant is identified (``[identification]``: the number of random
draws, the one place it is set). ``load_formulation`` is the single gatekeeper: unknown keys, wrong types, a non-proper
or unstable weight, an empty frequency range, an unknown objective kind, or a schedule grid in a
fixed-gain formulation are ``BadInputError`` naming the file and the key path.

``controller.structure = "full-order"`` (with the optional ``[full_order]`` table, ``FullOrderSpec``)
asks for the study's full-order D-K controller instead of the PI (robust_pi.fullorder.run);
it needs kind "fixed", objective kind "robust-performance-mu" and performance "fixed".

Objective kinds (their math is in ``robust_pi.tuning.multimodel`` and ``robust_pi.tuning.musyn``):

* ``multi-model-hinf``: min over (Kp, Ki) of max over the parameter corners of the weighted H∞
  norm of [W_p P S; W_u T] from the slip disturbance (nominal complex block Δ_c = 0).
* ``robust-performance-mu``: min over (Kp, Ki) of the peak over frequency of the mixed μ of the
  closed loop with the real parameter blocks, the complex W_m block and a full complex
  performance block (robust performance theorem, Zhou, Doyle & Glover 1996, Thm 11.9). With
  ``objective.performance = "maximise"`` the weight W_p is scaled by the largest level α for which
  that μ reaches the goal (``robust_pi.tuning.level``).
* ``robust-stability-max-kp``: maximise Kp subject to the grid peak of the robust-stability μ (uncertainty
  blocks only) <= goal, the heading step (largest Ki within ``kp_slack`` of the largest Kp) as the soft
  goal (MIGO-style, ``robust_pi.tuning.migo``); with ``performance = "maximise"`` the certificate is then
  about the largest level of W_p with robust performance at those gains.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, replace
from pathlib import Path

from robust_pi.errors import BadInputError
from robust_pi.io import fields as T
from robust_pi.tuning.weights import TransferWeight, parse_weight

OBJECTIVE_KINDS = ("multi-model-hinf", "robust-performance-mu", "robust-stability-max-kp")
#: ``incremental-pi``: the study's fixed-gain PI (what ``tune`` tunes by default); ``full-order``: the
#: study's full-order controller by classical D-K iteration (robust_pi.fullorder), compared with the PI.
STRUCTURES = ("incremental-pi", "full-order")
FIRST_D = ("tuned-pi", "identity")
PERFORMANCE_MODES = ("fixed", "maximise")
KINDS = ("fixed", "scheduled")


@dataclass(frozen=True, kw_only=True)
class ControllerSpec:
    """Incremental PI, C(z) = Kp + Ki·T_c/(1 − z⁻¹); yaw-rate correction = −value (docs/firmware.md §conventions).

    With ``structure = "full-order"`` the ranges are those of the structured PI the full-order
    controller is compared with (and, with ``full_order.first_d = "tuned-pi"``, started from)."""

    structure: str
    kp_range: tuple[float, float]
    ki_range: tuple[float, float]


@dataclass(frozen=True, kw_only=True)
class WeightSpec:
    performance: TransferWeight
    effort: TransferWeight
    uncertainty_scale: float


@dataclass(frozen=True, kw_only=True)
class ObjectiveSpec:
    """``performance``: "fixed" (the weights as written) or "maximise" (the largest level α in
    ``level_range`` with robust performance for α·W_p, ``level_steps`` bisection steps; level.py)."""

    kind: str
    goal: float
    performance: str = "fixed"
    level_range: tuple[float, float] = (1.0, 64.0)
    level_steps: int = 5
    kp_slack: float = 0.05        # robust-stability-max-kp: Ki is maximised among Kp >= (1 - kp_slack) Kp_max
    search_points: int = 16       # robust-stability-max-kp: grid points per gain axis (migo.py)


@dataclass(frozen=True, kw_only=True)
class FrequencySpec:
    """Design grid: ``points`` log-spaced frequencies in [lo, hi] rad/s (hi clipped to π/T_c)."""

    lo: float
    hi: float
    points: int


@dataclass(frozen=True, kw_only=True)
class SolverSpec:
    restarts: int
    seed: int
    dk_iterations: int
    tolerance: float
    certificate_eps: float


#: ``[identification] pole_map`` values (IdentificationSpec).
POLE_MAPS = ("linear", "rational")
#: ``[identification] misfit`` values (IdentificationSpec).
MISFITS = ("rate-additive", "relative", "relative-delay")


@dataclass(frozen=True, kw_only=True)
class IdentificationSpec:
    """How the uncertain plant is identified on the slip plant (robust_pi.uncertain.identification.identify).

    ``runs``: seeded uniform draws of the scenario's ranges, fitted together with the nominal set
    and the box's corners (robust_pi.uncertain.identification.corners), each also on the low-mu patch. The one
    place this number is set: 16 draws keep identification with corners under half a minute cold.
    ``corners``: also fit the box's extreme plants (one-at-a-time screening + directional corners),
    so that the set covers the scenario's corners and not only what random draws reach.
    ``pole_map``: "linear" (the discrete pole affine in its normalised delta, robust_pi.uncertain.plant.discrete)
    or "rational" (the same set with the pole a rational function of delta that never reaches z = 1,
    robust_pi.uncertain.plant.pole_map: no controller-independent mu floor at DC).
    ``misfit``: "rate-additive" (the class misfit inside the one rate-additive weight W_d,
    robust_pi.uncertain.plant.discrete) or "relative" (the misfit as its own complex block relative to the
    wheel loop's rate response, W_d proven for the rest: robust_pi.tuning.split_misfit) or "relative-delay"
    (the delay's error carried in the relative block too, with a frequency-dependent W_r and a high-pass W_d
    proven together: robust_pi.tuning.relative_delay).
    """

    runs: int = 16
    corners: bool = False
    pole_map: str = "linear"
    misfit: str = "rate-additive"


@dataclass(frozen=True, kw_only=True)
class FullOrderSpec:
    """Options of the full-order classical D-K (robust_pi.fullorder.iteration.DkOptions), read from
    ``[full_order]`` of a ``structure = "full-order"`` formulation (docs/scenarios.md §formulation-full-order).

    ``first_d``: "tuned-pi" takes the first D step on the tuned structured PI's loop (the first H∞
    problem then already contains a controller as good as that PI in the scaled norm), "identity"
    starts unscaled (D = I). ``patience``: iterations without a relative decrease of the verified μ
    above ``solver.tolerance`` before stopping. ``fit_order``: the largest order (0..2) of the fitted
    D scalings. ``reduce``: try balanced truncation, kept only if its verified μ is within 1 %."""

    first_d: str = "tuned-pi"
    patience: int = 2
    fit_order: int = 2
    reduce: bool = True


@dataclass(frozen=True, kw_only=True)
class JointDesignSpec:
    """``[schedule.joint]``: the joint CasADi design of all cells (robust_pi.schedule_design.joint): the
    smoothness weight λ between neighbouring cells, the per-cell weights of log Kp and log Ki (one row per
    e_y breakpoint), the points per axis of the robust-stability map, and the per-cell levels ℓ (a cell is
    held to μ_RS <= ℓ · bound; chosen by robust_pi.schedule_design.outer on the nonlinear outcome)."""

    smoothness: float
    kp_weight: tuple[tuple[float, ...], ...]
    ki_weight: tuple[tuple[float, ...], ...]
    map_points: int = 20
    level: tuple[tuple[float, ...], ...] | None = None   #: ℓ per cell (> 0), None: all 1


@dataclass(frozen=True, kw_only=True)
class ScheduleSpec:
    """The schedule grid (|e_y| rad, |Δe_y| rad per period) and, for ``tune``, the node gains
    ``kp`` (1/s) and ``ki`` (1/s^2), one row per e_y breakpoint; ``sector_frequency`` (rad/s) is where
    the per-cell effective-gain sector is measured (robust_pi.schedule_design.sector)."""

    e_breakpoints: tuple[float, ...]
    de_breakpoints: tuple[float, ...]
    kp: tuple[tuple[float, ...], ...] | None = None
    ki: tuple[tuple[float, ...], ...] | None = None
    sector_frequency: float = 15.0
    joint: JointDesignSpec | None = None      #: ``[schedule.joint]``: tune designs the table (schedule_design.joint)


@dataclass(frozen=True, kw_only=True)
class Formulation:
    name: str
    kind: str
    description: str
    controller: ControllerSpec
    weights: WeightSpec
    objective: ObjectiveSpec
    frequency: FrequencySpec
    solver: SolverSpec
    schedule: ScheduleSpec | None
    source: str
    identification: IdentificationSpec = IdentificationSpec()
    full_order: FullOrderSpec | None = None     # set exactly when controller.structure == "full-order"

    @property
    def is_full_order(self) -> bool:
        return self.controller.structure == "full-order"


def default_formulation_path() -> Path:
    """The shipped default formulation (byte-identical to formulations/robust-pi-v1.toml).

    robust-pi-maxkp-v1 (largest Kp with robust stability, robust_pi.tuning.migo) ships beside it:
    on mecanum-heading-v1 its gains hold the split-friction launch better and turn more slowly
    (benchmarks/README.md, "outcome design"), a trade the engineer chooses with --formulation."""
    return Path(__file__).resolve().parent.parent / "data" / "formulations" / "robust-pi-v1.toml"


def load_formulation(path: str | Path) -> Formulation:
    """Read and validate a formulation file; every error names the file and key path."""
    source = str(path)
    try:
        doc = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except OSError as exc:
        raise BadInputError(f"cannot read file ({exc.strerror})", source=source) from None
    except tomllib.TOMLDecodeError as exc:
        raise BadInputError(f"TOML syntax error: {exc}", source=source) from None
    return parse_formulation(doc, source=source)


def parse_formulation(doc: dict, *, source: str) -> Formulation:
    """Validate a parsed TOML document (see the module docstring)."""
    if str(doc.get("schema", "")).startswith("robust-pi/scenario@"):
        raise BadInputError("this is a scenario file (robust-pi/scenario@…), not a formulation: pass it as the "
                            "SCENARIO argument", source=source, key="schema")
    T.keys(doc, ("schema", "name", "kind", "description", "controller", "weights", "objective",
                 "frequency", "solver", "schedule", "identification", "full_order"), ("schema", "name", "kind", "controller", "weights",
                 "objective", "frequency", "solver"), T.at(source, ""))
    if doc["schema"] != "robust-pi/formulation@1":
        raise BadInputError(f"expected 'robust-pi/formulation@1', got {doc['schema']!r}", source=source, key="schema")
    kind = T.choice(doc["kind"], KINDS, T.at(source, "kind"))
    schedule = _schedule(doc.get("schedule"), kind, source)
    form = Formulation(
        name=T.string(doc["name"], T.at(source, "name")), kind=kind,
        description=T.string(doc.get("description", ""), T.at(source, "description"), empty=True),
        controller=_controller(T.table(doc["controller"], T.at(source, "controller")), source),
        weights=_weights(T.table(doc["weights"], T.at(source, "weights")), source),
        objective=_objective(T.table(doc["objective"], T.at(source, "objective")), source),
        frequency=_frequency(T.table(doc["frequency"], T.at(source, "frequency")), source),
        solver=_solver(T.table(doc["solver"], T.at(source, "solver")), source),
        schedule=schedule, source=source,
        identification=_identification(T.table(doc.get("identification", {}), T.at(source, "identification")), source),
    )
    return replace(form, full_order=_full_order(doc.get("full_order"), form, source))


def _full_order(value: object, form: Formulation, source: str) -> FullOrderSpec | None:
    """``[full_order]`` (optional, defaults of FullOrderSpec) of a full-order formulation; refused in any other.

    The full-order D-K minimises the robust-performance μ of fixed weights for a fixed-gain loop, so
    it needs kind "fixed", objective kind "robust-performance-mu" and performance "fixed"."""
    if not form.is_full_order:
        if value is not None:
            raise BadInputError("a [full_order] table is only allowed with controller.structure = 'full-order'",
                                source=source, key="full_order")
        return None
    for ok, key, words in ((form.kind == "fixed", "kind", "kind 'fixed'"),
                           (form.objective.kind == "robust-performance-mu", "objective.kind",
                            "objective kind 'robust-performance-mu'"),
                           (form.objective.performance == "fixed", "objective.performance", "performance 'fixed'")):
        if not ok:
            raise BadInputError(f"controller.structure = 'full-order' needs {words}", source=source, key=key)
    t = T.table(value if value is not None else {}, T.at(source, "full_order"))
    T.keys(t, ("first_d", "patience", "fit_order", "reduce"), (), T.at(source, "full_order"))
    reduce = t.get("reduce", FullOrderSpec.reduce)
    if not isinstance(reduce, bool):
        raise BadInputError(f"expected true or false, got {reduce!r}", source=source, key="full_order.reduce")
    return FullOrderSpec(
        first_d=T.choice(t.get("first_d", FullOrderSpec.first_d), FIRST_D, T.at(source, "full_order.first_d")),
        patience=T.integer(t.get("patience", FullOrderSpec.patience), T.at(source, "full_order.patience"), lo=1, hi=50),
        fit_order=T.integer(t.get("fit_order", FullOrderSpec.fit_order), T.at(source, "full_order.fit_order"),
                            lo=0, hi=2),
        reduce=reduce)


def _identification(t: dict, source: str) -> IdentificationSpec:
    T.keys(t, ("runs", "corners", "pole_map", "misfit"), (), T.at(source, "identification"))
    corners = t.get("corners", IdentificationSpec.corners)
    if not isinstance(corners, bool):
        raise BadInputError(f"expected true or false, got {corners!r}", source=source, key="identification.corners")
    pole_map = t.get("pole_map", IdentificationSpec.pole_map)
    if pole_map not in POLE_MAPS:
        raise BadInputError(f"expected one of {', '.join(POLE_MAPS)}, got {pole_map!r}", source=source,
                            key="identification.pole_map")
    misfit = t.get("misfit", IdentificationSpec.misfit)
    if misfit not in MISFITS:
        raise BadInputError(f"expected one of {', '.join(MISFITS)}, got {misfit!r}", source=source,
                            key="identification.misfit")
    return IdentificationSpec(runs=T.integer(t.get("runs", IdentificationSpec.runs), T.at(source, "identification.runs"),
                                             lo=1, hi=1000), corners=corners, pole_map=pole_map, misfit=misfit)


def _controller(t: dict, source: str) -> ControllerSpec:
    T.keys(t, ("structure", "kp_range", "ki_range"), ("structure", "kp_range", "ki_range"), T.at(source, "controller"))
    return ControllerSpec(
        structure=T.choice(t["structure"], STRUCTURES, T.at(source, "controller.structure")),
        kp_range=T.positive_range(t["kp_range"], T.at(source, "controller.kp_range")),
        ki_range=T.positive_range(t["ki_range"], T.at(source, "controller.ki_range")),
    )


def _weights(t: dict, source: str) -> WeightSpec:
    T.keys(t, ("performance", "effort", "uncertainty_scale"), ("performance", "effort"), T.at(source, "weights"))
    return WeightSpec(
        performance=parse_weight(t["performance"], source=source, key="weights.performance"),
        effort=parse_weight(t["effort"], source=source, key="weights.effort"),
        uncertainty_scale=T.positive(t.get("uncertainty_scale", 1.0), T.at(source, "weights.uncertainty_scale")),
    )


def _objective(t: dict, source: str) -> ObjectiveSpec:
    T.keys(t, ("kind", "goal", "performance", "level_range", "level_steps", "kp_slack", "search_points"), ("kind",),
           T.at(source, "objective"))
    kind = T.choice(t["kind"], OBJECTIVE_KINDS, T.at(source, "objective.kind"))
    performance = T.choice(t.get("performance", "fixed"), PERFORMANCE_MODES, T.at(source, "objective.performance"))
    if performance == "maximise" and kind == "multi-model-hinf":
        raise BadInputError("performance = 'maximise' needs objective kind 'robust-performance-mu' or "
                            "'robust-stability-max-kp'",
                            source=source, key="objective.performance")
    level_range = T.positive_range(t.get("level_range", [1.0, 64.0]), T.at(source, "objective.level_range"))
    return ObjectiveSpec(kind=kind, goal=T.positive(t.get("goal", 1.0), T.at(source, "objective.goal")),
                         performance=performance, level_range=level_range,
                         level_steps=T.integer(t.get("level_steps", 5), T.at(source, "objective.level_steps"), lo=1, hi=20),
                         kp_slack=_slack(t.get("kp_slack", 0.05), T.at(source, "objective.kp_slack")),
                         search_points=T.integer(t.get("search_points", 16), T.at(source, "objective.search_points"),
                                                 lo=4, hi=64))


def _slack(value: object, where) -> float:
    x = T.number(value, where)
    if not 0.0 <= x < 1.0:
        raise where.error(f"must be in [0, 1), got {x}")
    return x


def _frequency(t: dict, source: str) -> FrequencySpec:
    T.keys(t, ("min", "max", "points"), ("min", "max", "points"), T.at(source, "frequency"))
    lo, hi = T.positive(t["min"], T.at(source, "frequency.min")), T.positive(t["max"], T.at(source, "frequency.max"))
    if not lo < hi:
        raise BadInputError(f"empty frequency range: min = {lo} rad/s is not below max = {hi} rad/s",
                            source=source, key="frequency")
    return FrequencySpec(lo=lo, hi=hi, points=T.integer(t["points"], T.at(source, "frequency.points"), lo=8, hi=2000))


#: Relative tolerances below this are not attainable in double precision (about 1e4 eps: the
#: rounding of the O(100)-term sums in a D-K step or an LMI solve), so they are typing errors.
MIN_TOLERANCE = 1e-12


def _attainable(value: float, source: str, key: str) -> float:
    if value < MIN_TOLERANCE:
        raise BadInputError(f"{value:g} is below {MIN_TOLERANCE:g}, which double precision cannot reach", source=source,
                            key=key)
    return value


def _solver(t: dict, source: str) -> SolverSpec:
    names = ("restarts", "seed", "dk_iterations", "tolerance", "certificate_eps")
    T.keys(t, names, names, T.at(source, "solver"))
    return SolverSpec(
        restarts=T.integer(t["restarts"], T.at(source, "solver.restarts"), lo=0, hi=100),
        seed=T.integer(t["seed"], T.at(source, "solver.seed"), lo=0, hi=2**32 - 1),
        dk_iterations=T.integer(t["dk_iterations"], T.at(source, "solver.dk_iterations"), lo=1, hi=50),
        tolerance=_attainable(T.fraction(t["tolerance"], T.at(source, "solver.tolerance")), source, "solver.tolerance"),
        certificate_eps=_attainable(T.fraction(t["certificate_eps"], T.at(source, "solver.certificate_eps")), source,
                                    "solver.certificate_eps"),
    )


def _schedule(value: object, kind: str, source: str) -> ScheduleSpec | None:
    if kind == "fixed":
        if value is not None:
            raise BadInputError("a schedule grid is only allowed in a formulation of kind 'scheduled'",
                                source=source, key="schedule")
        return None
    if value is None:
        raise BadInputError("a 'scheduled' formulation needs a schedule grid", source=source, key="schedule")
    t = T.table(value, T.at(source, "schedule"))
    T.keys(t, ("e_breakpoints", "de_breakpoints", "kp", "ki", "sector_frequency", "joint"),
           ("e_breakpoints", "de_breakpoints"), T.at(source, "schedule"))
    e_bp = T.breakpoints(t["e_breakpoints"], T.at(source, "schedule.e_breakpoints"))
    de_bp = T.breakpoints(t["de_breakpoints"], T.at(source, "schedule.de_breakpoints"))
    if ("kp" in t) != ("ki" in t):
        raise BadInputError("give both node tables kp and ki, or neither", source=source, key="schedule")
    kp = ki = None
    if "kp" in t:
        kp = _node_table(t["kp"], (len(e_bp), len(de_bp)), T.at(source, "schedule.kp"), positive=True)
        ki = _node_table(t["ki"], (len(e_bp), len(de_bp)), T.at(source, "schedule.ki"), positive=False)
    frequency = T.positive(t.get("sector_frequency", 15.0), T.at(source, "schedule.sector_frequency"))
    joint = None if "joint" not in t else _joint(t["joint"], (len(e_bp), len(de_bp)), source)
    return ScheduleSpec(e_breakpoints=e_bp, de_breakpoints=de_bp, kp=kp, ki=ki, sector_frequency=frequency, joint=joint)


def _joint(value: object, shape: tuple[int, int], source: str) -> JointDesignSpec:
    t = T.table(value, T.at(source, "schedule.joint"))
    T.keys(t, ("smoothness", "kp_weight", "ki_weight", "map_points", "level"), ("smoothness", "kp_weight", "ki_weight"),
           T.at(source, "schedule.joint"))
    return JointDesignSpec(
        smoothness=T.non_negative(t["smoothness"], T.at(source, "schedule.joint.smoothness")),
        kp_weight=_node_table(t["kp_weight"], shape, T.at(source, "schedule.joint.kp_weight"), positive=False),
        ki_weight=_node_table(t["ki_weight"], shape, T.at(source, "schedule.joint.ki_weight"), positive=False),
        map_points=T.integer(t.get("map_points", 20), T.at(source, "schedule.joint.map_points"), lo=4, hi=64),
        level=None if "level" not in t else _node_table(t["level"], shape, T.at(source, "schedule.joint.level"),
                                                        positive=True))


def _node_table(value: object, shape: tuple[int, int], where, *, positive: bool) -> tuple[tuple[float, ...], ...]:
    """One row per e_y breakpoint, one entry per de_y breakpoint; > 0 (kp) or >= 0 (ki)."""
    if not isinstance(value, list) or len(value) != shape[0]:
        raise where.error(f"expected {shape[0]} rows (one per e_y breakpoint)")
    rows = []
    for i, row in enumerate(value):
        entries = T.numbers(row, where.at(i), length=shape[1])
        for j, x in enumerate(entries):
            if x < 0 or (positive and x == 0):
                raise where.at(i).at(j).error(f"must be {'> 0' if positive else '>= 0'}, got {x!r}")
        rows.append(tuple(entries))
    return tuple(rows)
