"""Messages that say what to do next (issue 33): calibrating the camera on the simulator points
to the virtual HSABot's board; a view that dropped records says why; a suggested command
with an unusual path is quoted, so that pasting it runs it."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

from hsagait.cli import common
from hsagait.config import RobotConfig
from hsagait.errors import TrackingError
from tests.cli import one_line_error, run
from tests.test_cli_adapt import _drifted_library
from tests.test_cli_hints import parse_command_line

ODD = "my gaits/été"  # a folder name with a space and non-ASCII letters


def _commands(text: str) -> list[str]:
    return re.findall(r"`(hsagait [^`]*)`", text)


def test_calibrating_the_simulated_camera_points_to_the_virtual_board(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    line = one_line_error(run("calibrate", "camera", "--source", "sim"), r"--source sim: ")
    assert "`hsagait virtual --board --write-config virtual.yaml`" in line
    for command in _commands(line):
        parse_command_line(command)

    from hsagait.cli import calibrate

    def no_camera(*args: object, **kwargs: object) -> None:
        raise TrackingError("no camera at index 0; cameras found: none")

    monkeypatch.setattr(calibrate, "open_source", no_camera)
    line = one_line_error(run("calibrate", "camera"), r"no camera at index 0")
    assert "virtual --board" in line  # the packaged robot is the simulator
    (tmp_path / "lab.yaml").write_text("robot: hsabot\n")
    line = one_line_error(run("--config", "lab.yaml", "calibrate", "camera"), r"no camera at")
    assert "virtual" not in line  # a lab's camera is a real one: no simulator advice


def test_dropped_view_records_are_explained(
    config: RobotConfig, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import hsagait.view

    class View:
        sent, dropped, lost = 120, 11, None

        def __init__(self, *args: object, **kwargs: object) -> None:
            pass

        def close(self) -> None:
            pass

    monkeypatch.setattr(hsagait.view, "View", View)
    with common.view_session("run.rrd", config, "play"):
        pass
    err = capsys.readouterr().err
    assert "view: 120 records sent to run.rrd, 11 dropped (the view fell behind" in err
    assert "rather than slow the robot" in " ".join(err.split())


def test_a_suggested_maintain_is_quoted_for_pasting(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, config: RobotConfig
) -> None:
    monkeypatch.chdir(tmp_path)
    _drifted_library(tmp_path / ODD, config)
    listed = run("gaits", ODD)
    played = run("play", f"{ODD}/forward.yaml", "--cycles", "1")
    assert listed.exit_code == 0, listed.output
    assert f"`hsagait maintain '{ODD}'`" in listed.stdout
    assert played.exit_code == 0, played.output
    drift = next(ln for ln in played.stderr.splitlines() if ln.startswith("warning: gait"))
    suggested = _commands(drift)
    assert suggested == [f"hsagait maintain '{ODD}'", f"hsagait measure '{ODD}/forward.yaml'"]
    for command in suggested:  # pasted into a shell: one word for the path, and it parses
        assert shlex.split(command)[2].startswith(ODD)
        parse_command_line(command)
