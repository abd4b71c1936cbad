"""The JSON examples of docs/formats.md are accepted by the package's own readers.

Every ```json block of docs/formats.md is dispatched on its ``schema``: input formats go through
their strict reader (and a certificate through the exact checker, which must find it valid);
output-only formats are compared with what the writer produces (key sets; the μ result also by
value). A block with a schema the test does not know fails, so a new example cannot go untested.
Every schema tag the package writes or reads must be described in docs/formats.md or
docs/scenarios.md.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from types import SimpleNamespace

import pytest

ROOT = Path(__file__).resolve().parent.parent
FORMATS = ROOT / "docs" / "formats.md"
BLOCK = re.compile(r"```json\n(.*?)```", re.S)


def _examples() -> list[dict]:
    return [json.loads(text) for text in BLOCK.findall(FORMATS.read_text(encoding="utf-8"))]


def _by_schema(schema: str) -> list[dict]:
    found = [doc for doc in _examples() if doc.get("schema") == schema]
    assert found, f"docs/formats.md has no example of {schema}"
    return found


def test_every_example_is_json_with_a_known_schema():
    examples = _examples()
    assert len(examples) >= 10
    assert {doc["schema"] for doc in examples} <= set(CHECKS), "an example without a check in this test"


def _mu_problem(doc, tmp_path):
    from robust_pi.mu.problem import parse_mu_problem
    problem = parse_mu_problem(doc, "docs/formats.md")
    assert (problem.matrix is None) != (problem.system is None)


def _mu_result(doc, tmp_path):
    from robust_pi.mu import MuOptions, mu_bounds
    from robust_pi.mu.problem import parse_mu_problem
    source = next(d for d in _by_schema("robust-pi/mu-problem@1") if d["blocks"] == doc["blocks"] and "matrix" in d)
    problem = parse_mu_problem(source, "docs/formats.md")
    result = mu_bounds(problem.matrix, problem.structure, MuOptions()).to_json()
    assert set(result) == set(doc)
    assert result["upper"] == pytest.approx(doc["upper"], rel=1e-6)
    assert doc["lower"] <= doc["upper"]


def _plant(doc, tmp_path):
    from robust_pi.synthesis.plant_io import plant_from_json
    plant = plant_from_json(doc, "docs/formats.md")
    assert (plant.nw, plant.nu) == (len(doc["B1"][0]), len(doc["B2"][0]))


def _hinfstruct_result(doc, tmp_path):
    from robust_pi.cli.hinfstruct_cmd import result_document
    from robust_pi.synthesis.solve import SynthesisStatus
    fields = dict(status=SynthesisStatus.SUCCESS, message="", gamma=1.0, design_gamma=1.0, gains={}, stable=True,
                  spectral_abscissa=-1.0, iterations=1, evaluations=1, seconds=0.0, seed=0, restarts=0,
                  start_values=(1.0,), norm_fallbacks=0)
    written = result_document(SimpleNamespace(**fields), structure="pi", plant_path="plant.json", dt=None)
    assert set(written) == set(doc)
    assert doc["status"] in {s.value for s in SynthesisStatus}


def _gains(doc, tmp_path):
    from robust_pi.export.gains_reader import read_gains
    from robust_pi.export.schedule import read_schedule
    path = tmp_path / "gains.json"
    path.write_text(json.dumps(doc), encoding="utf-8")
    if doc["kind"] == "scheduled":
        table = read_schedule(path, control_period=doc["control_period"])
        assert table.kp.tolist() == doc["kp"] and table.ki.tolist() == doc["ki"]
        # at a node the bilinear interpolation returns the node's gains
        assert table.gains(doc["axes"]["e_y"][0], doc["axes"]["de_y"][0]) == (doc["kp"][0][0], doc["ki"][0][0])
        return
    gains = read_gains(path, control_period=doc.get("control_period", 0.005))
    assert (gains.kp, gains.ki) == (doc["kp"], doc["ki"])


def _controller(doc, tmp_path):
    from robust_pi.export.controller import read_controller
    path = tmp_path / "controller.json"
    path.write_text(json.dumps(doc), encoding="utf-8")
    A, B, C, D, dt = read_controller(path)
    gains = _by_schema("robust-pi/gains@1")[0]
    ki_t = gains["ki"] * dt
    # value/e = D + C B/(z - 1) must be the gains example's Kp + Ki T z/(z - 1) (printed to 9 digits)
    assert (A[0, 0], B[0, 0]) == (1.0, 1.0)
    assert C[0, 0] == pytest.approx(ki_t, rel=1e-8)
    assert D[0, 0] == pytest.approx(gains["kp"] + ki_t, rel=1e-8)


def _metrics(doc, tmp_path):
    from robust_pi.validation.metrics_doc import FIELDS, worst_over_runs
    run = {key: 1.0 for key in FIELDS} | {"unstable": False, "oscillating": False}
    expected = set(worst_over_runs((run, run)))
    for figures in doc["manoeuvres"].values():
        assert set(figures) == expected


def _comparison(doc, tmp_path):
    from robust_pi.validation.compare import comparison_metrics
    from robust_pi.validation.metrics_doc import FIELDS
    run = {key: 1.0 for key in FIELDS} | {"unstable": False, "oscillating": False}
    result = SimpleNamespace(manoeuvres=(SimpleNamespace(name="strafe-step", per_run=(run,)),))
    spec = SimpleNamespace(name="robust", describe=lambda: {})
    written = comparison_metrics(SimpleNamespace(scenario="s", seed=0, runs=1, controllers=(spec,),
                                                 results={"robust": result}, unavailable={}))
    assert set(written) == set(doc)
    for controller in doc["controllers"].values():
        assert set(controller) == set(written["controllers"]["robust"])
        for figures in controller["manoeuvres"].values():
            assert set(figures) == set(written["controllers"]["robust"]["manoeuvres"]["strafe-step"])


def _certificate(doc, tmp_path):
    from robust_pi.certificate.check import check_certificate
    report = check_certificate(doc, "docs/formats.md")
    assert report.valid, report.failures


def _heading_model(doc, tmp_path):
    from robust_pi.uncertain.identification.heading_model import OPTIONAL, load_heading_model, model_document
    path = tmp_path / "plant.json"
    path.write_text(json.dumps(doc), encoding="utf-8")
    model = load_heading_model(path)
    assert (model.k.nominal, [model.k.lo, model.k.hi]) == (doc["k"]["nominal"], doc["k"]["range"])
    assert (model.period, model.residual, model.runs) == (doc["period_s"], doc["residual"], doc["source"]["runs"])
    provenance = {key: doc[key] for key in OPTIONAL if key in doc}
    assert model_document(model, **provenance) == doc


CHECKS = {
    "robust-pi/mu-problem@1": _mu_problem,
    "robust-pi/mu-result@1": _mu_result,
    "robust-pi/plant@1": _plant,
    "robust-pi/hinfstruct-result@1": _hinfstruct_result,
    "robust-pi/gains@1": _gains,
    "robust-pi/controller@1": _controller,
    "robust-pi/metrics@1": _metrics,
    "robust-pi/comparison@1": _comparison,
    "robust-pi/certificate@1": _certificate,
    "robust-pi/heading-model@1": _heading_model,
}


@pytest.mark.parametrize("index", range(len(BLOCK.findall(FORMATS.read_text(encoding="utf-8")))))
def test_example_is_accepted(index, tmp_path):
    doc = _examples()[index]
    CHECKS[doc["schema"]](doc, tmp_path)


def test_minimal_gains_file_of_the_text_is_accepted(tmp_path):
    from robust_pi.export.gains_reader import read_gains
    text = FORMATS.read_text(encoding="utf-8")
    minimal = re.search(r"`(\{\"schema\": \"robust-pi/gains@1\", \"kind\": \"fixed\", \"kp\": 5\.0, \"ki\": 5\.0\})`", text)
    assert minimal, "the minimal gains file is no longer quoted in docs/formats.md"
    path = tmp_path / "g.json"
    path.write_text(minimal.group(1), encoding="utf-8")
    assert read_gains(path, control_period=0.005).kp == 5.0


def test_gains_csv_headers_match_the_writer():
    from robust_pi.export.gains import gains_csv, schedule_document
    text = FORMATS.read_text(encoding="utf-8")
    fixed = gains_csv({"kind": "fixed", "kp": 1.0, "ki": 1.0, "control_period": 0.005, "mu_peak": 0.5})
    assert f"`{fixed.splitlines()[0]}`" in text
    schedule = schedule_document(e_breakpoints=[0.0, 0.5], de_breakpoints=[0.0], kp=[[1.0], [2.0]],
                                 ki=[[1.0], [2.0]], period=0.005)
    assert f"`{gains_csv(schedule).splitlines()[0]}`" in text


def test_every_schema_of_the_package_is_documented():
    tags = set()
    for path in (ROOT / "robust_pi").rglob("*.py"):
        tags |= set(re.findall(r"robust-pi/([a-z-]+)@(\d+)", path.read_text(encoding="utf-8")))
    docs = FORMATS.read_text(encoding="utf-8") + (ROOT / "docs" / "scenarios.md").read_text(encoding="utf-8")
    missing = sorted(f"robust-pi/{kind}@{version}" for kind, version in tags
                     if f"{kind}@{version}" not in docs)
    assert not missing, f"schemas used by the package but not described in docs/: {missing}"
