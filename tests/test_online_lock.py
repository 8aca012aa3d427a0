"""Two commands writing one gait file's online estimate at once (issue 33.7): each waits its
turn under the file's lock and continues the other's estimate, so no run is dropped; and two
commands that copy the same shipped gait at once both use the one copy."""

from __future__ import annotations

import multiprocessing
import threading
from pathlib import Path
from typing import Any

import pytest

from hsagait.adapt import Sample, now, update_online
from hsagait.config import RobotConfig, load_config
from hsagait.errors import GaitError
from hsagait.fileio import OutputLock
from hsagait.gait import load_gait
from hsagait.library import locate, take
from tests.trace.fakerig import write_library

WRITES = 25  # per writer


def test_two_writers_at_once_lose_no_run(tmp_path: Path, config: RobotConfig) -> None:
    """Two threads (separate lock descriptors, as two processes have) fold 2 x 25 runs of 3
    cycles into one file at once: every one is stored, the estimate has all 150 cycles."""
    write_library(tmp_path)
    path = tmp_path / "forward.yaml"
    gait = load_gait(path, config)
    start = threading.Barrier(2)
    problems: list[str] = []

    def writer() -> None:
        start.wait()
        for _ in range(WRITES):
            saved = update_online(path, gait, [Sample((0.002, 0.0, 0.0), 3, False, now())], config)
            if saved.problem is not None:
                problems.append(str(saved.problem))

    threads = [threading.Thread(target=writer) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert problems == []
    online = load_gait(path, config).online
    assert online is not None and online.steady is not None
    assert online.steady.cycles == 2 * WRITES * 3


def _write_runs(path: str, runs: int, go: Any) -> None:
    """One process's share of :func:`test_two_processes_at_once_lose_no_run`."""
    config = load_config(search_cwd=False)
    gait = load_gait(Path(path), config)
    go.wait()
    for _ in range(runs):
        sample = Sample((0.002, 0.0, 0.0), 3, False, now())
        saved = update_online(Path(path), gait, [sample], config)
        if saved.problem is not None:
            raise SystemExit(f"lost a run: {saved.problem}")


def test_two_processes_at_once_lose_no_run(tmp_path: Path, config: RobotConfig) -> None:
    """As two `hsagait play`s ending together: two processes, 15 writes each, all kept."""
    write_library(tmp_path)
    path = tmp_path / "forward.yaml"
    context = multiprocessing.get_context("fork")
    go = context.Barrier(2)
    workers = [context.Process(target=_write_runs, args=(str(path), 15, go)) for _ in range(2)]
    for w in workers:
        w.start()
    for w in workers:
        w.join(60)
    assert [w.exitcode for w in workers] == [0, 0]
    online = load_gait(path, config).online
    assert online is not None and online.steady is not None
    assert online.steady.cycles == 2 * 15 * 3


def test_a_writer_held_up_too_long_says_by_whom(
    tmp_path: Path, config: RobotConfig, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A lock held longer than the wait (a search re-learning the file): the run's samples
    are not written over it, and the problem names the holder."""
    import hsagait.adapt

    monkeypatch.setattr(hsagait.adapt, "WRITE_WAIT", 0.1)
    write_library(tmp_path)
    path = tmp_path / "forward.yaml"
    gait = load_gait(path, config)
    with OutputLock.acquire(path, str(path), GaitError):
        saved = update_online(path, gait, [Sample((0.002, 0.0, 0.0), 3, False, now())], config)
    assert saved.problem is not None
    assert "is being written by process" in str(saved.problem) and "waited 0.1 s" in str(
        saved.problem
    )


def test_a_copy_made_meanwhile_by_another_command_is_used(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, config: RobotConfig
) -> None:
    """Two plays of `forward` in a fresh folder: both located the shipped gait; the one that
    copies second finds the other's copy and plays into it (it was refused: exit 1)."""
    monkeypatch.chdir(tmp_path)
    first = locate(Path("forward"), config)
    second = locate(Path("forward"), config)
    assert first.shipped and second.shipped
    path, _ = take(first, config, write=True)
    again, lines = take(second, config, write=True)
    assert again == path == Path("gaits/forward.yaml")
    assert lines == ["gaits/forward.yaml: copied from the shipped library by another command "
                     "meanwhile"]  # fmt: skip
