"""`mu` and `hinfstruct` stop at --max-minutes of wall-clock time even when the lower estimate let
the job start: exit 2 naming the flag, no result file, within a bounded time of the budget; the
limit leaves no alarm or handler behind."""

import json
import signal
import time

import numpy as np
import pytest

from robust_pi.cli.main import run
from robust_pi.errors import BadInputError
from robust_pi.io.limits import wall_clock_limit

N = 20
BUDGET_MIN = 0.005          # 0.3 s: above the estimate of an N-state job, below its run time
#: How long after the deadline a run may still take to stop: one call into compiled code (an
#: eigenproblem or a solver call of an N-state job takes milliseconds) plus the process's teardown.
SLACK_S = 20.0


def _limit(seconds):
    return wall_clock_limit(seconds, override="--max-minutes (now x)", source="job", key="--max-minutes", what="x")


def test_a_block_past_its_budget_is_stopped_and_the_handler_restored():
    before = signal.getsignal(signal.SIGALRM)
    start = time.monotonic()
    with pytest.raises(BadInputError, match="stopped after .* raise --max-minutes"):
        with _limit(0.2):
            while True:
                pass
    assert time.monotonic() - start < 5.0
    assert signal.getsignal(signal.SIGALRM) is before and signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)


def test_a_stop_swallowed_by_the_computation_still_stops_it():
    """Compiled code that checks signals may swallow the stop (CasADi returns no result); a block
    that then fails otherwise, or even ends normally, is still stopped: no result past the budget."""
    with pytest.raises(BadInputError, match="stopped after"):
        with _limit(0.1):
            try:
                while True:
                    pass
            except BaseException:
                pass
    with pytest.raises(BadInputError, match="stopped after"):
        with _limit(0.1):
            try:
                while True:
                    pass
            except BaseException:
                raise AttributeError("'NoneType' object has no attribute 'reshape'") from None
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)


def test_a_block_within_its_budget_is_untouched():
    with _limit(0.5):
        value = sum(range(1000))
    time.sleep(0.7)           # the timer was cancelled: no late alarm
    assert value == 499500 and signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)


@pytest.fixture()
def files(tmp_path):
    rng = np.random.default_rng(5)
    a = rng.standard_normal((N, N)) / np.sqrt(N)
    a -= (np.max(np.linalg.eigvals(a).real) + 0.5) * np.eye(N)
    mu = {"schema": "robust-pi/mu-problem@1", "blocks": [[1, 1], [1, 1], [-1, 0]],
          "system": {"A": a.tolist(), "B": rng.standard_normal((N, 3)).tolist(),
                     "C": rng.standard_normal((3, N)).tolist(), "D": np.zeros((3, 3)).tolist(), "dt": None}}
    plant = {"schema": "robust-pi/plant@1", "dt": None, "A": a.tolist(), "B1": rng.standard_normal((N, 1)).tolist(),
             "B2": rng.standard_normal((N, 1)).tolist(), "C1": rng.standard_normal((1, N)).tolist(),
             "C2": rng.standard_normal((1, N)).tolist(), "D11": [[0.0]], "D12": [[0.1]], "D21": [[0.1]],
             "D22": [[0.0]]}
    paths = tmp_path / "mu.json", tmp_path / "plant.json"
    paths[0].write_text(json.dumps(mu))
    paths[1].write_text(json.dumps(plant))
    return paths


@pytest.mark.parametrize("verb", ["mu", "hinfstruct"])
def test_verb_is_stopped_at_its_wall_clock_budget(files, tmp_path, capsys, verb):
    source = files[0] if verb == "mu" else files[1]
    out = tmp_path / "r.json"
    start = time.monotonic()
    code = run([verb, str(source), "--max-minutes", str(BUDGET_MIN), "--out", str(out), "--quiet"])
    elapsed = time.monotonic() - start
    err = capsys.readouterr().err
    assert code == 2, err
    assert "stopped after" in err and "--max-minutes" in err and str(source) in err and "Traceback" not in err
    assert not out.exists() and not list(tmp_path.glob(".r.json.*.tmp"))
    assert elapsed < 60.0 * BUDGET_MIN + SLACK_S
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)
