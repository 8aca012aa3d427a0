"""Fixtures for the virtual HSABot: robots started in-process (the sanitized device build of the
session), each with its written config; helpers to wait for its reports and to stop a search
after some evaluations as Ctrl-C would."""

from __future__ import annotations

import contextlib
import json
import os
import re
import signal
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from hsagait.config import RobotConfig, merge
from hsagait.virtual import Event, Faults, VirtualRobot, Wiring
from hsagait.virtual.robot import write_client_config


@dataclass
class Running:
    robot: VirtualRobot
    config: Path  # the written client config
    events: list[Event]

    def wait_for(self, pattern: str, *, after: int = 0, timeout: float = 5.0) -> str:
        """The first event text (from event number ``after``) matching ``pattern``."""
        deadline = time.monotonic() + timeout
        while True:
            for event in self.events[after:]:
                if re.search(pattern, event.text):
                    return event.text
            if time.monotonic() > deadline:
                texts = "\n".join(e.text for e in self.events[after:])
                raise AssertionError(f"no event matching {pattern!r}; got:\n{texts}")
            time.sleep(0.02)


@pytest.fixture(autouse=True)
def _clean_cwd(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Run each command in an empty folder: no developer's ./hsagait.yaml leaks in."""
    monkeypatch.chdir(tmp_path)


@pytest.fixture(autouse=True)
def _ctrl_c_interrupts() -> Iterator[None]:
    """Ctrl-C (the SIGINT that :class:`CtrlC` sends) raises KeyboardInterrupt, as in a
    terminal, even when the suite was started as a background job (which ignores SIGINT)."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


# The suite runs two workers on two cores beside each virtual robot's renderer and stream, so a
# frame may reach the tracker later than on a lab's machine: allow older frames than the
# default 0.2 s (a test of the limit itself sets camera.max_frame_age again).
LOADED: dict[str, Any] = {"camera": {"max_frame_age": 0.5}}


@pytest.fixture
def start_robot(
    device_binary: Path, tmp_path: Path, config: RobotConfig
) -> Iterator[Callable[..., Running]]:
    """Start virtual robots; each is stopped at the end and its devices checked for sanitizer
    reports."""
    started: list[VirtualRobot] = []

    def start(
        *,
        faults: Faults | None = None,
        wiring: Wiring | None = None,
        user: dict[str, Any] | None = None,
        robot_config: RobotConfig | None = None,
    ) -> Running:
        n = len(started)
        events: list[Event] = []
        robot = VirtualRobot(
            robot_config or config,
            wiring=wiring,
            faults=faults,
            link=tmp_path / f"robot{n}" / "tty",
            camera_port=0,
            binary=device_binary,
            on_event=events.append,
        )
        started.append(robot)
        robot.start()
        path = tmp_path / f"virtual{n}.yaml"
        write_client_config(path, robot.client_config(merge(LOADED, user or {})))
        return Running(robot, path, events)

    yield start
    for robot in started:
        robot.stop()
        board = robot._servo_board
        for report in board.reports if board is not None else []:
            assert "runtime error" not in report and "Sanitizer" not in report, report
        assert robot.error is None, robot.error


def evaluations(log: Path) -> int:
    if not log.exists():
        return 0
    count = 0
    for line in log.read_text().splitlines():
        with contextlib.suppress(json.JSONDecodeError):  # a line being written
            count += json.loads(line).get("type") == "evaluation"
    return count


class CtrlC:
    """Sends Ctrl-C (SIGINT) to this process once ``log`` holds ``count`` evaluations, as a user
    would press it during a search (the command's own clean-up then runs)."""

    def __init__(self, log: Path, count: int, timeout: float = 30.0) -> None:
        self.log = log
        self.count = count
        self.fired = False
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, args=(timeout,), daemon=True)

    def _run(self, timeout: float) -> None:
        deadline = time.monotonic() + timeout
        while not self._stop.wait(0.05):
            if evaluations(self.log) >= self.count or time.monotonic() > deadline:
                self.fired = True
                os.kill(os.getpid(), signal.SIGINT)
                return

    def __enter__(self) -> CtrlC:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join()
