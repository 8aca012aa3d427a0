"""Steering the robot like a differential-drive base: ``drive(v, omega, seconds)`` and
``goto(x, y, theta)``, closed loop, on top of the six-gait library (docs/tracing.md).

``drive`` realises a body velocity (v along body x, no sideways motion, turn rate omega) by
mixing gaits cycle by cycle: the robot tracks the unicycle trajectory that the command
integrates to, each cycle playing the gait whose predicted pose comes closest to where that
trajectory will be after the cycle (the pose is read after every cycle; each gait's velocity
is learned as it goes, as in the predictive tracer). ``goto`` turns toward the target, drives
there with the predictive tracer's run, and turns to ``theta`` if one is given.

A :class:`Navigator` is one session: use it as a context manager, so that the robot ends at
neutral and the pose log is saved on every exit path (a lost tag or the cage margin stops it
as it stops a trace)::

    library = load_library(rig.config.files.gaits_dir, rig.config)
    with Navigator(rig, library, log_path=Path("nav.csv")) as nav:
        nav.drive(0.005, 0.0, 20)       # 5 mm/s straight on for 20 s
        nav.goto(0.45, 0.10, theta=0.0)
"""

from __future__ import annotations

import math
from contextlib import ExitStack
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType

from hsagait.config import WorkspaceConfig
from hsagait.errors import TraceError
from hsagait.interfaces import Pose, wrap_angle
from hsagait.rig import Rig
from hsagait.trace.library import GAIT_NAMES, GaitLibrary
from hsagait.trace.log import CORRECTION, PRIMARY, START, PoseLog
from hsagait.trace.paths import Point
from hsagait.trace.predictive import Piece, Pivot, PredictiveTracer, as_segment, plan_pieces
from hsagait.trace.segments import Segment
from hsagait.trace.session import Observer, RowObserver, TraceResult, TraceSession

DRIVE = "drive"  # phase of the cycles played by drive(): not part of any path's error figures


@dataclass(frozen=True)
class Arrival:
    """Where a goto ended: the pose, its errors against the target, the time it took."""

    pose: Pose
    target: Pose
    position_error: float  # m
    heading_error: float | None  # rad (None without a target heading)
    duration: float  # s on the rig's clock


def check_target(x: float, y: float, workspace: WorkspaceConfig) -> None:
    """Refuse a target closer than ``workspace.margin`` to a cage wall (before moving)."""
    distance = workspace.distance_to_wall(x, y)
    if not (math.isfinite(x) and math.isfinite(y)) or distance < workspace.margin:
        cx, cy = workspace.center
        half = workspace.size / 2 - workspace.margin
        raise TraceError(
            f"target ({x:.3f}, {y:.3f}) m is outside the workspace: targets must stay "
            f"{workspace.margin:g} m inside the cage (workspace.margin), x in "
            f"[{cx - half:.3f}, {cx + half:.3f}] and y in [{cy - half:.3f}, {cy + half:.3f}] m"
        )


class Navigator:
    """drive() and goto() on a rig with a gait library (see the module docstring)."""

    def __init__(
        self,
        rig: Rig,
        library: GaitLibrary,
        *,
        tolerance: tuple[float, float, float] | None = None,
        log_path: Path | None = None,
        observer: Observer | None = None,
        on_row: RowObserver | None = None,
    ) -> None:
        self.rig = rig
        self.log_path = log_path
        self.log = PoseLog(path=((0.0, 0.0), (0.0, 0.0)), mode="goto")
        self.session = TraceSession(rig, library, self.log, observer=observer, on_row=on_row)
        self.tracer = PredictiveTracer(self.session, tolerance or rig.config.trace.tolerance)
        self.pose: Pose | None = None
        self.targets: list[Point] = []
        self._stack: ExitStack | None = None

    # -- the session ------------------------------------------------------------------------

    def __enter__(self) -> Navigator:
        with ExitStack() as stack:  # if the first pose fails, the session unwinds as usual
            stack.enter_context(self.session.session(self.log_path))
            pose = self.session.read_pose()
            self._drive_segment(pose)
            self.session.record(pose, START, 0)
            self.pose = pose
            self._stack = stack.pop_all()
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> bool:
        stack, self._stack = self._stack, None
        return bool(stack.__exit__(kind, exc, tb)) if stack is not None else False

    def _drive_segment(self, pose: Pose) -> int:
        """A segment for drive() cycles (phase 'drive': outside every path's figures)."""
        xy = (pose.x, pose.y)
        self.session.segments.append(Segment(DRIVE, xy, xy, pose.theta, pose.theta, phase=DRIVE))
        return len(self.session.segments) - 1

    def result(self) -> TraceResult:
        return self.session.result(self.log_path)

    @property
    def here(self) -> Pose:
        """The robot's pose as last read."""
        if self.pose is None:
            raise TraceError("use the Navigator as a context manager (with Navigator(...) as nav)")
        return self.pose

    # -- drive ------------------------------------------------------------------------------

    def drive(self, v: float, omega: float, seconds: float) -> Pose:
        """Move at ``v`` m/s along body x while turning at ``omega`` rad/s for ``seconds``."""
        if not all(math.isfinite(a) for a in (v, omega, seconds)) or seconds < 0:
            raise TraceError(
                f"drive: v {v:g} m/s, omega {omega:g} rad/s for {seconds:g} s; expected "
                "finite speeds and a time >= 0"
            )
        pose = self.here
        session, model = self.session, self.tracer.model
        cycle = self._cycle_time()
        cycles = round(seconds / cycle)
        segment = self._drive_segment(pose)
        reference = pose
        step = (v * cycle, 0.0, omega * cycle)
        for _ in range(cycles):
            reference = _advance(reference, step, cycle)
            means, _ = model.matrix()
            best, best_cost = 0, math.inf
            for k, m in enumerate(means):
                after = _advance(pose, (m[0], m[1], m[2]), cycle)
                cost = (
                    math.hypot(after.x - reference.x, after.y - reference.y) ** 2
                    + (0.05 * wrap_angle(after.theta - reference.theta)) ** 2
                )
                if cost < best_cost:
                    best, best_cost = k, cost
            gait = GAIT_NAMES[best]
            primary = _primary_of(v, omega)
            after = session.play(gait, 1, PRIMARY if gait == primary else CORRECTION, segment)
            model.update(gait, after.relative_to(pose))
            pose = after
        self.pose = pose
        return pose

    def _cycle_time(self) -> float:
        library = self.session.library
        return len(library["forward"].steps) * library.delay("forward")

    # -- goto -------------------------------------------------------------------------------

    def goto(self, x: float, y: float, theta: float | None = None) -> Arrival:
        """Go to ``(x, y)`` (table frame, m) and, if given, turn to heading ``theta`` (rad)."""
        check_target(x, y, self.rig.config.workspace)
        start = self.here
        started = start.t
        session = self.session
        pieces: list[Piece] = []
        if math.dist((start.x, start.y), (x, y)) >= 0.005:
            pieces = plan_pieces(((start.x, start.y), (x, y)), start, self.tracer.model)
        # The target path (for the cross-track figures): from the start through each target.
        self.log.path = (*(self.log.path if self.targets else ((start.x, start.y),)), (x, y))
        self.targets.append((x, y))
        first = len(session.segments)
        session.segments.extend(as_segment(p) for p in pieces)
        pose = start
        for k, piece in enumerate(pieces):
            index = first + k
            if isinstance(piece, Pivot):
                pose = self.tracer.pivot(index, piece, pose)
            else:
                pose = self.tracer.run(index, piece, pose)
        if theta is not None:
            # Turn to theta from the heading the robot has (a run ends with its own heading
            # error), unless that is already within half a cycle of the turn gait.
            last = Pivot((x, y), pose.theta, wrap_angle(theta))
            if not self.tracer.turned(last, pose):
                session.segments.append(as_segment(last))
                pose = self.tracer.pivot(len(session.segments) - 1, last, pose)
        self.pose = pose
        target = Pose(x, y, pose.theta if theta is None else wrap_angle(theta), pose.t)
        return Arrival(
            pose=pose,
            target=target,
            position_error=math.dist((pose.x, pose.y), (x, y)),
            heading_error=None if theta is None else abs(wrap_angle(pose.theta - theta)),
            duration=pose.t - started,
        )


def _advance(pose: Pose, step: tuple[float, float, float], dt: float) -> Pose:
    """``pose`` moved by ``step`` (body frame) over ``dt`` seconds."""
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    return Pose(
        pose.x + c * step[0] - s * step[1],
        pose.y + s * step[0] + c * step[1],
        wrap_angle(pose.theta + step[2]),
        pose.t + dt,
    )


def _primary_of(v: float, omega: float) -> str:
    """The gait nearest to a command (for marking the other cycles as corrections)."""
    if abs(v) >= abs(omega) * 0.075:
        return "forward" if v >= 0 else "backward"
    return "turn-left" if omega >= 0 else "turn-right"


__all__ = ["Arrival", "Navigator", "check_target"]
