"""Ctrl-C and SIGTERM end every command the same way (issue 33 item 6): real `python -m
hsagait` processes on the simulator get SIGINT or SIGTERM once they are under way, and exit
130 or 143 after their clean-up with one line and no traceback; a second signal does not cut
the clean-up short; the virtual robot's servo board dies with it, even on `kill -9`."""

from __future__ import annotations

import os
import queue
import re
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from hsagait.cli import app as app_module
from hsagait.cli import common

ROOT = Path(__file__).resolve().parents[1]


class Command:
    """A running ``python -m hsagait ARGS`` whose stdout and stderr lines are collected."""

    def __init__(self, *args: str, cwd: Path, stdin: int | None = subprocess.DEVNULL) -> None:
        env = dict(os.environ, PYTHONPATH=str(ROOT), HSAGAIT_WIDTH="200")
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "hsagait", *args],
            cwd=cwd,
            env=env,
            stdin=stdin,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        self.lines: queue.Queue[str] = queue.Queue()
        self.out: list[str] = []
        self.err: list[str] = []
        for stream, kept in ((self.proc.stdout, self.out), (self.proc.stderr, self.err)):
            threading.Thread(target=self._read, args=(stream, kept), daemon=True).start()

    def _read(self, stream: object, kept: list[str]) -> None:
        for line in stream:  # type: ignore[attr-defined]
            kept.append(line)
            self.lines.put(line)

    def wait_for(self, pattern: str, timeout: float = 60.0) -> None:
        """Until a line (either stream) matches ``pattern``: the command is under way."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                line = self.lines.get(timeout=0.1)
            except queue.Empty:
                assert self.proc.poll() is None, f"exited {self.proc.returncode}: {self.text}"
                continue
            if re.search(pattern, line):
                return
        raise AssertionError(f"no line matching {pattern!r}: {self.text}")

    def stop(self, sig: int, timeout: float = 30.0) -> tuple[int, str]:
        self.proc.send_signal(sig)
        return self.finish(timeout)

    def finish(self, timeout: float = 30.0) -> tuple[int, str]:
        try:
            code = self.proc.wait(timeout=timeout)
        finally:
            if self.proc.poll() is None:
                self.proc.kill()
        time.sleep(0.1)  # the readers take the last lines
        return code, "".join(self.err)

    @property
    def text(self) -> str:
        return "".join(self.out) + "".join(self.err)


@pytest.fixture
def folder(tmp_path: Path, repo_gaits: Path) -> Path:
    """An empty folder with a config that paces the simulator to wall time (a run that lasts)."""
    (tmp_path / "hsagait.yaml").write_text("sim: {pose: truth, realtime: true}\n")
    return tmp_path


@pytest.fixture
def running() -> Iterator[list[Command]]:
    commands: list[Command] = []
    yield commands
    for command in commands:
        if command.proc.poll() is None:
            command.proc.kill()
            command.proc.wait()


# Each command, the line it prints once it is under way, and the last line it prints when
# stopped (its clean-up done).
COMMANDS = {
    "play": (
        ("play", "{gaits}/forward.yaml", "--cycles", "200", "--ignore-online"),
        r"^playing forward",
        "stopped, robot left safe",
    ),
    "track": (
        ("track", "--source", "sim"),
        r"^frame \d+",
        "tracking stopped, camera closed",
    ),
    "trace": (
        ("trace", "letter", "N", "--ignore-online", "--gaits", "{gaits}"),
        r"^tracing N",
        "stopped, robot left safe",
    ),
}


@pytest.mark.parametrize("name", sorted(COMMANDS))
@pytest.mark.parametrize(
    ("sig", "code", "word"),
    [(signal.SIGINT, 130, "interrupted"), (signal.SIGTERM, 143, "interrupted by SIGTERM")],
)
def test_a_stop_signal_exits_130_or_143_after_the_clean_up(
    name: str,
    sig: int,
    code: int,
    word: str,
    folder: Path,
    repo_gaits: Path,
    running: list[Command],
) -> None:
    args, ready, last = COMMANDS[name]
    command = Command(*(a.format(gaits=repo_gaits) for a in args), cwd=folder)
    running.append(command)
    command.wait_for(ready)
    time.sleep(0.3)
    returned, err = command.stop(sig)
    assert returned == code, command.text
    assert "Traceback" not in command.text and "FATAL" not in command.text, command.text
    lines = err.strip().splitlines()
    assert lines[-1].startswith(f"{word}: "), err
    assert lines[-1].endswith(last), err
    assert sum(ln.startswith("interrupted") for ln in lines) == 1, err  # one line says it


def test_a_second_signal_during_the_clean_up_does_not_cut_it_short() -> None:
    """The handler raises once; a second signal while the command cleans up is noted only."""
    common.reset_interrupt()
    try:
        with pytest.raises(KeyboardInterrupt):
            app_module._terminate(signal.SIGTERM, None)
        app_module._terminate(signal.SIGINT, None)  # returns: the clean-up goes on
        assert common.interrupted() == ("interrupted by SIGTERM", 143)  # the first decides
    finally:
        common.reset_interrupt()


def test_ctrl_c_twice_still_parks_and_exits_130(
    folder: Path, repo_gaits: Path, running: list[Command]
) -> None:
    command = Command("play", f"{repo_gaits}/forward.yaml", "--cycles", "200", cwd=folder)
    running.append(command)
    command.wait_for(r"^playing forward")
    command.proc.send_signal(signal.SIGINT)
    time.sleep(0.02)
    returned, err = command.stop(signal.SIGINT)
    assert returned == 130, command.text
    assert "Traceback" not in command.text, command.text
    assert err.strip().splitlines()[-1] == "interrupted: stopped, robot left safe", err


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().split()[2] != "Z"
    except FileNotFoundError:
        return False


def _children(pid: int) -> list[int]:
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except (FileNotFoundError, ProcessLookupError, IndexError):
                continue
            if int(fields[1]) == pid:
                found.append(int(entry.name))
    return found


def _gone(pid: int, timeout: float = 3.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if not _alive(pid):
            return True
        time.sleep(0.05)
    return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="prctl is Linux's")
def test_kill_9_of_virtual_takes_its_servo_board_with_it(
    tmp_path: Path, running: list[Command]
) -> None:
    command = Command(
        "virtual", "--quiet", "--camera-port", "0", "--link", str(tmp_path / "tty"), cwd=tmp_path
    )
    running.append(command)
    command.wait_for(r"^Ctrl-C stops")
    board = [p for p in _children(command.proc.pid) if _alive(p)]
    assert board, "the servo board process was not found"
    command.proc.kill()
    command.proc.wait()
    assert all(_gone(p) for p in board), "hsagait-virtual-servo outlived `kill -9` of virtual"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="prctl is Linux's")
def test_a_tied_child_outlives_the_thread_that_started_it() -> None:
    """The kernel ties a child to the forking thread: one started from a short-lived thread
    (an unplug fault's re-plug) must live on after that thread ends."""
    from hsagait.hardware.virtual import spawn_tied

    started: list[subprocess.Popen[bytes]] = []
    thread = threading.Thread(target=lambda: started.append(spawn_tied(["sleep", "30"])))
    thread.start()
    thread.join()
    try:
        time.sleep(0.3)
        assert started[0].poll() is None, "the child died with the thread that started it"
    finally:
        started[0].kill()
        started[0].wait()


LEFT_OPEN = """
import dataclasses, sys, threading, time
import cv2, numpy as np
from hsagait.config import load_config
from hsagait.tracking.frames import CameraSource
from hsagait.virtual.stream import FrameSlot, MjpegServer

slot = FrameSlot()
server = MjpegServer(slot, 0)
jpeg = cv2.imencode(".jpg", np.zeros((72, 128, 3), np.uint8))[1].tobytes()

def publish():
    while True:
        slot.publish(jpeg)
        time.sleep(1 / 30)

threading.Thread(target=publish, daemon=True).start()
camera = dataclasses.replace(
    load_config(None).camera, width=128, height=72, fps=30.0, max_frame_age=1.0
)
source = CameraSource(camera, device=server.url)
source.read()
sys.exit(0)  # not closed: its grab thread is in OpenCV's read as the interpreter exits
"""


def test_a_camera_left_open_at_exit_does_not_abort_the_process() -> None:
    """The cause of track's "FATAL: exception not rethrown" (exit 134): a camera grab thread
    still in OpenCV's read when the interpreter exits (a second signal cut close() short).
    A daemon thread there is ended by a forced unwind that OpenCV's catch-all swallows; the
    grab thread now ends with the main thread and releases the camera itself."""
    done = subprocess.run(
        [sys.executable, "-c", LEFT_OPEN],
        env=dict(os.environ, PYTHONPATH=str(ROOT)),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 0, done.stderr
    assert "FATAL" not in done.stderr, done.stderr
