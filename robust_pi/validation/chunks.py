r"""A Monte Carlo ``simulate`` job in chunks of runs, each chunk an independent, resumable piece.

A job is (scenario, gains, manoeuvres, ``runs``, ``seed``, heading loop on/off). Its runs are
split into chunks of at most ``chunk_runs`` consecutive run indices; a chunk of one manoeuvre is
one engine batch (``run_chunk``). Run j's parameters are row j of the job's parameter draw
(``runner.parameter_draw(scenario, runs, seed)``, drawn whole and sliced) and its gyro noise is
run j's own stream (``robust_pi.model.noise_streams``), so every run's result — and therefore the
merged result — is the same however the runs are chunked, and whichever chunks were computed
by an earlier, interrupted process.

A chunk keeps what the outputs need and no more: every run's metrics (robust_pi.model.metrics),
the band [min, max] over its runs of the heading deviation psi_true - psi_ref at every control
instant, and the full trajectory of its worst run (``metrics_doc.worst_run``). Merging the chunks
(``Merger``, in any order) concatenates the metrics in run order, takes the pointwise min/max of
the bands, and keeps the worst of the chunks' worst runs (ties: the lower run index): that is the
job's worst run, because ``worst_run`` picks the first maximum of ``worst_key`` and the first
maximum of the whole sequence is the first maximum of its chunk.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from types import MappingProxyType

import numpy as np

from robust_pi.model.experiments import Trajectory, metrics, simulate
from robust_pi.scenario import ParameterDraw, Scenario
from robust_pi.scenario.mapping import engine_inputs, manoeuvre_spec
from robust_pi.validation.metrics_doc import worst_key, worst_run
from robust_pi.validation.runner import ManoeuvreRun, ValidationRun, parameter_draw

#: Types of the per-run metrics, so that computed and reloaded chunks hold identical values.
METRIC_TYPES = {"peak_heading_deg": float, "final_heading_deg": float, "settling_time_s": float,
                "iae_deg_s": float, "lateral_drift_m": float, "saturated_steps": int,
                "unstable": bool, "oscillating": bool}
#: Trajectory fields that are the same for every run (no batch axis).
SHARED_FIELDS = ("t", "heading_setpoint", "command")


@dataclass(frozen=True, kw_only=True)
class Job:
    scenario: Scenario
    kp: float
    ki: float
    manoeuvres: tuple[str, ...]
    runs: int
    seed: int
    heading_enabled: bool = True
    chunk_runs: int = 250
    schedule: object | None = None    #: a gain table (robust_pi.export.schedule.ScheduleTable); kp, ki then unused

    def chunks(self) -> list[tuple[str, int, int]]:
        """(manoeuvre, first run, end run) of every chunk, manoeuvre by manoeuvre in run order."""
        starts = range(0, self.runs, self.chunk_runs)
        return [(name, start, min(start + self.chunk_runs, self.runs)) for name in self.manoeuvres for start in starts]


@dataclass(frozen=True, kw_only=True)
class ChunkResult:
    name: str
    start: int
    per_run: tuple[dict, ...]
    band: np.ndarray           #: (2, steps): min and max over the chunk's runs of psi_true - psi_ref (rad)
    worst_index: int           #: the job's run index of the chunk's worst run
    worst: Trajectory          #: that run alone (batch 1)


def draw_slice(draw: ParameterDraw, start: int, stop: int) -> ParameterDraw:
    """Rows start .. stop - 1 of a parameter draw."""
    return ParameterDraw(n=stop - start, values=MappingProxyType({p: c[start:stop] for p, c in draw.values.items()}))


def trajectory_row(trajectory: Trajectory, j: int) -> Trajectory:
    """Run j of a batch trajectory as a batch of one."""
    return Trajectory(**{f.name: getattr(trajectory, f.name) if f.name in SHARED_FIELDS
                         else getattr(trajectory, f.name)[j:j + 1].copy() for f in fields(Trajectory)})


def deviation_band(trajectory: Trajectory) -> np.ndarray:
    """(2, steps): pointwise min and max over runs of psi_true - psi_ref, NaN (a stopped run) ignored
    (NaN only where every run stopped)."""
    deviation = trajectory.psi_true - trajectory.heading_setpoint[None, :]
    return np.stack([np.fmin.reduce(deviation, axis=0), np.fmax.reduce(deviation, axis=0)])


def typed_metrics(run: dict) -> dict:
    """One run's metrics with the types of ``METRIC_TYPES``."""
    return {key: kind(run[key]) for key, kind in METRIC_TYPES.items()}


def run_chunk(scenario: Scenario, name: str, *, kp: float, ki: float, runs: int, seed: int, start: int,
              stop: int, heading_enabled: bool = True, schedule=None) -> ChunkResult:
    """Runs start .. stop - 1 of manoeuvre ``name`` of the job (the piece a worker computes)."""
    draw = draw_slice(parameter_draw(scenario, runs, seed), start, stop)
    inputs = engine_inputs(scenario, kp=kp, ki=ki, heading_enabled=heading_enabled, draw=draw)
    firmware = inputs.firmware if schedule is None else replace(inputs.firmware, heading_schedule=schedule)
    spec = manoeuvre_spec(scenario.manoeuvre(name))
    trajectory = simulate(inputs.plant, firmware, inputs.sensors, inputs.floor, spec, seed=seed,
                          batch=draw.n, first_run=start)
    per_run = tuple(typed_metrics(r) for r in metrics(trajectory, spec))
    local = worst_run(per_run)
    return ChunkResult(name=name, start=start, per_run=per_run, band=deviation_band(trajectory),
                       worst_index=start + local, worst=trajectory_row(trajectory, local))


class Merger:
    """One manoeuvre's result, built chunk by chunk in any order (module docstring): keeps every
    run's metrics, the running band and only the worst trajectory seen so far."""

    def __init__(self, name: str):
        self.name = name
        self.pieces: dict[int, tuple[dict, ...]] = {}
        self.band: np.ndarray | None = None
        self.best: tuple[tuple, int, Trajectory] | None = None   # (worst_key, run index, trajectory)

    def add(self, chunk: ChunkResult) -> None:
        self.pieces[chunk.start] = chunk.per_run
        self.band = chunk.band.copy() if self.band is None else np.stack(
            [np.fmin(self.band[0], chunk.band[0]), np.fmax(self.band[1], chunk.band[1])])
        key = worst_key(chunk.per_run[chunk.worst_index - chunk.start])
        if self.best is None or key > self.best[0] or (key == self.best[0] and chunk.worst_index < self.best[1]):
            self.best = (key, chunk.worst_index, chunk.worst)

    def result(self) -> ManoeuvreRun:
        per_run = tuple(r for start in sorted(self.pieces) for r in self.pieces[start])
        _, index, trajectory = self.best
        if worst_run(per_run) != index:
            raise ValueError(f"{self.name}: the kept trajectory is of run {index}, not of the worst run")
        return ManoeuvreRun(name=self.name, trajectory=trajectory, per_run=per_run, band=self.band, shown=index)


def job_result(job: Job, mergers: dict[str, Merger]) -> ValidationRun:
    """The whole job's ``ValidationRun`` once every chunk was added to its manoeuvre's merger."""
    return ValidationRun(scenario=job.scenario, kp=job.kp, ki=job.ki, seed=job.seed,
                         draw=parameter_draw(job.scenario, job.runs, job.seed),
                         manoeuvres=tuple(mergers[name].result() for name in job.manoeuvres),
                         heading_enabled=job.heading_enabled, schedule=job.schedule)
