"""Shared runs for the engine regression test (tests/model/test_model_golden.py).

``golden_runs()`` simulates a few short, varied runs through the public API of
robust_pi.model.experiments: a batched split-friction launch with gyro noise (parallel kernel),
a single-run heading step (single-run path) and an open-loop yaw step. The arrays it returns
were saved to tests/data/model_engine_golden.npz by ``python tests/model/helpers_model.py`` at
commit f1e4f0d (before the optional heading-loop LTI stage was added), so the test shows that
the engine without that stage still gives bit-identical results to that commit.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from robust_pi.model.experiments import open_loop_yaw_experiment, simulate
from robust_pi.model.params import (FirmwareParams, FloorMap, FloorPatch, ManoeuvreSpec, PlantParams,
                                    Profile, SensorParams)

GOLDEN = Path(__file__).resolve().parents[1] / "data" / "model_engine_golden.npz"
CHANNELS = ("psi_true", "psi_measured", "yaw_rate", "heading_output", "duty", "wheel_speed", "X", "Y")


def golden_runs(firmware: FirmwareParams | None = None) -> dict[str, np.ndarray]:
    """name -> array of the three runs (see the module docstring); ``firmware`` replaces the nominal one."""
    fw = firmware or dataclasses.replace(FirmwareParams.nominal(), heading_kp=12.0, heading_ki=60.0)
    plant = dataclasses.replace(PlantParams.nominal(), mass=np.array([3.5, 4.0, 5.0]))
    split = ManoeuvreSpec(name="split", duration=0.6, vx=Profile.ramp(0.0, 0.2, 0.0, 0.8),
                          patches=(FloorPatch(x0=-0.2, x1=0.5, y0=-1.0, y1=1.0, mu=0.05, wheels=(0,)),))
    step = ManoeuvreSpec(name="step", duration=0.6, heading=Profile.ramp(0.1, 0.1, 0.0, 0.3))
    out = {}
    runs = (("split", simulate(plant, fw, SensorParams.nominal(), FloorMap(), split, seed=3)),
            ("step", simulate(PlantParams.nominal(), fw, SensorParams.nominal(), FloorMap(), step, seed=4)))
    for name, traj in runs:
        for ch in CHANNELS:
            out[f"{name}.{ch}"] = np.asarray(getattr(traj, ch))
    u = np.where(np.arange(100) >= 20, 0.5, 0.0)
    ol = open_loop_yaw_experiment(PlantParams.nominal(), fw, SensorParams.nominal(), FloorMap(), cruise_vx=0.3,
                                  u_sequence=u, duration=0.5, seed=5)
    for ch in CHANNELS:
        out[f"open.{ch}"] = np.asarray(getattr(ol, ch))
    return out


if __name__ == "__main__":
    np.savez_compressed(GOLDEN, **golden_runs())
    print(f"wrote {GOLDEN}")
