"""`hsagait maintain` in a folder that holds a file it cannot read as a gait (issue 33.12): the
file is named with its line, in one line, and the rest of the folder is maintained."""

from __future__ import annotations

from pathlib import Path

import pytest

from hsagait.config import RobotConfig
from hsagait.fileio import yaml_line
from hsagait.gait import load_gait
from tests.cli import run
from tests.test_cli_adapt import _drifted_library
from tests.trace.fakerig import CLEAN, fake_command_rigs

BROKEN = "todo:\n  - retune forward\n  - [broken\n"  # a YAML syntax error on line 4
NOTES = "# what to do next\ntodo: retune forward\n"  # good YAML, no gait: 'todo' on line 2


@pytest.fixture
def fake(monkeypatch: pytest.MonkeyPatch, tmp_path: Path):  # type: ignore[no-untyped-def]
    return fake_command_rigs(monkeypatch, tmp_path, dict(CLEAN, forward=(0.0014, 0.0, 0.0)))


def _warnings(stderr: str) -> list[str]:
    return [ln for ln in stderr.splitlines() if ln.startswith("warning: skipped")]


def test_maintain_names_a_broken_file_with_its_line_and_maintains_the_rest(
    fake, tmp_path: Path, config: RobotConfig
) -> None:
    folder = tmp_path / "gaits"
    _drifted_library(folder, config)
    (folder / "notes.yaml").write_text(BROKEN)
    (folder / "todo.yaml").write_text(NOTES)
    check = run("maintain", "gaits", "--check")
    assert check.exit_code == 0, check.output
    warned = _warnings(check.stderr)
    assert len(warned) == 2, check.stderr
    assert "gaits/notes.yaml: line 4" in warned[0]
    assert "gaits/todo.yaml: line 2: field 'todo'" in warned[1]
    result = run(
        "maintain", "gaits", "--budget", "4", "--cycles", "1",
        "--measure-cycles", "2", "--measure-repeats", "2", "--logs-dir", "logs",
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    assert "Traceback" not in result.output and len(_warnings(result.stderr)) == 2
    assert "forward: re-learned" in result.stdout
    assert load_gait(folder / "forward.yaml", config).velocity.repeats == 2  # type: ignore[union-attr]
    assert (folder / "notes.yaml").read_text() == BROKEN  # left as it was


def test_yaml_line_finds_keys_and_items(tmp_path: Path) -> None:
    path = tmp_path / "g.yaml"
    path.write_text("format: 1\nvelocity:\n  mean: [1, 2, 3]\nsteps:\n  - [0.5]\n  - [0.4]\n")
    assert yaml_line(path, "format") == 1
    assert yaml_line(path, "velocity.mean") == 3
    assert yaml_line(path, "steps[1]") == 6
    assert yaml_line(path, "missing") is None
    assert yaml_line(path, "steps[9]") is None
    assert yaml_line(tmp_path / "none.yaml", "format") is None
