"""How the CLI lays text out at the terminal's width: help texts as paragraphs that the help
screen wraps itself, and tables that wrap or fold their cells instead of cutting them."""

from __future__ import annotations

import inspect

import typer
from rich.table import Table


def paragraphs(text: str) -> str:
    """``text`` (a docstring) with each paragraph on one line: the help screen wraps it at
    the terminal's width, where the source's line breaks would break it mid-sentence. A
    paragraph that begins with ``\\b`` keeps its lines (click's mark for a literal block)."""
    out = []
    for paragraph in inspect.cleandoc(text).split("\n\n"):
        if paragraph.startswith("\b"):
            out.append(paragraph)
        else:
            out.append(" ".join(line.strip() for line in paragraph.splitlines()))
    return "\n\n".join(out)


def unwrap_help(app: typer.Typer) -> None:
    """Give every command of ``app`` (and of its groups) its help as :func:`paragraphs`."""
    for command in app.registered_commands:
        text = command.help if command.help is not None else inspect.getdoc(command.callback)
        if text:
            command.help = paragraphs(text)
    for group in app.registered_groups:
        if group.typer_instance is not None:
            unwrap_help(group.typer_instance)


def folding(table: Table) -> Table:
    """``table`` with every column folding what does not fit (a long gait name, a number) onto
    the next line, so that a narrow terminal wraps the table instead of cutting its cells
    with '…'."""
    for column in table.columns:
        column.overflow = "fold"
        column.no_wrap = False
    return table
