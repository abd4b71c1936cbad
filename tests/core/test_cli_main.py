"""The CLI entry point: every verb has --help; usage errors exit 2 (docs/cli.md §exit-codes)."""

import importlib

import pytest

from robust_pi.cli.main import VERB_MODULES, build_app, run


def verb_names():
    app = build_app()
    return [command.name for command in app.registered_commands]


def test_every_verb_module_registers_a_command():
    assert len(verb_names()) >= len(VERB_MODULES)
    for module_name in VERB_MODULES:
        assert hasattr(importlib.import_module(module_name), "register")


@pytest.mark.parametrize("verb", verb_names())
def test_every_verb_has_help_and_the_common_flags(verb, capsys):
    assert run([verb, "--help"]) == 0
    text = capsys.readouterr().out
    for flag in ("--quiet", "--json"):
        assert flag in text, f"{verb} --help lacks {flag}"


def test_unknown_verb_is_a_usage_error(capsys):
    assert run(["no-such-verb"]) == 2
    assert "No such command" in capsys.readouterr().err


def test_unknown_option_is_a_usage_error():
    assert run(["simulate", "--no-such-option"]) == 2


def test_version_flag(capsys):
    from robust_pi import __version__

    assert run(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"robust-pi {__version__}"


def test_check_verb_loads_no_solver():
    """`robust-pi check` proves a certificate without any solver: none is even imported."""
    import json
    import subprocess
    import sys
    from pathlib import Path

    certificate = Path(__file__).parents[1] / "certificate" / "data" / "heading-dev-cert.json"
    probe = (
        "import sys\n"
        "from robust_pi.cli.main import run\n"
        f"code = run(['check', {str(certificate)!r}, '--quiet'])\n"
        "solvers = sorted(m for m in ('cvxpy', 'clarabel', 'casadi', 'scipy.optimize') if m in sys.modules)\n"
        "print(__import__('json').dumps([code, solvers]))\n"
    )
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    code, solvers = json.loads(done.stdout.strip().splitlines()[-1])
    assert code == 0
    assert solvers == []
