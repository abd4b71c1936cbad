"""How ``--help`` looks: flags without a value placeholder, and every verb's epilog (verb_help).

Typer renders the type of every option in the help panel, so a boolean flag reads
``--quiet <bool>`` as if it took a value. ``FlagsLookLikeFlags`` gives every flag (an option that
takes no value: ``--quiet``, ``--json``, ``--help``, ``--version``, ``--x/--no-x``) an empty
metavar, which the help renderer prints instead of the type. Parsing is unchanged.
"""

from __future__ import annotations

import typer
from typer.core import TyperCommand, TyperGroup

from robust_pi.cli.verb_help import epilog


def _blank_flag_metavars(params) -> list:
    for param in params:
        if getattr(param, "is_flag", False) and not getattr(param, "count", False) and param.metavar is None:
            param.metavar = ""
    return params


class FlagsLookLikeFlags(TyperCommand):
    """A verb whose flags render as ``--quiet``, not ``--quiet <bool>``."""

    def get_params(self, ctx):
        return _blank_flag_metavars(super().get_params(ctx))


class FlagsLookLikeFlagsGroup(TyperGroup):
    """The ``robust-pi`` group itself (``--version``, ``--help``), rendered the same way."""

    def get_params(self, ctx):
        return _blank_flag_metavars(super().get_params(ctx))


def finish_help(app: typer.Typer) -> None:
    """Give every registered verb the flag rendering and its epilog (files written, exit codes),
    unless the verb set its own."""
    for info in app.registered_commands:
        if info.cls in (None, TyperCommand):      # Typer's default class: not a verb's own choice
            info.cls = FlagsLookLikeFlags
        if info.epilog is None:
            info.epilog = epilog(info.name)
