"""The workspace guard: how search, measure and trace read poses and keep the robot in the cage.

- :meth:`WorkspaceGuard.pose` reads a fresh pose. While the robot's tag is lost the robot
  waits at neutral and the pose is retried every ``TAG_RETRY_INTERVAL`` s for
  ``tags.lost_tag_timeout`` s of rig time; then :class:`TagLost`.
- :meth:`WorkspaceGuard.check` raises :class:`NearWall` for a pose closer than
  ``workspace.margin`` to a cage wall.
- :meth:`WorkspaceGuard.recover` pauses: the robot goes to neutral, then the rig carries it
  back by itself (``rig.recenter``, the simulator) or ``prompt`` asks the user and returns
  when they are done (hardware); with neither, :class:`WorkspaceError`.
- :meth:`WorkspaceGuard.ready` returns a usable pose, recovering as often as needed (up to
  ``MAX_PAUSES`` times in a row).
- :meth:`WorkspaceGuard.walk` plays a run of many cycles with a pose reading after every
  cycle: a reading within the margin stops it at that cycle boundary (:class:`RunCut`,
  with the cycles played clear of the wall before it), so a long run never walks into the
  wall and no cycle near the wall is measured.

Each caller keeps its own decision about the run that was going on: the search repeats a cut
evaluation, measure repeats a cut run, play keeps the cycles before the cut and goes on from
the centre (or stops where nobody can carry the robot back), the tracer stops.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from hsagait.errors import RigError, TagNotVisible
from hsagait.evaluate import Measurement, measure_pose, measurement
from hsagait.gait import Gait
from hsagait.interfaces import NEUTRAL, Pose
from hsagait.player import check_run, play_steps
from hsagait.rig import Rig

TAG_RETRY_INTERVAL = 0.25  # s between pose attempts while the tag is lost
MAX_PAUSES = 5  # pauses in a row (without a usable pose) before giving up
MIN_CHECK_SPEED = 0.01  # m per cycle a run is taken to move at least (the HSABot's gaits: <= 5)

WALL = "robot near the cage wall"
TAG_NOT_VISIBLE = "robot tag not visible"


class WorkspaceError(RigError):
    """The robot cannot be brought back into the workspace (by the rig or by anyone)."""


class TagLost(TagNotVisible):
    """The robot's tag stayed out of view for longer than ``tags.lost_tag_timeout``."""


class NearWall(RigError):
    """A pose within ``workspace.margin`` of a cage wall; ``pause`` says where."""

    def __init__(self, message: str, pause: WorkspacePause) -> None:
        super().__init__(message)
        self.pause = pause


class RunCut(NearWall):
    """A run stopped by :meth:`WorkspaceGuard.walk` at the wall: ``played`` cycles were
    played, ``kept`` measures those of them before the last reading clear of the wall (None:
    none was), and ``pause`` says where the robot is."""

    def __init__(
        self, message: str, pause: WorkspacePause, kept: Measurement | None, played: int
    ) -> None:
        super().__init__(message, pause)
        self.kept = kept
        self.played = played


class _AtWall(Exception):
    """Internal: a reading between two cycles found the robot within the margin."""

    def __init__(self, cycles: int, pose: Pose) -> None:
        super().__init__(cycles)
        self.cycles = cycles
        self.pose = pose


@dataclass(frozen=True)
class WorkspacePause:
    """Why a run paused: the robot near a wall or its tag not visible; the run cut, if any."""

    reason: str
    pose: Pose | None
    distance: float | None
    margin: float
    cut: Measurement | None = None

    def where(self) -> str:
        """' at (x, y) m' or ''."""
        return "" if self.pose is None else f" at ({self.pose.x:+.3f}, {self.pose.y:+.3f}) m"


Prompt = Callable[[WorkspacePause], None]  # returns when the user has moved the robot back
PauseObserver = Callable[[WorkspacePause, str], None]  # (pause, action 'recenter' | 'user')


class WorkspaceGuard:
    """Pose reading with the lost-tag wait, the margin check and recovery for one rig."""

    def __init__(
        self,
        rig: Rig,
        *,
        settle_time: float = 0.0,
        prompt: Prompt | None = None,
        on_wait: Callable[[str], None] | None = None,
        on_pause: PauseObserver | None = None,
    ) -> None:
        self.rig = rig
        self.workspace = rig.config.workspace
        self.lost_tag_timeout = rig.config.tags.lost_tag_timeout
        self.settle_time = settle_time
        self.prompt = prompt
        self.on_wait = on_wait
        self.on_pause = on_pause
        self.pauses = 0

    def distance(self, pose: Pose) -> float:
        return self.workspace.distance_to_wall(pose.x, pose.y)

    def near_wall(self, pose: Pose) -> bool:
        return self.distance(pose) < self.workspace.margin

    def pose(self) -> Pose:
        """A fresh pose; while the tag is lost, wait at neutral and retry until the timeout."""
        clock = self.rig.clock
        deadline: float | None = None
        while True:
            try:
                return measure_pose(self.rig, self.settle_time)
            except TagNotVisible as exc:
                now = clock.now()
                if deadline is None:
                    self.rig.robot.apply(NEUTRAL)
                    deadline = now + self.lost_tag_timeout
                    if self.on_wait is not None:
                        self.on_wait(f"tag lost ({exc}); waiting up to {self.lost_tag_timeout:g} s")
                if now >= deadline:
                    raise TagLost(
                        f"robot tag lost for more than {self.lost_tag_timeout:g} s "
                        f"(tags.lost_tag_timeout): {exc}"
                    ) from None
                clock.sleep_until(min(deadline, now + TAG_RETRY_INTERVAL))

    def pause_for(
        self, reason: str, pose: Pose | None, cut: Measurement | None = None
    ) -> WorkspacePause:
        return WorkspacePause(
            reason=reason,
            pose=pose,
            distance=None if pose is None else self.distance(pose),
            margin=self.workspace.margin,
            cut=cut,
        )

    def check(self, pose: Pose) -> None:
        """Raise :class:`NearWall` if ``pose`` is within the margin of a wall."""
        if self.near_wall(pose):
            distance = self.distance(pose)
            raise NearWall(
                f"robot at ({pose.x:.3f}, {pose.y:.3f}) came within {max(distance, 0):.3f} m "
                f"of the cage wall (workspace.margin {self.workspace.margin:g} m)",
                self.pause_for(WALL, pose),
            )

    def walk(self, gait: Gait, cycles: int, step_delay: float, start: Pose) -> Measurement:
        """Play ``cycles`` cycles of ``gait`` from ``start`` (a usable pose) and measure them,
        reading a pose between cycles before the robot could reach the margin at twice the
        fastest it has moved per cycle (at least ``MIN_CHECK_SPEED``): a short run far from
        the walls is not read until its end (each reading takes camera time; a reading that
        finds no tag is tried again a cycle later: the end pose decides).
        :class:`RunCut` when a reading, or the end pose, is within the margin: the run stops
        at that cycle boundary, the robot left where it is."""
        check_run(cycles, step_delay)
        clear, done, fastest = start, 0, MIN_CHECK_SPEED
        due = self._next_reading(start, 0, fastest)

        def between(cycle: int) -> None:
            nonlocal clear, done, due, fastest
            if cycle < due:
                return
            try:
                pose = self.rig.poses.pose()
            except TagNotVisible:
                due = cycle + 1
                return
            if self.near_wall(pose):
                raise _AtWall(cycle, pose)
            moved = math.hypot(pose.x - clear.x, pose.y - clear.y) / (cycle - done)
            fastest = max(fastest, moved)
            clear, done = pose, cycle
            due = self._next_reading(pose, cycle, fastest)

        steps = len(gait.steps)
        try:
            play_steps(self.rig, gait.steps, cycles, step_delay, on_cycle=between)
        except _AtWall as wall:
            raise self._cut(start, clear, done, wall.cycles, wall.pose, step_delay, steps) from None
        end = measure_pose(self.rig, self.settle_time)
        if self.near_wall(end):
            raise self._cut(start, clear, done, cycles, end, step_delay, steps)
        return measurement(start, end, cycles, step_delay, steps)

    def _next_reading(self, pose: Pose, cycle: int, speed: float) -> int:
        """The cycle to read the pose after: before the robot, from ``pose`` after ``cycle``
        cycles, could reach the margin at twice ``speed`` (m per cycle)."""
        room = self.distance(pose) - self.workspace.margin
        return cycle + max(1, int(room / (2 * speed)))

    def _cut(
        self,
        start: Pose,
        clear: Pose,
        done: int,
        played: int,
        pose: Pose,
        step_delay: float,
        steps: int,
    ) -> RunCut:
        kept = measurement(start, clear, done, step_delay, steps) if done > 0 else None
        distance = self.distance(pose)
        return RunCut(
            f"robot at ({pose.x:+.3f}, {pose.y:+.3f}) m came within {max(distance, 0):.3f} m "
            f"of the cage wall (workspace.margin {self.workspace.margin:g} m)",
            self.pause_for(WALL, pose, kept),
            kept,
            played,
        )

    def recover(self, reason: str, pose: Pose | None, cut: Measurement | None = None) -> str:
        """Pause: neutral, then the rig recenters itself or the user is asked; return which
        ('recenter' or 'user')."""
        pause = self.pause_for(reason, pose, cut)
        self.rig.robot.apply(NEUTRAL)
        if self.rig.recenter is not None:
            self.rig.recenter()
            action = "recenter"
        elif self.prompt is not None:
            self.prompt(pause)
            action = "user"
        else:
            raise WorkspaceError(
                f"paused: {reason}{pause.where()}, and nobody can move the robot back (this rig "
                "cannot recenter itself and no one was asked); move it to the cage centre "
                "and run again"
            )
        self.pauses += 1
        if self.on_pause is not None:
            self.on_pause(pause, action)
        return action

    def ready(self, pose: Pose | None = None) -> Pose:
        """``pose`` if it is usable (known and clear of the walls), else a fresh usable pose,
        recovering while the tag is lost or the robot is near a wall."""
        for _ in range(MAX_PAUSES + 1):
            if pose is None:
                try:
                    pose = self.pose()
                except TagLost:
                    self.recover(TAG_NOT_VISIBLE, None)
                    continue
            if not self.near_wall(pose):
                return pose
            self.recover(WALL, pose)
            pose = None
        raise WorkspaceError(
            f"robot still not usable after {MAX_PAUSES} workspace pauses; check the cage and camera"
        )
