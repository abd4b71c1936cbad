"""load_scenario: values in SI, and every kind of bad input named by file and key path."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from robust_pi.errors import BadInputError
from robust_pi.scenario import load_scenario
from robust_pi.scenario.manoeuvres import WHEELS

from scenario_files import DEFAULT


def test_default_values_are_converted_to_si():
    s = load_scenario(DEFAULT)
    assert s.name == "mecanum-heading-v1"
    assert s.robot.mass.nominal == 4.0 and (s.robot.mass.lo, s.robot.mass.hi) == (3.0, 6.0)
    assert s.firmware.control_period.value == pytest.approx(0.005, rel=1e-15)       # "5.0 ms"
    assert s.firmware.pwm_frequency.value == pytest.approx(1e4, rel=1e-15)          # "10.0 kHz"
    assert s.sensors.gyro_bias.nominal == pytest.approx(math.radians(0.05), rel=1e-15)  # "deg/s"
    assert s.sensors.gyro_scale_error.hi == pytest.approx(0.03, rel=1e-15)          # "%"
    assert s.sensors.encoder_cpr.value == 1560 and s.firmware.pwm_levels.value == 7200


def test_gyro_path_keys():
    """The default's DLPF_CFG = 2 bandwidth and ranged latency; the legacy exact latency form reads as
    lo = hi, and a file without gyro_bandwidth models no filter (the mapping hands the engine inf)."""
    from robust_pi.scenario.mapping import engine_inputs

    s = load_scenario(DEFAULT)
    assert s.sensors.gyro_bandwidth.value == 98.0
    q = s.sensors.yaw_latency
    assert (q.nominal, q.lo, q.hi, q.unit) == (1.0, 1.0, 2.0, "samples")
    assert s.parameters()["sensors.yaw_latency"] is q
    assert engine_inputs(s, kp=1.0, ki=1.0).sensors.gyro_bandwidth == 98.0


def test_legacy_exact_latency_and_no_filter(broken):
    from robust_pi.scenario.mapping import engine_inputs

    text = 'gyro_bandwidth = { value = 98, unit = "Hz" }'
    path = broken(text, "")
    path.write_text(path.read_text().replace('yaw_latency = { nominal = 1.0, range = [1.0, 2.0], unit = "samples" }',
                                             'yaw_latency = { value = 2, unit = "samples" }'))
    s = load_scenario(path)
    assert s.sensors.gyro_bandwidth is None
    assert (s.sensors.yaw_latency.lo, s.sensors.yaw_latency.hi, s.sensors.yaw_latency.nominal) == (2.0, 2.0, 2.0)
    sensors = engine_inputs(s, kp=1.0, ki=1.0).sensors
    assert sensors.gyro_bandwidth == math.inf and sensors.yaw_latency_samples == 2.0


def test_sha256_is_the_file_hash():
    import hashlib

    assert load_scenario(DEFAULT).sha256 == hashlib.sha256(DEFAULT.read_bytes()).hexdigest()


def test_manoeuvre_curves_and_events():
    s = load_scenario(DEFAULT)
    launch = s.manoeuvre("split-friction-launch")
    assert launch.vx(np.array([0.0, 0.125, 0.25, 1.9])) == pytest.approx([0.0, 0.4, 0.8, 0.8])
    assert launch.patches[0].wheels == (WHEELS.index("FL"),) and launch.patches[0].mu == 0.05
    step = s.manoeuvre("heading-step")
    assert step.heading(np.array([0.1999, 0.2])) == pytest.approx([0.0, math.pi / 2])  # right-continuous
    unload = s.manoeuvre("wheel-unloaded").unloads[0]
    assert unload.wheels == (0, 3) and unload.factor == 0.5
    assert s.manoeuvre("gyro-bias").gyro_bias == pytest.approx(math.radians(0.5))


def test_units_are_converted(broken):
    path = broken('mass = { nominal = 4.0, range = [3.0, 6.0], unit = "kg" }',
                  'mass = { nominal = 4000, range = [3000, 6000], unit = "g" }')
    mass = load_scenario(path).robot.mass
    assert (mass.nominal, mass.lo, mass.hi, mass.unit) == (4.0, 3.0, 6.0, "kg")


def test_unknown_manoeuvre_lists_the_choices():
    with pytest.raises(BadInputError, match=r"unknown manoeuvre 'nope'.*strafe-step"):
        load_scenario(DEFAULT).manoeuvre("nope")


def test_every_parameter_has_an_ordered_range():
    params = load_scenario(DEFAULT).parameters()
    assert len(params) >= 20
    for path, q in params.items():
        assert q.lo <= q.nominal <= q.hi, path


CASES = [
    # (what, old text, new text, expected "file: key: message" pattern)
    ("syntax", 'mass = { nominal = 4.0,', 'mass = { nominal = 4.0,,', r"TOML syntax error: .*line 18"),
    ("unknown key", '[robot]\n', '[robot]\ncolour = "red"\n', r"robot\.colour: unknown key"),
    ("unknown nested", 'mass = { nominal = 4.0,', 'mass = { nomnal = 4.0,', r"robot\.mass\.nomnal: unknown key"),
    ("missing key", 'inertia = { nominal = 0.055, range = [0.03, 0.10], unit = "kg*m^2" }', '',
     r"robot\.inertia: missing required key"),
    ("string for number", 'mass = { nominal = 4.0,', 'mass = { nominal = "4.0",',
     r"robot\.mass\.nominal: expected a number, got a string"),
    ("negative mass", 'mass = { nominal = 4.0, range = [3.0, 6.0]', 'mass = { nominal = -4.0, range = [3.0, 6.0]',
     r"robot\.mass\.nominal: physically impossible value -4 kg"),
    ("friction 5", 'mu = { nominal = 0.6,', 'mu = { nominal = 5,', r"floor\.mu\.nominal: physically impossible value 5 1: must lie in \[0, 2\]"),
    ("friction range", 'range = [0.3, 0.9], unit = "1" }', 'range = [0.3, 2.5], unit = "1" }', r"floor\.mu\.range\[1\]: physically impossible"),
    ("lo > hi", 'range = [3.0, 6.0], unit = "kg"', 'range = [6.0, 3.0], unit = "kg"', r"robot\.mass\.range: lower end 6 exceeds upper end 3"),
    ("nominal outside", 'mass = { nominal = 4.0,', 'mass = { nominal = 7.0,', r"robot\.mass\.nominal: nominal 7 lies outside its range \[3.0, 6.0\]"),
    ("wrong unit", 'range = [3.0, 6.0], unit = "kg"', 'range = [3.0, 6.0], unit = "m"', r"robot\.mass\.unit: unit 'm' does not measure 'kg'"),
    ("period > manoeuvre", 'duration = { value = 3.0, unit = "s" }', 'duration = { value = 3.0, unit = "ms" }',
     r"manoeuvres\.heading-step\.(duration|heading\.t)"),
    ("integer cpr", 'encoder_cpr = { value = 1560,', 'encoder_cpr = { value = 1560.5,', r"sensors\.encoder_cpr\.value: expected an integer"),
    ("patch friction", 'mu = 0.05\n', 'mu = 5\n', r"manoeuvres\.split-friction-launch\.patches\[0\]\.mu: physically impossible friction"),
    ("unknown wheel", 'wheels = ["FL", "RR"]', 'wheels = ["FL", "XX"]', r"manoeuvres\.wheel-unloaded\.unload\[0\]\.wheels\[1\]: unknown wheel 'XX'"),
    ("schema", 'schema = "robust-pi/scenario@1"', 'schema = "robust-pi/scenario@9"', r"schema: expected 'robust-pi/scenario@1'"),
    ("pwm clamp", 'pwm_limit = { value = 7200,', 'pwm_limit = { value = 9000,', r"firmware\.pwm_limit\.value: PWM clamp 9000 exceeds"),
    ("com outside wheels", 'com_offset_y = { nominal = 0.0, range = [-0.03, 0.03]', 'com_offset_y = { nominal = 0.0, range = [-0.03, 0.1]',
     r"robot\.com_offset_y\.range: physically impossible: \|offset\| up to 0\.1 m reaches robot\.half_track"),
    ("grams", 'mass = { nominal = 4.0, range = [3.0, 6.0], unit = "kg" }', 'mass = { nominal = -4000, range = [3000, 6000], unit = "g" }',
     r"robot\.mass\.nominal: physically impossible value -4 kg"),
    ("bad rule", 'rule = "SIMC"', 'rule = "ZN"', r"baseline\.rule: unknown tuning rule 'ZN'"),
    ("negative latency", 'range = [1.0, 2.0], unit = "samples"', 'range = [-1.0, 2.0], unit = "samples"',
     r"sensors\.yaw_latency\.range\[0\]: physically impossible value -1 samples"),
    ("latency in ms", 'yaw_latency = { nominal = 1.0, range = [1.0, 2.0], unit = "samples" }',
     'yaw_latency = { nominal = 5.0, range = [5.0, 10.0], unit = "ms" }', r"sensors\.yaw_latency\.unit: unit 'ms' does not measure 'samples'"),
    ("zero bandwidth", 'gyro_bandwidth = { value = 98,', 'gyro_bandwidth = { value = 0,',
     r"sensors\.gyro_bandwidth\.value: physically impossible value 0 Hz"),
    ("bandwidth unit", 'gyro_bandwidth = { value = 98, unit = "Hz" }', 'gyro_bandwidth = { value = 98, unit = "ms" }',
     r"sensors\.gyro_bandwidth\.unit: unit 'ms' does not measure 'Hz'"),
]


@pytest.mark.parametrize("what, old, new, pattern", CASES, ids=[c[0] for c in CASES])
def test_bad_input_names_file_and_key(broken, what, old, new, pattern):
    path = broken(old, new)
    with pytest.raises(BadInputError, match=re.escape(str(path)) + ": " + pattern) as info:
        load_scenario(path)
    assert "\n" not in str(info.value)


def test_control_period_longer_than_manoeuvre(broken):
    """The cross-check itself (not a curve-time check): 1 ms manoeuvre, 5 ms control period."""
    path = broken('description = "T6 sensor case', 'description = "T6 sensor case')  # untouched copy
    text = path.read_text().replace('duration = { value = 4.0, unit = "s" }', 'duration = { value = 1.0, unit = "ms" }')
    text = text.replace('vx = { t = [0.0, 0.25], value = [0.0, 0.4], unit = "m/s" }\ngyro_bias',
                        'gyro_bias')
    path.write_text(text)
    with pytest.raises(BadInputError, match=r"manoeuvres\.gyro-bias\.duration: manoeuvre lasts 0\.001 s, shorter than "
                                            r"the control period firmware\.control_period = 0\.005 s"):
        load_scenario(path)


def test_missing_file_is_bad_input(tmp_path):
    with pytest.raises(BadInputError, match=r"nope\.toml: cannot read scenario file"):
        load_scenario(tmp_path / "nope.toml")
