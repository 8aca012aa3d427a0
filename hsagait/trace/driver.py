"""What the closed- and open-loop tracers share: playing library gaits on the rig, reading and
logging poses, the safety stops, and leaving the robot at neutral on every exit path.

Safety: a pose closer to a cage wall than ``workspace.margin``, or a tag still lost after
``tags.lost_tag_timeout`` seconds of retrying (the robot waits at neutral), stops the trace.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

from hsagait.errors import HsagaitError, TagNotVisible, TraceError
from hsagait.player import play_steps
from hsagait.rig import NEUTRAL, Pose, Rig
from hsagait.trace.library import GaitLibrary
from hsagait.trace.log import LogRow, PoseLog, Summary
from hsagait.trace.segments import Segment

Observer = Callable[[str], None]
TAG_RETRY_INTERVAL = 0.25  # s between pose attempts while a tag is lost


class TraceStopped(TraceError):
    """A trace ended early (wall, lost tag, error); the robot is at neutral and the log saved.

    ``result`` holds the partial log and summary.
    """

    def __init__(self, message: str, result: TraceResult) -> None:
        super().__init__(message)
        self.result = result


class TraceInterrupted(KeyboardInterrupt):
    """Ctrl-C (or SIGTERM) during a trace: the robot is at neutral and the partial log saved.

    A KeyboardInterrupt, so callers that only know Ctrl-C still see one; ``result`` holds the
    partial log and summary.
    """

    def __init__(self, result: TraceResult) -> None:
        super().__init__("trace interrupted")
        self.result = result


class _Stop(Exception):
    """Internal: a safety stop with its one-line reason (and the pose that caused it)."""

    def __init__(self, reason: str, pose: Pose | None = None) -> None:
        super().__init__(reason)
        self.pose = pose


@dataclass(frozen=True)
class TraceResult:
    """A finished (or stopped) trace: segments, the pose log, its summary, where it was saved."""

    segments: list[Segment]
    log: PoseLog
    summary: Summary
    log_path: Path | None
    log_backup: Path | None = None  # where the previous file at log_path was kept


class GaitPlayer(Protocol):
    """What the scheduler drives: the rig's :class:`Driver`, or the open-loop planner's model."""

    library: GaitLibrary
    segments: list[Segment]

    def say(self, text: str) -> None: ...

    def play(self, gait_name: str, cycles: int, event: str, segment: int) -> Pose: ...


class Driver:
    """Plays library gaits on a rig and logs each pose reading; checks the safety limits."""

    def __init__(
        self,
        rig: Rig,
        library: GaitLibrary,
        log: PoseLog,
        *,
        observer: Observer | None = None,
    ) -> None:
        self.rig = rig
        self.library = library
        self.log = log
        self.observer = observer
        self.workspace = rig.config.workspace
        self.lost_tag_timeout = rig.config.tags.lost_tag_timeout
        self.cycles_played = 0
        self.segments: list[Segment] = []
        self.log_backup: Path | None = None

    def say(self, text: str) -> None:
        if self.observer is not None:
            self.observer(text)

    def neutral(self) -> None:
        self.rig.robot.apply(NEUTRAL)

    def read_pose(self) -> Pose:
        """A fresh pose; while the tag is lost, wait at neutral and retry until the timeout."""
        clock = self.rig.clock
        deadline: float | None = None
        while True:
            try:
                pose = self.rig.poses.pose()
                break
            except TagNotVisible as exc:
                now = clock.now()
                if deadline is None:
                    self.neutral()
                    deadline = now + self.lost_tag_timeout
                    self.say(f"tag lost ({exc}); waiting up to {self.lost_tag_timeout:g} s")
                if now >= deadline:
                    raise _Stop(
                        f"robot tag lost for more than {self.lost_tag_timeout:g} s "
                        f"(tags.lost_tag_timeout): {exc}"
                    ) from None
                clock.sleep_until(min(deadline, now + TAG_RETRY_INTERVAL))
        self.check_wall(pose)
        return pose

    def check_wall(self, pose: Pose) -> None:
        distance = self.workspace.distance_to_wall(pose.x, pose.y)
        if distance < self.workspace.margin:
            raise _Stop(
                f"robot at ({pose.x:.3f}, {pose.y:.3f}) came within {max(distance, 0):.3f} m "
                f"of the cage wall (workspace.margin {self.workspace.margin:g} m)",
                pose,
            )

    def truth(self) -> Pose | None:
        source = self.rig.truth
        if source is None or source is self.rig.poses:
            return None
        try:
            return source.pose()
        except HsagaitError:
            return None

    def record(
        self, pose: Pose, event: str, segment: int, *, gait: str = "", cycles: int = 0
    ) -> LogRow:
        seg = self.segments[segment] if 0 <= segment < len(self.segments) else None
        return self.log.add(
            pose,
            event,
            phase=seg.phase if seg else "path",
            segment=segment,
            kind=seg.kind if seg else "",
            gait=gait,
            cycles=cycles,
            truth=self.truth(),
        )

    def play(self, gait_name: str, cycles: int, event: str, segment: int) -> Pose:
        """Play ``cycles`` cycles of a library gait, then read and log the pose."""
        gait = self.library[gait_name]
        play_steps(self.rig, gait.steps, cycles, self.library.delay(gait_name))
        self.cycles_played += cycles
        return self._read_after(gait_name, cycles, event, segment)

    def _read_after(self, gait_name: str, cycles: int, event: str, segment: int) -> Pose:
        try:
            pose = self.read_pose()
        except _Stop as stop:
            if stop.pose is not None:  # the wall case: log the pose that stopped the trace
                self.record(stop.pose, event, segment, gait=gait_name, cycles=cycles)
            raise
        self.record(pose, event, segment, gait=gait_name, cycles=cycles)
        return pose

    @contextmanager
    def session(self, log_path: Path | None) -> Iterator[None]:
        """Run a trace: neutral and the log saved on every exit; a stop after the robot has
        moved becomes :class:`TraceStopped`; an error before it moved passes through."""
        reason: str | None = None
        early: HsagaitError | None = None
        interrupted = False
        try:
            yield
        except KeyboardInterrupt:
            interrupted = True
            reason = "interrupted"
        except _Stop as stop:
            reason = str(stop)
            if self.cycles_played == 0:
                early = TraceError(f"trace not started: {reason}; robot left at neutral")
        except HsagaitError as exc:
            reason = str(exc)
            if self.cycles_played == 0:
                early = exc
        finally:
            self.neutral()
            if reason is not None:
                self.log.stopped = reason
            if log_path is not None and (self.log.rows or reason is None):
                self.log_backup = self.log.save(log_path)
        if interrupted:
            raise TraceInterrupted(self.result(log_path if self.log.rows else None)) from None
        if early is not None:
            raise early
        if reason is not None:
            saved = f"; pose log saved to {log_path}" if log_path is not None else ""
            raise TraceStopped(
                f"trace stopped: {reason}; robot stopped at neutral{saved}",
                self.result(log_path),
            )

    def result(self, log_path: Path | None) -> TraceResult:
        return TraceResult(
            list(self.segments), self.log, self.log.summary(), log_path, self.log_backup
        )


def chunk(remaining: float, rate: float | None, most: int) -> int:
    """Cycles to play next: about ``remaining / rate``, at least 1 and at most ``most``."""
    if rate is None or rate <= 0:
        return 1
    return max(1, min(most, math.floor(remaining / rate + 0.5)))
