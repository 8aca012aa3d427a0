"""Running the CLI in tests: Typer's runner on the root app, and the one-line error check."""

from __future__ import annotations

import re

from typer.testing import CliRunner, Result

from hsagait.cli.app import app

runner = CliRunner()


def run(*args: str, input: str | None = None) -> Result:
    return runner.invoke(app, list(args), input=input)


def one_line_error(result: Result, pattern: str, exit_code: int = 1) -> str:
    """Assert the run failed with one ``error:`` line on stderr matching ``pattern``."""
    assert result.exit_code == exit_code, result.output
    assert result.exception is None or isinstance(result.exception, SystemExit)
    lines = [ln for ln in result.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error: "), lines[0]
    assert re.search(pattern, lines[0]), lines[0]
    assert "Traceback" not in result.output
    return lines[0]
