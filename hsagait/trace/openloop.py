"""Open-loop tracing: a gait sequence computed from the stored mean velocities, played without
feedback. The pose is still read (every ``check_every`` cycles) to log the track, and the
safety stops still apply, but no reading changes what is played.

Each segment's primary gait runs ``round(amount / rate)`` cycles, where ``amount`` is the
segment's length (m) or turn (rad) and ``rate`` the gait's stored mean motion per cycle along
its own axis. The plan is made from the first pose reading and the path alone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from hsagait.errors import TraceError
from hsagait.rig import Rig
from hsagait.trace.driver import Driver, Observer, TraceResult
from hsagait.trace.library import GAIT_AXES, GaitLibrary
from hsagait.trace.log import PRIMARY, START, PoseLog
from hsagait.trace.paths import Polyline
from hsagait.trace.segments import ROTATE, Segment, decompose

OPEN_LOOP_GAITS = ("forward", "backward", "turn-left", "turn-right")


@dataclass(frozen=True)
class PlannedMove:
    """``cycles`` cycles of ``gait`` for segment ``segment``, expected to move ``amount``."""

    segment: int
    gait: str
    cycles: int
    amount: float


def require_velocities(library: GaitLibrary, names: tuple[str, ...] = OPEN_LOOP_GAITS) -> None:
    """Refuse a library gait with no stored velocity (open loop plans from them)."""
    for name in names:
        if library[name].velocity is None:
            raise _no_velocity(library, name)


def _no_velocity(library: GaitLibrary, name: str) -> TraceError:
    file = library.folder / (name + ".yaml")
    return TraceError(
        f"gait '{name}' ({file}) has no stored velocity; open loop plans from it: "
        f"run `hsagait measure {file}`"
    )


def plan_open_loop(segments: list[Segment], library: GaitLibrary) -> list[PlannedMove]:
    """The gait sequence for ``segments`` from the library's stored mean velocities."""
    moves: list[PlannedMove] = []
    for index, seg in enumerate(segments):
        name = seg.primary_gait
        gait = library[name]
        if gait.velocity is None:
            raise _no_velocity(library, name)
        axis, sign = GAIT_AXES[name]
        rate = gait.velocity.mean[axis] * sign
        if not rate > 0:
            raise TraceError(
                f"gait '{name}': stored mean velocity {gait.velocity.mean[axis]:+.4g} per cycle "
                f"along {('x', 'y', 'theta')[axis]} does not move it {name}; re-measure it "
                "with `hsagait measure` or re-learn it"
            )
        amount = abs(seg.turn) if seg.kind == ROTATE else seg.length
        cycles = math.floor(amount / rate + 0.5)
        if cycles > 0:
            moves.append(PlannedMove(index, name, cycles, amount))
    return moves


def trace_open_loop(
    rig: Rig,
    path: Polyline,
    library: GaitLibrary,
    *,
    log_every: int | None = None,
    log_path: Path | None = None,
    observer: Observer | None = None,
) -> TraceResult:
    """Trace ``path`` open loop; log the pose every ``log_every`` cycles (default
    ``trace.check_every``). Raises TraceStopped (log saved) on a safety stop."""
    every = log_every if log_every is not None else rig.config.trace.check_every
    if every < 1:
        raise TraceError(f"log every: value {every} must be a whole number >= 1")
    log = PoseLog(path=path, mode="open loop")
    driver = Driver(rig, library, log, observer=observer)
    with driver.session(log_path):
        pose = driver.read_pose()
        driver.segments = decompose(path, (pose.x, pose.y), pose.theta)
        moves = plan_open_loop(driver.segments, library)
        driver.record(pose, START, 0)
        for move in moves:
            seg = driver.segments[move.segment]
            driver.say(
                f"segment {move.segment + 1}/{len(driver.segments)} ({seg.phase}): "
                f"{seg.describe()}: {move.cycles} x {move.gait}"
            )
            left = move.cycles
            while left > 0:
                n = min(every, left)
                driver.play(move.gait, n, PRIMARY, move.segment)
                left -= n
    return driver.result(log_path)
