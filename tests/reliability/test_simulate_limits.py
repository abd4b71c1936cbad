"""`simulate --runs N` beyond the budget or the memory: refused at once with exit 2, the estimated
time and memory and the flag to override; no output folder. The estimate's arithmetic is checked
against the run-step count of the packaged scenario: the runs go in chunks, so the memory grows
with the chunk's batch and, per run, only by the kept metrics (robust_pi.validation.cost)."""

import pytest

from robust_pi.cli.main import run
from robust_pi.cli.simulate_cmd import DEFAULT_CHUNK_RUNS
from robust_pi.io import limits
from robust_pi.scenario import default_scenario_path, load_scenario
from robust_pi.validation import cost


def test_estimate_counts_run_steps():
    scenario = load_scenario(default_scenario_path())
    names = tuple(m.name for m in scenario.manoeuvres)
    period = scenario.firmware.control_period.value
    steps = [round(m.duration / period) for m in scenario.manoeuvres]
    assert cost.run_steps(scenario, names, 7) == 7 * sum(steps)
    estimate = cost.simulate_estimate(scenario, names, 100000, chunk_runs=250, workers=2)
    assert estimate.memory_bytes == pytest.approx(cost.BASE_BYTES + cost.BYTES_PER_RUN_STEP * 2 * 250 * max(steps)
                                                  + cost.BYTES_PER_RUN_RESULT * 100000 * len(names))
    assert estimate.seconds == pytest.approx(cost.BASE_SECONDS + cost.SECONDS_PER_RUN_STEP * 100000 * sum(steps))
    small = cost.simulate_estimate(scenario, names, 3, chunk_runs=250)
    assert small.memory_bytes == pytest.approx(cost.BASE_BYTES + cost.BYTES_PER_RUN_STEP * 3 * max(steps)
                                               + cost.BYTES_PER_RUN_RESULT * 3 * len(names))


def test_over_max_runs_is_refused_with_estimate_and_flag(tmp_path, capsys):
    out = tmp_path / "o"
    assert run(["simulate", "--runs", "11", "--max-runs", "10", "--quiet", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "--runs" in err and "--max-runs" in err and "estimated" in err and "MB of memory" in err
    assert "Traceback" not in err and not out.exists()


def test_100000_runs_beyond_memory_are_refused_even_with_a_raised_budget(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(limits, "available_memory", lambda: 1e9)
    out = tmp_path / "o"
    assert run(["simulate", "--runs", "100000", "--max-runs", "1000000", "--quiet", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "1.0 GB available" in err and "does not override" in err and not out.exists()


def test_100000_runs_fit_in_a_few_gigabytes_in_chunks():
    scenario = load_scenario(default_scenario_path())
    names = tuple(m.name for m in scenario.manoeuvres)
    estimate = cost.simulate_estimate(scenario, names, 100000, chunk_runs=DEFAULT_CHUNK_RUNS)
    assert estimate.memory_bytes < 4e9


def test_100000_runs_within_memory_are_refused_by_the_default_budget(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(limits, "available_memory", lambda: 1e12)
    assert run(["simulate", "--runs", "100000", "--quiet", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    scenario = load_scenario(default_scenario_path())
    estimate = cost.simulate_estimate(scenario, tuple(m.name for m in scenario.manoeuvres), 100000,
                                      chunk_runs=DEFAULT_CHUNK_RUNS)
    assert "raise --max-runs" in err and limits.format_bytes(estimate.memory_bytes) in err
