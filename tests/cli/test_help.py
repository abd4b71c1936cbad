"""Every verb's ``--help``: files written, default folder, exit codes 0-3, flags without a value
placeholder, and the manoeuvre names (robust_pi.cli.verb_help, robust_pi.cli.help_format)."""

from __future__ import annotations

import re

import pytest

from robust_pi.cli.main import VERBS, run
from robust_pi.cli.verb_help import DEFAULT_OUT, VERB_HELP
from robust_pi.scenario.registry import CONTRACT_MANOEUVRES


def _help(capsys, monkeypatch, *argv: str) -> str:
    monkeypatch.setenv("COLUMNS", "200")        # one rendering width, so phrases are not wrapped apart
    assert run([*argv, "--help"]) == 0
    return capsys.readouterr().out


def _words(text: str) -> str:
    """The help text without the panel borders and with runs of blanks collapsed."""
    return re.sub(r"\s+", " ", re.sub(r"[│╭╮╰╯─]", " ", text))


@pytest.mark.parametrize("verb", list(VERBS))
def test_help_lists_files_and_every_exit_code(verb, capsys, monkeypatch):
    text = _words(_help(capsys, monkeypatch, verb))
    assert "Writes:" in text and "Exit codes:" in text
    for name in VERB_HELP[verb].files:
        assert _words(name) in text
    for code in (0, 1, 2, 3):
        assert re.search(rf"\b{code} [a-z]", text.rsplit("Exit codes:", 1)[1]), (verb, code)
    if verb in DEFAULT_OUT:
        assert f"default ./{DEFAULT_OUT[verb]}" in text and f"default: {DEFAULT_OUT[verb]}" in text


@pytest.mark.parametrize("argv", [[], *([verb] for verb in VERBS)], ids=["robust-pi", *VERBS])
def test_flags_render_without_a_type(argv, capsys, monkeypatch):
    text = _help(capsys, monkeypatch, *argv)
    assert "<bool>" not in text
    assert re.search(r"--help\s+Show this message", text)


def test_quiet_and_json_flags_take_no_value(capsys, monkeypatch):
    text = _help(capsys, monkeypatch, "check")
    assert re.search(r"--quiet\s+Print only the verdict", text) and re.search(r"--json\s+Print the check", text)


def test_mu_and_hinfstruct_say_their_out_is_a_file(capsys, monkeypatch):
    for verb in ("mu", "hinfstruct"):
        assert "only with --out RESULT: a file, not a folder" in _words(_help(capsys, monkeypatch, verb))


def test_default_folders_are_distinct():
    folders = list(DEFAULT_OUT.values())
    assert len(set(folders)) == len(folders) and all(not f.is_absolute() and f.suffix == "" for f in folders)


@pytest.mark.parametrize("verb", ["simulate", "compare"])
def test_manoeuvre_help_lists_the_shipped_names(verb, capsys, monkeypatch):
    text = _words(_help(capsys, monkeypatch, verb))
    assert all(name in text for name in CONTRACT_MANOEUVRES)
    assert "--manoeuvre NAME" in text


@pytest.mark.parametrize("verb", ["simulate", "compare"])
def test_wrong_manoeuvre_exits_2_listing_the_names(verb, tmp_path, capsys):
    out = tmp_path / "out"
    assert run([verb, "--manoeuvre", "split-friction", "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "--manoeuvre: unknown manoeuvre 'split-friction'" in err
    assert all(name in err for name in CONTRACT_MANOEUVRES)
    assert not out.exists()
