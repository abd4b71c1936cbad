"""`robust-pi export-c`: deterministic bytes, provenance, and bad input (exit 2, nothing written)."""

from __future__ import annotations

import hashlib
import json
import math

import pytest

from helpers_export import GAINS, write_gains
from robust_pi import __version__
from robust_pi.cli.main import run
from robust_pi.errors import BadInputError
from robust_pi.export.c_fixed import quantise
from robust_pi.export.c_float import c_float_literal, float32
from robust_pi.export.c_inputs import read_export_spec
from robust_pi.export.c_source import HEADER_NAME, SOURCE_NAME, generate_c
from robust_pi.scenario import default_scenario_path, load_scenario

NAMES = sorted((HEADER_NAME, SOURCE_NAME))


def _files(directory):
    return {p.name: p.read_bytes() for p in sorted(directory.iterdir())}


@pytest.mark.parametrize("fixed", [(), ("--fixed-point",)])
def test_export_is_deterministic_across_runs_and_directories(tmp_path, fixed):
    outputs = []
    for where in ("a", "b"):
        (tmp_path / where).mkdir()
        gains = write_gains(tmp_path / where)
        assert run(["export-c", str(gains), "--out", str(tmp_path / where / "fw"), "--quiet", *fixed]) == 0
        outputs.append(_files(tmp_path / where / "fw"))
    assert sorted(outputs[0]) == NAMES and outputs[0] == outputs[1]


def test_export_provenance_names_hashes_certificate_and_version(tmp_path):
    gains = write_gains(tmp_path, {"provenance": {**GAINS["provenance"], "scenario_sha256": "ab" * 32}})
    out = tmp_path / "fw"
    assert run(["export-c", str(gains), "--out", str(out), "--quiet", "--allow-mismatch"]) == 0
    scenario = load_scenario(default_scenario_path())
    for name in NAMES:
        text = (out / name).read_text()
        assert hashlib.sha256(gains.read_bytes()).hexdigest() in text
        assert f"{scenario.name} sha256 {scenario.sha256}" in text
        assert "certificate.json, margin 1.0752" in text and f"robust-pi {__version__}" in text
        assert str(tmp_path) not in text          # no directories: bytes independent of where it ran
        assert "NOTE: the gains name scenario sha256 " + "ab" * 32 in text    # a foreign hash, exported with the override
        assert "EXPORTED DESPITE A MISMATCH" in text


def test_export_json_result_and_variants_differ(tmp_path, capsys):
    gains = write_gains(tmp_path)
    assert run(["export-c", str(gains), "--out", str(tmp_path / "f"), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["schema"] == "robust-pi/export-c@1" and result["variant"] == "float"
    assert (result["kp"], result["ki"], result["control_period"]) == (28.57, 204.1, 0.005)
    assert run(["export-c", str(gains), "--out", str(tmp_path / "q"), "--quiet", "--fixed-point"]) == 0
    fixed_header = (tmp_path / "q" / HEADER_NAME).read_text()
    assert "int32_t robust_pi_heading_update" in fixed_header and "#include <stdint.h>" in fixed_header
    assert f"INT32_C({math.floor(28.57 * 65536 + 0.5)})" in fixed_header
    assert "float robust_pi_heading_update" in (tmp_path / "f" / HEADER_NAME).read_text()


def test_export_float_literals_are_exact():
    for x in (28.57, 1.0205, 3.0, 0.005, 1e-30, 0.0):
        literal = c_float_literal(float32(x))
        assert literal.endswith("f") and float.fromhex(literal[:-1]) == float32(x)


def test_export_quantisation_is_round_to_nearest_within_half_lsb():
    for x in (28.57, 1.0205, 0.0035, 3.0, 32767.99):
        c = quantise(x, source="g", key="kp")
        assert abs(c.q / 65536 - x) == pytest.approx(c.error, abs=1e-15) and c.error <= 2.0 ** -17


BAD = [
    ({"kind": "scheduled", "axes": {}}, None, "axes.e_y"),
    ({"kind": "table"}, None, "kind"),
    ({"schema": "robust-pi/controller@1"}, None, "schema"),
    ({"control_period": 0.01}, None, "control_period"),
    ({"kp": -1.0}, None, "kp"),
    ({"extra": 1}, None, "extra"),
    (None, '{"schema": "robust-pi/gains@1", "kind": "fixed", "kp": NaN, "ki": 1.0}', "kp"),
    (None, '{"schema": "robust-pi/gains@1", "kind": "fixed", "kp": 1.0, "ki": Infinity}', "ki"),
    (None, '{"schema": "robust-pi/gains@1", "kind": "fixed", "kp": 1.0', None),
]


@pytest.mark.parametrize("changes, text, key", BAD)
def test_export_bad_gains_exit_2_and_write_nothing(tmp_path, capsys, changes, text, key):
    gains = write_gains(tmp_path, changes, text=text)
    out = tmp_path / "fw"
    assert run(["export-c", str(gains), "--out", str(out)]) == 2
    message = capsys.readouterr().err
    assert str(gains) in message and (key is None or f": {key}:" in message)
    assert not out.exists()


@pytest.mark.parametrize("changes, key", [({"kp": 40000.0}, "kp"), ({"ki": 1e-3}, "ki")])
def test_export_fixed_point_refuses_gains_that_do_not_fit(tmp_path, capsys, changes, key):
    """Kp >= 2^15 overflows Q16.16; Ki*Tc = 5e-6 < 2^-17 would round to 0 (no integral action left)."""
    gains = write_gains(tmp_path, changes)
    assert run(["export-c", str(gains), "--out", str(tmp_path / "float")]) == 0       # float holds them
    assert run(["export-c", str(gains), "--out", str(tmp_path / "fw"), "--fixed-point"]) == 2
    assert f"{gains}: {key}:" in capsys.readouterr().err and not (tmp_path / "fw").exists()


def test_export_missing_files_exit_2(tmp_path, capsys):
    assert run(["export-c", str(tmp_path / "absent.json"), "--out", str(tmp_path / "fw")]) == 2
    gains = write_gains(tmp_path)
    assert run(["export-c", str(gains), "--out", str(tmp_path / "fw"), "--scenario", str(tmp_path / "x.toml")]) == 2
    assert not (tmp_path / "fw").exists()


def test_export_spec_reads_the_scenario_clamp_and_period(tmp_path):
    spec = read_export_spec(write_gains(tmp_path, {"control_period": 0.005}))
    scenario = load_scenario(default_scenario_path())
    assert spec.heading_limit == scenario.firmware.heading_limit.value
    assert spec.ki_t == 204.1 * scenario.firmware.control_period.value
    with pytest.raises(BadInputError, match="kind"):
        read_export_spec(write_gains(tmp_path, {"kind": "table"}, name="s.json"))
    assert set(generate_c(spec).files) == set(NAMES)


def _scenario_variant(tmp_path, name: str, old: str, new: str):
    text = default_scenario_path().read_text()
    assert text.count(old) == 1
    path = tmp_path / name
    path.write_text(text.replace(old, new))
    return path


def test_export_uses_the_named_scenario_period_and_clamp(tmp_path, capsys):
    """--scenario S: its 10 ms period refuses 5 ms gains (key control_period) and takes 10 ms ones;
    a clamp beyond Q16.16 is refused for --fixed-point naming the scenario key."""
    slow = _scenario_variant(tmp_path, "slow.toml", 'control_period = { value = 5.0, unit = "ms" }',
                             'control_period = { value = 10.0, unit = "ms" }')
    gains = write_gains(tmp_path)
    assert run(["export-c", str(gains), "--out", str(tmp_path / "fw"), "--scenario", str(slow)]) == 2
    assert f"{gains}: control_period:" in capsys.readouterr().err and not (tmp_path / "fw").exists()
    gains10 = write_gains(tmp_path, {"control_period": 0.01, "provenance": {}}, name="g10.json")   # hand-written for S: no provenance tie
    assert run(["export-c", str(gains10), "--out", str(tmp_path / "fw"), "--scenario", str(slow), "--quiet"]) == 0
    assert "Tc = 0.01 s" in (tmp_path / "fw" / HEADER_NAME).read_text()
    wide = _scenario_variant(tmp_path, "wide.toml", 'heading_limit = { value = 3.0, unit = "rad/s" }',
                             'heading_limit = { value = 40000.0, unit = "rad/s" }')
    gains = write_gains(tmp_path, {"provenance": {}}, name="g5.json")   # hand-written for S: no provenance tie
    assert run(["export-c", str(gains), "--out", str(tmp_path / "q"), "--scenario", str(wide), "--fixed-point"]) == 2
    assert f"{wide}: firmware.heading_limit:" in capsys.readouterr().err and not (tmp_path / "q").exists()


def test_export_reads_the_document_tune_writes(tmp_path):
    """The gains@1 writer of robust_pi.export.gains (what `tune` writes) is accepted as is."""
    from robust_pi.export.gains import gains_document
    from robust_pi.io.atomic import dumps_json

    doc = gains_document(kp=7.25, ki=11.5, period=0.005, mu_peak=0.81, certified_beta=0.8,
                         scenario_name="mecanum-heading-v1", scenario_path=str(default_scenario_path()),
                         formulation_name="robust-pi-v1", formulation_path=str(default_scenario_path()), seed=3,  # only hashed
                         certificate="certificate.json")
    gains = write_gains(tmp_path, text=dumps_json(doc))
    assert run(["export-c", str(gains), "--out", str(tmp_path / "fw"), "--quiet", "--fixed-point"]) == 0
    header = (tmp_path / "fw" / HEADER_NAME).read_text()
    assert "certificate.json, margin 1.25 (claim.margin, 1/beta)" in header and "NOTE" not in header
    assert f"INT32_C({math.floor(7.25 * 65536 + 0.5)})" in header and "mu peak:     0.81" in header


def test_export_float_refuses_a_gain_beyond_float_range(tmp_path, capsys):
    gains = write_gains(tmp_path, {"kp": 1e39})
    assert run(["export-c", str(gains), "--out", str(tmp_path / "fw")]) == 2
    assert f"{gains}: kp:" in capsys.readouterr().err and not (tmp_path / "fw").exists()
    with pytest.raises(BadInputError, match="does not fit a single-precision float"):
        generate_c(read_export_spec(gains))


def test_export_unwritable_out_is_bad_input(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    assert run(["export-c", str(write_gains(tmp_path)), "--out", str(blocker)]) == 2
    assert f"{blocker}: --out:" in capsys.readouterr().err and blocker.read_text() == "not a directory"


def test_export_fixed_point_quantise_messages():
    with pytest.raises(BadInputError, match="does not fit Q16.16"):
        quantise(32768.0, source="g.json", key="kp")
    with pytest.raises(BadInputError, match="rounds to 0 in Q16.16"):
        quantise(2.0 ** -18, source="g.json", key="ki")
