"""Negative numbers on the command line are values, never options (hsagait.cli.parsing):
``hsagait goto 0.45 -0.1`` once failed with "No such option: -0"."""

from __future__ import annotations

import types
import typing
from collections.abc import Iterator
from typing import Any

import pytest
import typer
import typer.main
from typer.testing import CliRunner

from hsagait.cli import parsing
from hsagait.cli.app import app
from tests.cli import one_line_error, run


def _leaves(command: Any, path: tuple[str, ...] = ()) -> Iterator[tuple[tuple[str, ...], Any]]:
    subs = getattr(command, "commands", None)
    if subs is None:
        yield path, command
        return
    for name, sub in subs.items():
        yield from _leaves(sub, (*path, name))


def _numbers(annotation: Any) -> list[type]:
    """The number type of each value a parameter of type ``annotation`` takes ([] if any
    value is not a number; a list: one value)."""
    args = [a for a in typing.get_args(annotation) if a is not type(None)]
    origin = typing.get_origin(annotation)
    if origin in (typing.Union, types.UnionType) and len(args) == 1:
        return _numbers(args[0])
    if origin is tuple:
        each = [_numbers(a) for a in args]
        return [t for n in each for t in n] if all(len(n) == 1 for n in each) else []
    if origin is list and len(args) == 1:
        return _numbers(args[0])
    return [annotation] if annotation in (int, float) else []


def _negative(number: type) -> str:
    return "-1" if number is int else "-0.25"


COMMANDS = list(_leaves(typer.main.get_command(app)))


def test_every_command_parses_negative_numbers() -> None:
    """Every command of the tree has the number-aware parser (a new app built from
    typer.Typer instead of parsing.Typer fails here)."""
    assert len(COMMANDS) > 20
    plain = [" ".join(p) for p, c in COMMANDS if not isinstance(c, parsing.NumberCommand)]
    assert plain == []


def _numeric_arguments() -> Iterator[tuple[str, Any, list[str], dict[str, Any]]]:
    """For each command with a numeric argument, or a numeric option of several values: a
    command line giving each of them negative numbers, and the values expected."""
    for path, command in COMMANDS:
        argv: list[str] = []
        expected: dict[str, Any] = {}
        for param in command.params:
            numbers = _numbers(param.type_descriptor.annotation)
            values = [_negative(t) for t in numbers]
            if param.param_type_name == "argument":
                if numbers:
                    expected[param.name] = values
                    argv += values
                else:
                    argv.append("x")
            elif len(numbers) > 1:
                expected[param.name] = values
                argv = [param.opts[0], *values, *argv]
        if expected:
            yield " ".join(path), command, argv, expected


CASES = list(_numeric_arguments())


def test_the_commands_taking_numbers_are_found() -> None:
    found = {name for name, *_ in CASES}
    assert {"goto", "servo set", "servo jog", "trace letter", "trace path"} <= found, found


@pytest.mark.parametrize(("name", "command", "argv", "expected"), CASES, ids=[c[0] for c in CASES])
def test_negative_numbers_reach_every_numeric_argument(
    name: str, command: Any, argv: list[str], expected: dict[str, Any]
) -> None:
    ctx = command.make_context(name, list(argv), resilient_parsing=True)
    for field, values in expected.items():
        got = ctx.params[field]
        got = list(got) if isinstance(got, (tuple, list)) else [got]
        assert got == [float(v) if "." in v else int(v) for v in values], (argv, ctx.params)


def test_goto_takes_a_negative_coordinate() -> None:
    """The issue's command line: the target reaches the workspace check (outside: refused
    naming it), not the option parser."""
    one_line_error(run("goto", "5", "-0.1"), r"target \(5\.000, -0\.100\) m is outside")
    one_line_error(run("goto", "5", "-0.1", "--theta", "-1.5"), r"-0\.100\) m is outside")


def test_servo_set_names_a_negative_channel_as_out_of_range() -> None:
    one_line_error(run("servo", "set", "-1", "0.5"), r"CHANNEL: value -1 is outside 0-15", 1)


def test_an_unknown_option_is_still_refused() -> None:
    one_line_error(run("goto", "0.45", "-x"), r"No such option: -x", 2)
    one_line_error(run("goto", "0.45", "--1"), r"No such option: --1", 2)


def test_goto_help_shows_an_example_with_a_negative_number() -> None:
    assert "hsagait goto 0.45 -0.1" in run("goto", "--help").stdout


def test_a_short_option_that_looks_like_a_number_stays_an_option() -> None:
    small = parsing.Typer()

    @small.command()
    def main(x: float, one: bool = typer.Option(False, "-1")) -> None:
        typer.echo(f"{x} {one}")

    result = CliRunner().invoke(small, ["-2.5", "-1"])
    assert result.exit_code == 0, result.output
    assert result.stdout.strip() == "-2.5 True"


@pytest.mark.parametrize(
    ("word", "number"),
    [("-0.1", True), ("-2", True), ("-1e-3", True), ("-.5", True), ("-x", False),
     ("--1", False), ("-", False), ("0.1", False), ("-1,5", False)],
)  # fmt: skip
def test_what_counts_as_a_negative_number(word: str, number: bool) -> None:
    assert parsing.is_negative_number(word) is number
