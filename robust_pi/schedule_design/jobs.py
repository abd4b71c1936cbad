r"""The schedule's cells as independent jobs, on an executor, resumable (docs/cli.md §tune, --workers).

A cell job is one distinct node gain pair (Kp, Ki) of the table and the nodes holding it: its
frozen-point verdict (``cells.certify_pair``: nominal poles, grid μ, the every-frequency certificate)
is a pure function of the tune problem and the pair, so the jobs run in any order and anywhere: in
this process, in a local process pool (``tune --workers N``) or on a Dask distributed scheduler
(``tune --scheduler ADDRESS``), through robust_pi.validation.executors — the executor ``simulate``
uses.

Every finished verdict is kept, as soon as it is known, in the checkpoint ``OUT/.tune-checkpoint/``
(``CellCheckpoint``, docs/formats.md §schedule-checkpoint): ``job.json`` (what identifies the job:
the scenario's and the formulation's sha256, the seed and the sha256 of the package's code, so a
changed input or code never reuses a stale cell) and one ``pair-I-J.json`` per pair (I, J its first
node), each written atomically. A rerun of an interrupted tune loads the pairs it finds there and
computes only the others; the folder is removed once the outputs are written.

The tune problem goes to the workers as bytes, pickled once and sent with every job, loaded once per
worker process (``ship`` / ``cell_job``): a pickle in which each python-control ``StateSpace`` (whose I/O-system base holds lambdas, which ``pickle`` cannot
store) is stored as its matrices, sampling time and signal names and rebuilt from them, the same
numbers to the bit.

Every verdict, computed here, on a worker or loaded, passes through its JSON record
(``verdict_record`` / ``verdict_from_record``; the certificate through its file format
robust_pi.certificate.check.schema), and the verdicts are returned in the table's row-major order
of first appearance whatever order the jobs finished in: the outputs of a parallel or resumed run
are those of a serial one, byte for byte.
"""

from __future__ import annotations

import io
import json
import math
import pickle
import threading
from concurrent.futures import Executor, as_completed
from pathlib import Path
from types import MappingProxyType
from typing import Callable, Iterator

from robust_pi.errors import BadInputError
from robust_pi.io.atomic import dumps_json
from robust_pi.io.checkpoint_folder import KeyedFolder
from robust_pi.io.digest import package_digest, sha256_bytes
from robust_pi.schedule_design.cells import NodeVerdict, certify_pair, distinct_pairs

FOLDER = ".tune-checkpoint"
SCHEMA = "robust-pi/schedule-checkpoint@1"

Pair = tuple[float, float]
Nodes = tuple[tuple[int, int], ...]


def verdict_record(v: NodeVerdict) -> dict:
    """A verdict as a JSON document (the certificate in its file format)."""
    from robust_pi.certificate import certificate_to_json

    record = {"kp": v.kp, "ki": v.ki, "nodes": [list(n) for n in v.nodes], "mu_grid": _number(v.mu_grid),
              "beta": _number(v.beta), "reason": v.reason,
              "certificate": None if v.certificate is None else certificate_to_json(v.certificate)}
    return json.loads(dumps_json(record))      # the JSON document itself: lists, not tuples; Python floats


def _number(x: float | None) -> float | str | None:
    """A float as JSON holds it: a non-finite one (a grid bound of an ill-posed loop) as its text ("inf")."""
    return None if x is None else (float(x) if math.isfinite(x) else repr(float(x)))


def verdict_from_record(doc: dict, source: str) -> NodeVerdict:
    """The verdict of a record (``verdict_record``); the certificate is read by the strict reader."""
    from robust_pi.certificate import certificate_from_json

    cert = doc["certificate"]
    return NodeVerdict(kp=float(doc["kp"]), ki=float(doc["ki"]), nodes=tuple(tuple(int(x) for x in n) for n in doc["nodes"]),
                       mu_grid=None if doc["mu_grid"] is None else float(doc["mu_grid"]),
                       beta=None if doc["beta"] is None else float(doc["beta"]), reason=str(doc["reason"]),
                       certificate=None if cert is None else certificate_from_json(cert, source))


def _state_space(A, B, C, D, dt, inputs, outputs, states, name):
    import control

    return control.ss(A, B, C, D, dt, inputs=inputs, outputs=outputs, states=states, name=name)


def _read_only(items: dict) -> MappingProxyType:
    return MappingProxyType(items)


class _Pickler(pickle.Pickler):
    def reducer_override(self, obj):
        import control

        if isinstance(obj, control.StateSpace):
            return _state_space, (obj.A, obj.B, obj.C, obj.D, obj.dt, list(obj.input_labels),
                                  list(obj.output_labels), list(obj.state_labels), obj.name)
        if isinstance(obj, MappingProxyType):      # read-only views (parameter draws, corners): the same view of a copy
            return _read_only, (dict(obj),)
        return NotImplemented


def ship(problem) -> bytes:
    """The tune problem (or any result of a job, side_jobs.py) as bytes another process can load with
    ``pickle.loads`` (module docstring; a ``MappingProxyType`` view is stored as its dict)."""
    buffer = io.BytesIO()
    _Pickler(buffer, protocol=pickle.HIGHEST_PROTOCOL).dump(problem)
    return buffer.getvalue()


_LOADED: dict[str, object] = {}
_LOADING = threading.Lock()      # a Dask worker may run several jobs in threads of one process


def shipped_problem(shipped: bytes):
    """The problem of ``ship``'s bytes, loaded once per worker process (the last one kept)."""
    key = sha256_bytes(shipped)
    with _LOADING:
        if key not in _LOADED:
            _LOADED.clear()
            _LOADED[key] = pickle.loads(shipped)
        return _LOADED[key]


def cell_job(shipped: bytes, pair: Pair, nodes: Nodes, source: dict) -> dict:
    """One cell job (module docstring): the record of the pair's verdict (what a worker returns)."""
    return verdict_record(certify_pair(shipped_problem(shipped), pair[0], pair[1], nodes, source=source))


def record_name(nodes: Nodes) -> str:
    i, j = nodes[0]
    return f"pair-{i}-{j}.json"


class CellCheckpoint(KeyedFolder):
    """The checkpoint folder of one schedule tune in ``out`` (module docstring,
    robust_pi.io.checkpoint_folder); ``notes`` says what ``load`` found."""

    def __init__(self, out: Path, *, scenario_sha256: str, formulation_sha256: str, seed: int):
        super().__init__(Path(out) / FOLDER,
                         {"schema": SCHEMA, "scenario_sha256": scenario_sha256,
                          "formulation_sha256": formulation_sha256, "seed": int(seed), "code_sha256": package_digest()})

    def load(self, pairs: dict[Pair, Nodes]) -> Iterator[tuple[Pair, dict]]:
        """(pair, record) of every finished pair of ``pairs`` found in the folder (the checkpoint of
        another job is removed, a record that does not read back as this pair's is computed again)."""
        names = {record_name(nodes): (pair, nodes) for pair, nodes in pairs.items()}
        if not self.open(names):
            return
        found = 0
        for name, (pair, nodes) in names.items():
            path = self.folder / name
            if not path.exists():
                continue
            record = _read_record(path, pair, nodes)
            if record is None:
                self.notes.append(f"{path}: not a complete verdict of this pair, computed again")
                continue
            found += 1
            yield pair, record
        if found:
            self.notes.append(f"resumed from {self.folder}: {found} of {len(pairs)} gain pairs already "
                              f"certified by an interrupted run")

    def save(self, nodes: Nodes, record: dict) -> None:
        """Write one finished pair's record (and, first, the job's identity)."""
        self.write(record_name(nodes), dumps_json(record).encode())

def _read_record(path: Path, pair: Pair, nodes: Nodes) -> dict | None:
    """The record at ``path`` when it is a whole record of ``pair`` held by ``nodes``, else None."""
    try:
        record = json.loads(path.read_text())
        verdict = verdict_from_record(record, str(path))
    except (OSError, ValueError, KeyError, TypeError, BadInputError):
        return None
    if (verdict.kp, verdict.ki) != pair or verdict.nodes != nodes:
        return None
    return record


def run_cells(problem, kp, ki, *, source: dict, executor: Executor | None = None,
              checkpoint: CellCheckpoint | None = None, log: Callable[[str], None] | None = None,
              shipped: bytes | None = None) -> tuple[NodeVerdict, ...]:
    """The verdict of every distinct node pair of the table (kp, ki), in row-major order of first
    appearance (module docstring): loaded from ``checkpoint``, else computed here or on ``executor``
    (``shipped``: ``ship(problem)`` when the caller has it already)."""
    say = log or (lambda text: None)
    pairs = {pair: tuple(nodes) for pair, nodes in distinct_pairs(kp, ki).items()}
    records: dict[Pair, dict] = {}
    if checkpoint is not None:
        records.update(checkpoint.load(pairs))
        for line in checkpoint.notes:
            say(line)

    def keep(pair: Pair, record: dict) -> None:
        records[pair] = record
        if checkpoint is not None:
            checkpoint.save(pairs[pair], record)

    todo = [pair for pair in pairs if pair not in records]
    if executor is None:
        for pair in todo:
            say(f"certifying gain pair Kp = {pair[0]:g}, Ki = {pair[1]:g} ...")
            keep(pair, verdict_record(certify_pair(problem, pair[0], pair[1], pairs[pair], source=source)))
    elif todo:
        say(f"certifying {len(todo)} gain pairs on the executor ...")
        shipped = shipped or ship(problem)
        futures = {executor.submit(cell_job, shipped, pair, pairs[pair], source): pair for pair in todo}
        for future in as_completed(futures):
            keep(futures[future], future.result())
    return tuple(verdict_from_record(records[pair], f"gain pair {pair}") for pair in pairs)
