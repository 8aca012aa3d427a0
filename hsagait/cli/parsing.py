"""How the command line is parsed: a negative number is a value, never an option.

Click reads any word that starts with ``-`` as an option, so ``hsagait goto 0.45 -0.1`` failed
with "No such option: -0". Every command of the CLI is a :class:`NumberCommand` (the apps are
:class:`Typer`, whose commands default to it), whose parser reads a word that is a number
(``-0.1``, ``-2``, ``-1e-3``, ``-.5``) and no option of the command as an argument, as
argparse does. An option's value was never affected: click takes the word after the option
whatever it looks like.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import typer
from typer.core import TyperCommand
from typer.models import CommandFunctionType


def is_negative_number(word: str) -> bool:
    """Whether ``word`` is a number with a minus sign (``-0.1``, ``-3``, ``-1e-3``, ``-.5``)."""
    if not word.startswith("-") or word.startswith("--"):
        return False
    try:
        float(word)
    except ValueError:
        return False
    return True


class NumberCommand(TyperCommand):
    """A command whose parser reads a negative number that names no option as an argument."""

    def make_parser(self, ctx: Any) -> Any:
        # Click's parser (typer's copy of it, or click's own in older typers) has one door for
        # a word that starts with "-": _process_opts. The parser is click's internal class, so
        # it is wrapped, not subclassed (tests/test_cli_numbers.py checks every command).
        parser = super().make_parser(ctx)
        process = parser._process_opts

        def process_opts(arg: str, state: Any) -> None:
            if is_negative_number(arg) and arg not in parser._short_opt | parser._long_opt:
                state.largs.append(arg)
                return
            process(arg, state)

        parser._process_opts = process_opts  # type: ignore[method-assign]
        return parser


class Typer(typer.Typer):
    """``typer.Typer`` whose commands are :class:`NumberCommand` (every app of the CLI)."""

    def command(
        self, name: str | None = None, *, cls: type[TyperCommand] | None = None, **kwargs: Any
    ) -> Callable[[CommandFunctionType], CommandFunctionType]:
        return super().command(name, cls=cls or NumberCommand, **kwargs)
