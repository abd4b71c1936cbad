"""The partitioned (generalised) plant with named channels w, u, z, y.

::

          w ──►┌───────┐──► z        dx = A x + B1 w + B2 u        (dt None: d/dt; dt = T: x[k+1])
               │   P   │             z  = C1 x + D11 w + D12 u
          u ──►└───────┘──► y        y  = C2 x + D21 w + D22 u
           ▲                │
           └──── K(θ) ◄─────┘        u = K y  (the tunable block, see blocks.py)

w → z is the performance channel, u the controller output, y the measurement (docs/formats.md §plant,
``robust-pi/plant@1``; COMPleib's B and C are B2 and C2). Channel names (``w_names`` …) are
labels for reports and for wiring weights by name; they never change the maths.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from robust_pi.errors import BadInputError

MATRICES = ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21", "D22")


@dataclass(frozen=True, kw_only=True)
class PartitionedPlant:
    """State-space generalised plant; ``dt`` None for continuous time, else the sample time (s)."""

    A: np.ndarray
    B1: np.ndarray
    B2: np.ndarray
    C1: np.ndarray
    C2: np.ndarray
    D11: np.ndarray
    D12: np.ndarray
    D21: np.ndarray
    D22: np.ndarray
    dt: float | None = None
    w_names: tuple[str, ...] = field(default=())
    u_names: tuple[str, ...] = field(default=())
    z_names: tuple[str, ...] = field(default=())
    y_names: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        for name in MATRICES:
            value = np.array(getattr(self, name), dtype=float, ndmin=2)
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        check_dimensions({name: getattr(self, name) for name in MATRICES}, source="PartitionedPlant")
        if self.dt is not None and not (np.isfinite(self.dt) and self.dt > 0):
            raise BadInputError(f"dt must be null or a positive number, got {self.dt!r}", source="PartitionedPlant", key="dt")
        for names, size, label in ((self.w_names, self.nw, "w"), (self.u_names, self.nu, "u"),
                                   (self.z_names, self.nz, "z"), (self.y_names, self.ny, "y")):
            default = tuple(f"{label}{i + 1}" for i in range(size))
            object.__setattr__(self, f"{label}_names", tuple(names) or default)
            if len(getattr(self, f"{label}_names")) != size:
                raise BadInputError(f"{label}_names has {len(names)} names for {size} channels", source="PartitionedPlant", key=f"{label}_names")

    nx = property(lambda self: self.A.shape[0])
    nw = property(lambda self: self.B1.shape[1])
    nu = property(lambda self: self.B2.shape[1])
    nz = property(lambda self: self.C1.shape[0])
    ny = property(lambda self: self.C2.shape[0])

    def matrices(self) -> dict[str, np.ndarray]:
        """The nine matrices by name."""
        return {name: getattr(self, name) for name in MATRICES}

    def to_json(self) -> dict:
        """The ``robust-pi/plant@1`` document of this plant (inverse of ``plant_from_json``)."""
        document = {name: getattr(self, name).tolist() for name in MATRICES}
        document.update(schema="robust-pi/plant@1", dt=self.dt)
        return document

    @classmethod
    def from_statespace(cls, sys, *, nw: int, nz: int, **names) -> "PartitionedPlant":
        """From a python-control ``StateSpace`` whose first ``nw`` inputs are w (rest u) and whose
        first ``nz`` outputs are z (rest y), as ``control.augw`` orders them."""
        A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
        if not (0 < nw < B.shape[1] and 0 < nz < C.shape[0]):
            raise BadInputError(f"need 0 < nw < {B.shape[1]} and 0 < nz < {C.shape[0]}, got nw={nw}, nz={nz}", source="from_statespace")
        dt = None if not sys.dt else float(sys.dt)
        if sys.dt is True:
            raise BadInputError("discrete system without a numeric sample time", source="from_statespace", key="dt")
        return cls(A=A, B1=B[:, :nw], B2=B[:, nw:], C1=C[:nz], C2=C[nz:], D11=D[:nz, :nw],
                   D12=D[:nz, nw:], D21=D[nz:, :nw], D22=D[nz:, nw:], dt=dt, **names)


def check_dimensions(mats: dict[str, np.ndarray], *, source: str) -> None:
    """Every block must agree with nx = rows(A), nw = cols(B1), nu = cols(B2), nz = rows(C1),
    ny = rows(C2); entries must be finite. Raises ``BadInputError`` naming the matrix."""
    for name, value in mats.items():
        if value.ndim != 2:
            raise BadInputError(f"expected a 2-D matrix, got {value.ndim} dimensions", source=source, key=name)
        if not np.all(np.isfinite(value)):
            raise BadInputError("non-finite entry", source=source, key=name)
    nx = mats["A"].shape[0]
    nw, nu = mats["B1"].shape[1], mats["B2"].shape[1]
    nz, ny = mats["C1"].shape[0], mats["C2"].shape[0]
    expected = {"A": (nx, nx), "B1": (nx, nw), "B2": (nx, nu), "C1": (nz, nx), "C2": (ny, nx),
                "D11": (nz, nw), "D12": (nz, nu), "D21": (ny, nw), "D22": (ny, nu)}
    for name, shape in expected.items():
        if mats[name].shape != shape:
            raise BadInputError(f"shape {mats[name].shape}, expected {shape} (nx={nx}, nw={nw}, nu={nu}, nz={nz}, ny={ny})", source=source, key=name)
    if min(nx, nw, nu, nz, ny) < 1:
        raise BadInputError(f"every channel needs at least one signal (nx={nx}, nw={nw}, nu={nu}, nz={nz}, ny={ny})", source=source)
