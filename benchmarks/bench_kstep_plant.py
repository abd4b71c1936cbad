"""Cost of the tuner's closed loop on the design grid: its scalar-loop form vs synthesis/'s plant.

The D-K iteration of ``robust-pi tune`` evaluates M(e^{jωT}; Kp, Ki) on the whole design grid at
every K-step trial point and before every D step. ``tuning.freqdata`` stores G11, G12 G21, G22
once per grid and closes the SISO loop by M = G11 + G12 G21 q, q = K/(1 − G22 K): O(N nz nw) per
evaluation, no linear solve. The structured-synthesis path (``robust_pi.synthesis``: partitioned
plant with named channels, the ``PI`` tunable block) closes the loop in state space (lower LFT,
``synthesis.verify.closed_loop_numpy``) and then needs N solves of (zI − A_cl) per evaluation.
This prints both per-evaluation times on the default problem and the largest difference of the
two M (they are the same closed loop: synthesis's incremental PI u = (Kp + Ki T z/(z − 1)) y is
the tuner's K = −(Kp + Ki c) with θ = (−Kp, −Ki)). Run: python benchmarks/bench_kstep_plant.py.
"""

from __future__ import annotations

import time

import numpy as np


def _per_call(fn, repeats: int) -> float:
    fn()
    start = time.perf_counter()
    for _ in range(repeats):
        fn()
    return (time.perf_counter() - start) / repeats


def main() -> None:
    from robust_pi.formulation.loader import default_formulation_path, load_formulation
    from robust_pi.io.digest import sha256_file
    from robust_pi.scenario import default_scenario_path, load_scenario
    from robust_pi.synthesis.blocks import PI
    from robust_pi.synthesis.plant import PartitionedPlant
    from robust_pi.synthesis.verify import closed_loop_numpy
    from robust_pi.tuning.freqdata import closed_loop_response, frequency_data
    from robust_pi.tuning.pipeline import build_problem

    formulation = load_formulation(default_formulation_path())
    problem = build_problem(load_scenario(default_scenario_path()), formulation, seed=formulation.solver.seed,
                            scenario_sha256=sha256_file(default_scenario_path()))
    system, omega, T = problem.gp.system, problem.omega, problem.gp.period
    kp, ki = problem.baseline
    fd = frequency_data(system, omega, T)
    plant = PartitionedPlant.from_statespace(system, nw=system.ninputs - 1, nz=system.noutputs - 1)
    block = PI(nu=1, ny=1, dt=T)
    z = np.exp(1j * omega * T)

    def synthesis_response(kp: float, ki: float) -> np.ndarray:
        A, B, C, D = closed_loop_numpy(plant, *block.numeric(np.array([-kp, -ki])))
        eye = np.eye(A.shape[0])
        return np.stack([C @ np.linalg.solve(zk * eye - A, B) + D for zk in z])

    def synthesis_lft_only(kp: float, ki: float):
        return closed_loop_numpy(plant, *block.numeric(np.array([-kp, -ki])))

    realisation = block.numeric(np.array([-kp, -ki]))

    def synthesis_batched(kp: float, ki: float) -> np.ndarray:
        """The same with the PI's (Ak, Bk, Ck, Dk) given and one batched solve over the grid."""
        A, B, C, D = closed_loop_numpy(plant, *realisation)
        return C @ np.linalg.solve(z[:, None, None] * np.eye(A.shape[0]) - A, B) + D

    tuner = _per_call(lambda: closed_loop_response(fd, kp, ki), 200)
    synth = _per_call(lambda: synthesis_response(kp, ki), 20)
    lft = _per_call(lambda: synthesis_lft_only(kp, ki), 20)
    batched = _per_call(lambda: synthesis_batched(kp, ki), 200)
    M_t, M_s = closed_loop_response(fd, kp, ki), synthesis_response(kp, ki)
    assert np.allclose(M_s, synthesis_batched(kp, ki), rtol=1e-12, atol=0)
    print(f"grid: {omega.size} frequencies, plant {system.nstates} states, M {M_t.shape[1]}x{M_t.shape[2]}")
    print(f"tuning.freqdata closed_loop_response: {1e6 * tuner:.1f} us per evaluation")
    print(f"synthesis PartitionedPlant + PI + lower LFT + grid response: {1e6 * synth:.1f} us per evaluation "
          f"({synth / tuner:.0f}x; of which block.numeric + closed_loop_numpy {1e6 * lft:.1f} us)")
    print(f"  best case (realisation given, one batched solve): {1e6 * batched:.1f} us ({batched / tuner:.1f}x)")
    print(f"max |M_tuning - M_synthesis| / max |M| = {np.abs(M_t - M_s).max() / np.abs(M_t).max():.2e}")


if __name__ == "__main__":
    main()
