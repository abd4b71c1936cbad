"""Structured singular value: block structures, upper and lower bounds, frequency sweeps.

Public API:
    BlockStructure.from_blk(rows)                       -- mussv BLK convention (blocks.py)
    mu_bounds(M, structure, MuOptions()) -> MuBounds    -- one matrix (bounds.py); mixed D-G bound
                                                           by default solver-free (fast_dg.py),
                                                           MuOptions(mixed="lmi") for the cvxpy LMI
    mu_sweep(StateSpace, structure, freqs, SweepOptions()) -> MuSweep   -- over frequency (sweep.py)
    certified_upper(M, Scalings)                        -- re-check any D, G (scalings.py)
    mixed_bounds_batch(Ms, structure) -> [(upper, Scalings)]  -- many matrices, one structure
                                                           (bounds.py; one batched BFGS call)
    dg_problem(structure)                               -- the DPP D-G LMI, built once (lmi.py)
"""

from robust_pi.mu.blocks import Block, BlockStructure
from robust_pi.mu.bounds import MuBounds, MuOptions, dg_problem, mixed_bounds_batch, mu_bounds
from robust_pi.mu.scalings import Scalings, certified_upper, lmi_matrix
from robust_pi.mu.sweep import SweepOptions, mu_sweep
from robust_pi.mu.sweep_result import MuSweep, SweepPoint
from robust_pi.mu.system import StateSpace

__all__ = ["Block", "BlockStructure", "MuBounds", "MuOptions", "MuSweep", "Scalings", "StateSpace", "SweepOptions",
           "SweepPoint", "certified_upper", "dg_problem", "lmi_matrix", "mixed_bounds_batch", "mu_bounds",
           "mu_sweep"]
