"""Entry point of the ``robust-pi`` console script.

Each verb lives in its own module ``robust_pi.cli.<verb>_cmd`` exposing ``register(app)``; this
module only wires them together and maps library errors to the exit codes of docs/cli.md §exit-codes:
0 done, 1 negative verdict, 2 bad input or usage, 3 numerical failure. Errors are one line on
standard error, never a traceback.
"""

from __future__ import annotations

import importlib
import sys

import typer

from robust_pi import __version__
from robust_pi.cli.help_format import FlagsLookLikeFlagsGroup, finish_help
from robust_pi.errors import RobustPiError

#: Verb name -> module, in the order ``--help`` lists them. A module registers its verb with
#: ``register(app)``. Only the invoked verb's module is imported, so ``robust-pi check`` never
#: loads a solver (the checker's promise), and start-up stays short.
VERBS = {
    "tune": "robust_pi.cli.tune_cmd",
    "certify": "robust_pi.cli.certify_cmd",
    "check": "robust_pi.cli.check_cmd",
    "mu": "robust_pi.cli.mu_cmd",
    "hinfstruct": "robust_pi.cli.hinfstruct_cmd",
    "simulate": "robust_pi.cli.simulate_cmd",
    "compare": "robust_pi.cli.compare_cmd",
    "export-c": "robust_pi.cli.export_c_cmd",
    "identify": "robust_pi.cli.identify_cmd",
}
VERB_MODULES = tuple(VERBS.values())


def build_app(only: str | None = None) -> typer.Typer:
    """Build the Typer application: every verb, or only the verb named by ``only``."""
    app = typer.Typer(
        name="robust-pi",
        help="Certified robust tuning of a Mecanum robot's heading PI controller.",
        no_args_is_help=True,
        pretty_exceptions_enable=False,
        add_completion=False,
        cls=FlagsLookLikeFlagsGroup,
    )
    app.callback()(_root)
    modules = [VERBS[only]] if only in VERBS else VERB_MODULES
    for module_name in modules:
        importlib.import_module(module_name).register(app)
    finish_help(app)
    return app


def invoked_verb(argv: list[str]) -> str | None:
    """The verb of a command line: its first argument, when that names a verb."""
    return argv[0] if argv and argv[0] in VERBS else None


def _print_version(value: bool) -> None:
    if value:
        typer.echo(f"robust-pi {__version__}")
        raise typer.Exit(0)


def _root(
    version: bool = typer.Option(
        False, "--version", help="Print the version and exit.", is_eager=True, callback=_print_version
    ),
) -> None:
    """Certified robust tuning of a Mecanum robot's heading PI controller.

    The explicit group callback also keeps ``robust-pi <verb> ...`` a group even when only one verb
    is registered (Typer would otherwise collapse the app into that single command).
    """


def run(argv: list[str] | None = None) -> int:
    """Run the CLI; returns (and, as a script, exits with) the contract's exit code."""
    args = sys.argv[1:] if argv is None else list(argv)
    app = build_app(only=invoked_verb(args))
    try:
        returned = app(args=args, standalone_mode=False)
    except RobustPiError as exc:
        typer.echo(f"robust-pi: error: {exc}", err=True)
        return _exit(exc.exit_code, argv)
    except typer.Abort:
        typer.echo("robust-pi: aborted", err=True)
        return _exit(1, argv)
    except typer.TyperException as exc:  # usage errors of the vendored click: exit 2
        show = getattr(exc, "show", None)
        if show is not None:
            show()
        else:
            typer.echo(f"robust-pi: error: {exc}", err=True)
        return _exit(int(getattr(exc, "exit_code", 2) or 2), argv)
    code = returned if isinstance(returned, int) else 0
    return _exit(code, argv)


def _exit(code: int, argv: list[str] | None) -> int:
    if argv is None:
        sys.exit(code)
    return code


if __name__ == "__main__":
    run()
