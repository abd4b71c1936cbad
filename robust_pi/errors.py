"""Error types and the exit codes the CLI maps them to (docs/cli.md §exit-codes).

* ``BadInputError`` (exit 2): the user's file or arguments are wrong. The message names the file
  and the key path, says what was expected and what was found.
* ``NegativeVerdict`` (exit 1): the computation worked and the answer is "no" (certificate
  invalid, goal not met, no stabilising controller of that structure).
* ``NumericalFailure`` (exit 3): a numerical step failed (solver status not optimal, inaccurate
  status, non-convergence). The message names the step and what to try.
"""

from __future__ import annotations


class RobustPiError(Exception):
    """Base class of every error the CLI turns into an exit code."""

    exit_code = 1


class BadInputError(RobustPiError, ValueError):
    """Bad input or usage: names the file and key path (exit code 2)."""

    exit_code = 2

    def __init__(self, message: str, *, source: str | None = None, key: str | None = None):
        self.source = source
        self.key = key
        where = ": ".join(part for part in (source, key) if part)
        super().__init__(f"{where}: {message}" if where else message)


class NegativeVerdict(RobustPiError):
    """A valid computation whose verdict is negative (exit code 1)."""

    exit_code = 1


class NumericalFailure(RobustPiError, RuntimeError):
    """A numerical step failed and could not be recovered (exit code 3)."""

    exit_code = 3

    def __init__(self, step: str, reason: str, hint: str = ""):
        self.step = step
        self.reason = reason
        self.hint = hint
        text = f"numerical failure in {step}: {reason}"
        super().__init__(f"{text}; try: {hint}" if hint else text)
