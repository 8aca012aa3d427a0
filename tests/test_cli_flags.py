"""How library errors name the command-line flags: read off the commands' options, so every
field a library message names (``{field}``, hsagait.errors) is shown as a real flag."""

from __future__ import annotations

import ast
import dataclasses
from pathlib import Path
from types import SimpleNamespace

import typer.main

from hsagait.cli import common
from hsagait.cli.app import app
from hsagait.errors import TraceError
from hsagait.search.plan import RunSettings
from tests.cli import one_line_error, run
from tests.trace.fakerig import CLEAN, fake_command_rigs

LIBRARY = Path(__file__).resolve().parents[1] / "hsagait"
# The calls whose argument (by position) is the field their error names (``parse``: a
# Choice's, hsagait.errors).
FIELD_ARGUMENTS = {"check_whole": 0, "parse_servo": 1, "parse_channel_pair": 1, "parse": 1}


def _named_fields() -> set[str]:
    """Every field named literally in an error of the library: the strings of a ``fields=``
    tuple, the field argument of check_whole, the wiring parsers and Choice.parse, the run settings
    (hsagait.search.plan names each by its field)."""
    names = {f.name for f in dataclasses.fields(RunSettings)}
    for path in LIBRARY.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if not isinstance(node, ast.Call):
                continue
            values: list[ast.expr] = []
            for keyword in node.keywords:
                if keyword.arg == "fields" and isinstance(keyword.value, ast.Tuple):
                    values += keyword.value.elts
            callee = getattr(node.func, "id", getattr(node.func, "attr", ""))
            if callee in FIELD_ARGUMENTS and len(node.args) > FIELD_ARGUMENTS[callee]:
                values.append(node.args[FIELD_ARGUMENTS[callee]])
            names |= {v.value for v in values if isinstance(v, ast.Constant)}
    return names


def _options() -> list[tuple[str, object]]:
    """(command path, option) for every option of every command."""
    out = []

    def walk(command: object, path: str) -> None:
        for param in getattr(command, "params", []):
            if param.param_type_name == "option":
                out.append((path, param))
        for name, sub in getattr(command, "commands", {}).items():
            walk(sub, f"{path} {name}".strip())

    walk(typer.main.get_command(app), "")
    return out


def test_an_error_naming_the_controller_shows_its_flag(monkeypatch, tmp_path: Path) -> None:
    error = TraceError("{controller}: unknown controller 'x'", fields=("controller",))
    assert common.message(error) == "--controller: unknown controller 'x'"
    fake_command_rigs(monkeypatch, tmp_path, CLEAN)
    result = run("trace", "letter", "N", "--size", "0.2", "--controller", "predictiv")
    one_line_error(result, r"^error: --controller: unknown controller 'predictiv' \(did you")


def test_every_field_an_error_names_is_a_real_flag() -> None:
    fields = _named_fields()
    assert {"controller", "plan", "cycles", "settle_time", "store", "annotate", "swap"} <= fields
    flags = common.flag_names(common._commands(common._app_command()))
    real = {flag for _, option in _options() for flag in option.opts + option.secondary_opts}  # type: ignore[attr-defined]
    shown = {field: common.message(TraceError(f"{{{field}}}", fields=(field,))) for field in fields}
    assert {field: flag for field, flag in shown.items() if flag not in real} == {}
    assert all(shown[field] == flags[field] for field in fields)


def test_a_field_names_the_same_flag_in_every_command() -> None:
    """The message of a command shows the flag of the first command that has the field; that
    is the command's own flag because no two commands set one field by different flags."""
    fields = _named_fields()
    seen: dict[str, set[str]] = {}
    for _, option in _options():
        longs = [o for o in option.opts if o.startswith("--")]  # type: ignore[attr-defined]
        for key in {option.name, longs[0][2:].replace("-", "_")} & fields:  # type: ignore[attr-defined]
            seen.setdefault(key, set()).add(longs[0])
    assert {k: v for k, v in seen.items() if len(v) > 1} == {}


def test_the_running_command_decides_first() -> None:
    """flag_names reads the commands in order: the one that ran (message's ``ctx``) first."""
    board = SimpleNamespace(params=[SimpleNamespace(name="output", opts=["--out", "--output"])])
    other = SimpleNamespace(params=[SimpleNamespace(name="output", opts=["--output"])])
    assert common.flag_names([board, other])["output"] == "--out"
    assert common.flag_names([other, board])["output"] == "--output"
    ctx = typer.Context(typer.main.get_command(app))
    ctx.invoked_subcommand = "virtual"
    assert common.message(TraceError("{link}", fields=("link",)), ctx) == "--link"
