"""The CLI at 80 columns: tables wrap or fold their cells instead of cutting them with '…', and
help texts wrap at the terminal's width, not where the source's lines break (issue 33)."""

from __future__ import annotations

import io
import itertools
import re
import shutil
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest
import typer.main
from rich.console import Console
from typer.testing import CliRunner

from hsagait.cli import common
from hsagait.cli.app import app
from hsagait.cli.calibrate import calibration_table
from hsagait.cli.layout import paragraphs
from hsagait.cli.measure import _table as measure_table
from hsagait.cli.play import velocity_table
from hsagait.gait import Velocity
from tests.cli import run
from tests.conftest import SHIPPED

WIDTH = 80
LONG = "turn-right-robust3-from-the-lab-bench-copy"  # a gait file name longer than a column


def _render(table: Any) -> list[str]:
    console = Console(width=WIDTH, file=io.StringIO(), highlight=False)
    console.print(table)
    return console.file.getvalue().splitlines()  # type: ignore[attr-defined]


def _fits(lines: list[str]) -> None:
    assert lines, "nothing printed"
    assert max(len(ln) for ln in lines) <= WIDTH, "\n".join(lines)
    assert not any("…" in ln for ln in lines), "\n".join(lines)


def test_the_calibration_table_fits_80_columns() -> None:
    result = SimpleNamespace(
        views=20, corners=480, fx=1234.56, fy=1233.01, cx=960.5, cy=540.25,
        distortion=(-0.04512, 0.01234, -0.00012, 0.00034, -0.00345), rms=0.412,
    )  # fmt: skip
    lines = _render(calibration_table(result))
    _fits(lines)
    text = "\n".join(lines)
    for shown in ("1234.56", "960.50", "-0.04512", "-0.00345", "0.412", "reprojection px"):
        assert shown in text


def test_velocity_and_measure_tables_fold_long_gait_names() -> None:
    rows = [(LONG, (0.0271, -0.0158, -0.0344), 2.0), ("forward", None, 2.0)]
    extra = [("velocity", ["online (1234 cycles)", "-"]), ("drift", ["DRIFTED y 4.7 σ", "no"])]
    lines = _render(velocity_table(f"gaits in /a/long/folder/{LONG}", rows, 0.1, extra))
    _fits(lines)
    assert "+0.2710" in "\n".join(lines) and "-34.40" not in "\n".join(lines)
    v = Velocity((0.0271, -0.0158, -0.0344), (0.0012, 0.0021, 0.0033), cycles=10, repeats=5)
    lines = _render(measure_table([(LONG, v, 2.0)], 0.1, "measured"))
    _fits(lines)


def test_the_gaits_listing_fits_80_columns(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(common.console, "width", WIDTH)
    (tmp_path / "gaits").mkdir()
    shutil.copy(SHIPPED / "turn-right.yaml", tmp_path / "gaits" / f"{LONG}.yaml")
    result = run("gaits")
    assert result.exit_code == 0, result.output
    _fits(result.stdout.splitlines())
    folded = "".join(re.sub(r"[│┃ ]", "", ln) for ln in result.stdout.splitlines())
    assert LONG in folded  # the whole name, folded over lines


def _helps() -> list[tuple[str, str]]:
    out = []

    def walk(command: Any, path: str) -> None:
        if command.help:
            out.append((path, command.help))
        for name, sub in getattr(command, "commands", {}).items():
            walk(sub, f"{path} {name}")

    walk(typer.main.get_command(app), "hsagait")
    return out


def test_help_texts_are_paragraphs() -> None:
    """No command's help breaks a paragraph where its docstring's line did."""
    helps = _helps()
    assert len(helps) > 20
    broken = [path for path, text in helps if re.search(r"[^\n]\n[^\n]", text)]
    assert broken == []
    assert paragraphs("One line\n  two.\n\n  Next\n  para.") == "One line two.\n\nNext para."


@pytest.mark.parametrize("args", [["--help"], ["virtual", "--help"], ["servo", "set", "--help"]])
def test_help_wraps_at_the_terminal_width(args: list[str]) -> None:
    """At 80 columns a help line ends only where the next word would not fit."""
    result = CliRunner().invoke(app, args, env={"COLUMNS": str(WIDTH), "TERMINAL_WIDTH": "80"})
    assert result.exit_code == 0, result.output
    lines = result.output.splitlines()
    assert max(len(ln) for ln in lines) <= WIDTH
    early = []
    for line, following in itertools.pairwise(lines):
        inner, nxt = line.strip("│ \n"), following.strip("│ \n")
        if not inner or not nxt or line.startswith("╭") or following.startswith("╰"):
            continue
        if nxt.startswith("["):
            continue  # Typer's own [default: ...] line
        if "│" in line and not following.startswith("│ " + " " * 10):
            continue  # a new row of a panel, not the wrapped rest of this one
        room = len(line.rstrip("│").rstrip()) + 1 + len(nxt.split()[0])
        if room < WIDTH - 3:
            early.append(line)
    assert early == []
