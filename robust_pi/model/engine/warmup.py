"""The background compile's process (robust_pi.model.engine.precompile): ``python -m robust_pi.model.engine.warmup``."""

from __future__ import annotations


def compile_engine() -> None:
    """Compile (or load) kernel.run_one by simulating one control period of the nominal robot."""
    from robust_pi.model.experiments import simulate
    from robust_pi.model.params import FirmwareParams, FloorMap, ManoeuvreSpec, PlantParams, SensorParams

    firmware = FirmwareParams.nominal()
    simulate(PlantParams.nominal(), firmware, SensorParams.nominal(), FloorMap(),
             ManoeuvreSpec(name="compile", duration=firmware.t_c), seed=0)


if __name__ == "__main__":
    compile_engine()
