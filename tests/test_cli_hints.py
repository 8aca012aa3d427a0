"""Every command a message suggests is a real command with real flags: the hint command lines
are gathered from the source (``command_line(...)`` calls and backticked ```hsagait ...```
spans of every string) and each is run through the CLI's parser; a setting a message names
as ``{field}`` is shown as a flag of the command that ran, or with the command that has it."""

from __future__ import annotations

import ast
import re
import shlex
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import typer.main

from hsagait.cli import common
from hsagait.cli.app import app
from hsagait.cli.search_view import Invocation
from hsagait.errors import SearchError, TraceError, command_line
from tests.cli import one_line_error, run
from tests.test_cli_flags import _named_fields

LIBRARY = Path(__file__).resolve().parents[1] / "hsagait"
VALUE = "VALUE"  # what a hint's computed word (a path, a name) stands for when parsed
HOLE = "\x00"  # a computed part of an f-string


def _text(node: ast.expr) -> str | None:
    """A string literal's text, an f-string's with each computed part as HOLE; else None."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return node.value
    if isinstance(node, ast.JoinedStr):
        return "".join(
            v.value if isinstance(v, ast.Constant) else HOLE for v in node.values
        )  # FormattedValue parts
    return None


def _docstrings(tree: ast.AST) -> set[int]:
    """ids of the docstring nodes (they describe, they suggest nothing to run)."""
    out: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and _text(body[0].value) is not None:
                out.add(id(body[0].value))
    return out


def _hints() -> Iterator[tuple[str, str]]:
    """(where, command line) for every command a message of the package can suggest."""
    for path in sorted(LIBRARY.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        docs = _docstrings(tree)
        where = str(path.relative_to(LIBRARY.parent))
        for node in ast.walk(tree):
            if isinstance(node, ast.Call) and getattr(node.func, "id", "") == "command_line":
                words = [
                    a.value if isinstance(a, ast.Constant) else VALUE
                    for a in node.args  # a computed word: one value (command_line quotes it)
                ]
                yield f"{where}:{node.lineno}", shlex.join(["hsagait", *map(str, words)])
                continue
            text = None if id(node) in docs else _text(node)  # type: ignore[arg-type]
            if text is None:
                continue
            parts = text.split("`")
            for span in parts[1::2]:  # the backticked spans
                if span.startswith("hsagait ") or span == "hsagait":
                    yield f"{where}:{node.lineno}", span  # type: ignore[attr-defined]


HINTS = sorted(set(_hints()))


def _flags(command: Any) -> set[str]:
    return {o for p in command.params for o in (*p.opts, *getattr(p, "secondary_opts", ()))}


def parse_command_line(line: str) -> typer.Context:
    """The context the CLI makes of ``line`` (``hsagait ...``); AssertionError naming what is
    not a command, not a flag of its command, or an argument too many."""
    assert HOLE not in line, (
        f"{line!r}: a computed word in a backticked command: build it with command_line "
        "(it quotes paths)"
    )
    assert "{" not in line, f"{line!r}: a {{field}} in a command line: write the flag out"
    words = shlex.split(line)
    assert words[0] == "hsagait", line
    command: Any = typer.main.get_command(app)
    args, parent = words[1:], None
    while True:
        flags = _flags(command)
        for word in args:
            if hasattr(command, "commands") and word in command.commands:
                break  # the options before a subcommand are the group's
            if word.startswith("-") and word != "-" and not _is_number(word):
                assert word.partition("=")[0] in flags, (
                    f"{line}: {word} is not a flag of {command.name}"
                )
        ctx = command.make_context(
            command.name or "hsagait", list(args), parent=parent, resilient_parsing=True
        )
        if not hasattr(command, "commands"):
            assert not ctx.args, f"{line}: extra arguments {ctx.args} for {command.name}"
            return ctx
        rest = [*ctx._protected_args, *ctx.args]
        if not rest:
            return ctx  # the group alone (`hsagait calibrate`)
        assert rest[0] in command.commands, (
            f"{line}: {rest[0]!r} is not a command of {command.name}"
        )
        _, sub, args = command.resolve_command(ctx, rest)
        assert sub is not None
        command, parent = sub, ctx


def _is_number(word: str) -> bool:
    try:
        float(word)
    except ValueError:
        return False
    return True


def test_the_hints_are_found() -> None:
    lines = [line for _, line in HINTS]
    assert len(HINTS) >= 15
    assert any(line.startswith("hsagait maintain") for line in lines)
    assert any(line.startswith("hsagait search --reward") for line in lines)


@pytest.mark.parametrize(("where", "line"), HINTS, ids=[w for w, _ in HINTS])
def test_every_hint_parses(where: str, line: str) -> None:
    fields = re.findall(r"\{([a-z_]+)\}", line)  # shown as flags of the command it names
    shown = common.message(TraceError(f"`{line}`", fields=fields)).strip("`")
    parse_command_line(shown)


def test_the_parser_check_refuses_what_does_not_exist() -> None:
    for wrong in (
        "hsagait trace path p.csv --size 0.2",
        "hsagait refine g.yaml --resume log.jsonl",
        "hsagait calibrate cameras",
        "hsagait goto 0.4 0.1 0.2",
    ):
        with pytest.raises(AssertionError):
            parse_command_line(wrong)
    parse_command_line("hsagait --config lab.yaml trace letter N --size 0.2")
    parse_command_line("hsagait goto 0.4 0.1 --theta 1")


def test_the_resume_line_parses() -> None:
    line = Invocation(Path("my lab/é.yaml"), "sim", 3, False).resume_command(Path("l g.jsonl"))
    ctx = parse_command_line(line)
    assert ctx.params["resume"] == Path("l g.jsonl")


def test_a_suggested_path_is_quoted_for_the_shell() -> None:
    hint = command_line("maintain", Path("my gaits/été"))
    assert hint == "`hsagait maintain 'my gaits/été'`"
    assert shlex.split(hint.strip("`")) == ["hsagait", "maintain", "my gaits/été"]


def _leaves() -> Iterator[tuple[typer.Context, Any]]:
    """A context for every command that runs, as the CLI makes it (under its groups)."""

    def walk(command: Any, ctx: typer.Context | None) -> Iterator[tuple[typer.Context, Any]]:
        here = typer.Context(command, info_name=command.name, parent=ctx)
        subs = getattr(command, "commands", {})
        if not subs:
            yield here, command
        for sub in subs.values():
            yield from walk(sub, here)

    yield from walk(typer.main.get_command(app), None)


def test_a_field_is_a_flag_of_the_running_command_or_named_with_its_own() -> None:
    """In every command, every field a library message names shows as that command's flag,
    or as ```hsagait OTHER --flag``` where OTHER takes it, never as a flag the command lacks."""
    faults = []
    for ctx, command in _leaves():
        flags = _flags(command) | {
            f for c in ctx.command_path.split()[:1] for f in ("--config", "-c", "--verbose", "-v")
        }
        for field in _named_fields():
            shown = common.message(TraceError(f"{{{field}}}", fields=(field,)), ctx)
            if shown in flags:
                continue
            if shown.startswith("`hsagait ") and shown.endswith("`"):
                parse_command_line(shown.strip("`"))
                continue
            faults.append((ctx.command_path, field, shown))
    assert faults == []


def test_refine_points_at_search_for_resuming(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """refine has no --resume: an existing log is resumed by `hsagait search --resume`."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "log.jsonl").write_text("")
    result = run("refine", "forward", "--log", "log.jsonl")
    line = one_line_error(result, r"already exists")
    assert "resume it with `hsagait search --resume`" in line
    assert (
        common.message(
            SearchError("resume it with {resume}", fields=("resume",)),
            typer.Context(
                typer.main.get_command(app).commands["refine"],  # type: ignore[attr-defined]
                parent=typer.Context(typer.main.get_command(app)),
            ),
        )
        == "resume it with `hsagait search --resume`"
    )


def test_a_path_too_big_names_no_size_option(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """trace path takes no --size: its message says to scale the points instead."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "big.csv").write_text("0,0\n2,0\n2,2\n")
    result = run("trace", "path", "big.csv", "--place", "center")
    assert result.exit_code == 1
    line = next(ln for ln in result.stderr.splitlines() if ln.startswith("error: "))
    assert "larger than the workspace" in line
    assert "--size" not in line and "scale the path's points down" in line
    letter = run("trace", "letter", "N", "--size", "0.2", "--place", "table")
    assert letter.exit_code == 1 and "hsagait trace letter" not in letter.output


def test_a_field_in_a_suggested_command_is_that_commands_flag() -> None:
    """play has no --port; the hint it prints names doctor's."""
    root = typer.main.get_command(app)
    play = typer.Context(root.commands["play"], parent=typer.Context(root))  # type: ignore[attr-defined]
    error = TraceError("pass {port} to `hsagait doctor {port} PORT`", fields=("port",))
    assert common.message(error, play).endswith("to `hsagait doctor --port PORT`")
    outside = common.message(error, play).split(" to ")[0]  # outside the line: qualified
    assert outside.startswith("pass `hsagait ") and outside.endswith(" --port`")
