"""Reaching a Rerun viewer (issue 33 item 1): no viewer is a one-line error within two seconds
saying how to save the recording instead, never a gRPC traceback after a silent wait; a viewer
that listens (a relay here) gets the run; one lost during the run costs the run nothing."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from hsagait import view
from hsagait.cli import common
from hsagait.cli.app import bare_view_flag
from hsagait.config import load_config

ROOT = Path(__file__).resolve().parents[1]
NO_VIEWER = "error: no Rerun viewer reached ("
SAVE = "save the recording instead with --view FILE.rrd"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture
def pose_log(tmp_path: Path) -> Path:
    log = tmp_path / "poses.csv"
    log.write_text("t,x,y,theta\n0.0,0.40,0.00,0.0\n0.1,0.41,0.00,0.1\n")
    return log


def hsagait(*args: str, cwd: Path, env: dict[str, str] | None = None) -> tuple[int, str, float]:
    """Run ``python -m hsagait ARGS``; its exit code, stderr and how long the view took to be
    refused or shown (from its 'view' line back to the process start is not measured: the
    interpreter's start-up on a loaded machine is not the view's)."""
    started = time.monotonic()
    done = subprocess.run(
        [sys.executable, "-m", "hsagait", *args],
        cwd=cwd,
        env=dict(env or os.environ, PYTHONPATH=str(ROOT), HSAGAIT_WIDTH="400"),
        capture_output=True,
        text=True,
        timeout=60,
    )
    return done.returncode, done.stderr, time.monotonic() - started


def test_no_viewer_at_an_address_is_one_line_naming_the_ways_to_save(
    tmp_path: Path, pose_log: Path
) -> None:
    url = f"rerun+http://127.0.0.1:{free_port()}/proxy"
    code, err, _ = hsagait("view", str(pose_log), "--view", url, cwd=tmp_path)
    assert code == 1, err
    assert err.startswith(NO_VIEWER) and err.count("\n") == 1, err
    assert SAVE in err and "rerun --serve-relay" in err and "Traceback" not in err, err


def test_no_display_refuses_to_spawn_at_once(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr(sys, "platform", "linux")
    started = time.monotonic()
    with pytest.raises(view.ViewError, match="no display to open one on") as raised:
        view.open_viewer(view.SPAWN, port=free_port())
    assert time.monotonic() - started < 1.0
    assert "FILE.rrd" in str(raised.value)


def test_a_viewer_that_cannot_open_its_window_is_refused_within_two_seconds(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A display that is not there (DISPLAY names no X server): the viewer listens, then
    dies; that is found, not connected to."""
    monkeypatch.setenv("DISPLAY", "127.0.0.1:77")  # no X server on TCP port 6077
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    started = time.monotonic()
    with pytest.raises(view.ViewError, match="no Rerun viewer reached"):
        view.open_viewer(view.SPAWN, port=free_port())
    assert time.monotonic() - started < view.REACH_TIMEOUT + 0.5


class Relay:
    """A Rerun relay listening on a free port (a viewer without a window)."""

    def __init__(self, proc: subprocess.Popen[bytes], port: int) -> None:
        self.proc = proc
        self.port = port
        self.url = f"rerun+http://127.0.0.1:{port}/proxy"


@pytest.fixture
def relay() -> Iterator[Relay]:
    """A running :class:`Relay`."""
    executable = view._viewer_executable()
    assert executable is not None, "rerun-sdk installs the rerun program"
    port = free_port()
    proc = subprocess.Popen(
        [executable, "--serve-relay", "--port", str(port)],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 30
        while not view.reachable("127.0.0.1", port, 0.1):
            assert proc.poll() is None and time.monotonic() < deadline, "the relay did not start"
            time.sleep(0.05)
        yield Relay(proc, port)
    finally:
        proc.kill()
        proc.wait()


def test_a_listening_viewer_gets_the_replay(tmp_path: Path, pose_log: Path, relay: Relay) -> None:
    code, err, _ = hsagait("view", str(pose_log), "--view", relay.url, cwd=tmp_path)
    assert code == 0, err
    assert f"records sent to {relay.url}" in err and "lost" not in err, err


def test_a_viewer_lost_during_the_run_costs_nothing(relay: Relay) -> None:
    shown = view.View(relay.url, load_config(None), application="hsagait test")
    shown.text("log/note", "before")
    relay.proc.kill()
    relay.proc.wait()
    for k in range(20):
        shown.text("log/note", f"after {k}")
    shown.close()  # no exception: the run's own ending goes on
    assert shown.lost is not None


def test_a_viewer_address_is_a_view_value_and_the_schemes_agree() -> None:
    url = "rerun+http://10.0.0.2:9876/proxy"
    assert bare_view_flag(["play", "--view", url, "g.yaml"]) == ["play", "--view", url, "g.yaml"]
    assert common.VIEW_URL_SCHEMES == view.URL_SCHEMES
    with pytest.raises(view.ViewError, match="not a viewer address"):
        view.check_target("rerun+http://host:notaport/proxy")
