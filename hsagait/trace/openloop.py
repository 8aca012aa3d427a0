"""Open-loop tracing: a gait sequence computed from the gaits' mean velocities (the online
estimates once they have enough cycles, else the measured ones), then played without
feedback. The pose is still read (every ``check_every`` cycles) to log the track, and
the safety stops still apply, but no reading changes what is played.

Three plans, all made from the first pose reading, the path and the velocities alone:

- ``primary`` (default, the paper's open loop): each segment's primary gait for
  ``round(amount / rate)`` cycles (``amount`` the segment's length or turn, ``rate`` the
  stored motion per cycle along the gait's own axis); drift is ignored.
- ``model``: the closed-loop scheduler run against a model robot that moves by each gait's
  stored mean velocity (x, y, theta per cycle, drift included). The sequence it produces —
  primary gaits plus the corrections the model predicts — is then played blind. It cancels
  the drift the stored velocities know about, and nothing else.
- ``aimed``: the primary gaits only, as ``primary``, but aimed with each gait's whole
  velocity (x, y, theta per cycle): a stroke of a gait that drifts sideways or turns is an
  arc, so the turn before it points the robot where that arc ends at the stroke's end, and
  the stroke gets the cycles the arc needs to get there (a gait that turns more than
  ``MAX_ARC_TURN`` on the way does it in several arcs, each aimed anew). No
  corrections: few gait switches, whose first cycles move differently from the rest
  (docs/adaptation.md), so the steady velocities hold; the arc's bulge is the price.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from hsagait.errors import Choice, TraceError, check_whole, command_line
from hsagait.interfaces import Pose, wrap_angle
from hsagait.rig import Rig
from hsagait.trace.library import GAIT_AXES, GAIT_NAMES, GaitLibrary
from hsagait.trace.log import CORRECTION, PRIMARY, START, PoseLog
from hsagait.trace.paths import Polyline
from hsagait.trace.scheduler import ClosedLoop
from hsagait.trace.segments import ROTATE, TRANSLATE, Segment, decompose
from hsagait.trace.session import Observer, RowObserver, TraceResult, TraceSession


class Plan(Choice):
    """The open-loop plans (the ``plan`` setting): see :func:`plan_open_loop`."""

    PRIMARY = "primary"
    MODEL = "model"
    AIMED = "aimed"


PLANS = Plan.names()
AIM_ITERATIONS = 3  # aim, turn, aim again from where the turn left the robot
# rad: an arc turning more is split. 0.6 (34°) traced the worn robots' N best of 0.45, 0.5,
# 0.6, 0.75 and pi/2 (docs/adaptation.md, 30 pairs on each of 4 robots): a shorter arc
# bulges less but every split adds a turn, the least predictable move of the plan.
MAX_ARC_TURN = 0.6
MAX_ARCS = 40  # arcs per stroke at most
PRIMARY_GAITS = ("forward", "backward", "turn-left", "turn-right")
MODEL_GAITS = GAIT_NAMES  # the model plan may schedule any of the six


@dataclass(frozen=True)
class PlannedMove:
    """``cycles`` cycles of ``gait`` for segment ``segment`` (event primary or correction)."""

    segment: int
    gait: str
    cycles: int
    event: str = PRIMARY


def known_plan(plan: str) -> Plan:
    """The open-loop plan called ``plan``; an unknown name is refused."""
    return Plan.parse(plan, "plan", TraceError)


def open_loop_gaits(plan: str) -> tuple[str, ...]:
    """The library gaits an open-loop plan plays: the primary ones, any of the six for the
    model plan."""
    return MODEL_GAITS if known_plan(plan) == Plan.MODEL else PRIMARY_GAITS


def check_plan(plan: str | None, open_loop: bool) -> None:
    """Refuse an unknown open-loop plan, or a plan without open loop."""
    if plan is None:
        return
    known_plan(plan)
    if not open_loop:
        raise TraceError(
            f"{{plan}} {plan}: {{plan}} applies to {{open_loop}} only; add {{open_loop}} or "
            "drop {plan}",
            fields=("plan", "open_loop"),
        )


def require_velocities(library: GaitLibrary, names: tuple[str, ...] = MODEL_GAITS) -> None:
    """Refuse a library gait with no stored velocity (open loop plans from them)."""
    for name in names:
        if library.velocity(name) is None:
            raise _no_velocity(library, name)


def _no_velocity(library: GaitLibrary, name: str) -> TraceError:
    file = library.path(name)
    return TraceError(
        f"gait '{name}' ({file}) has no stored velocity; open loop plans from it: "
        f"run {command_line('measure', file)}"
    )


def _rate(library: GaitLibrary, name: str) -> float:
    """Motion per cycle along the gait's own axis (online estimate or stored), refused
    unless it moves that way."""
    velocity = library.velocity(name)
    if velocity is None:
        raise _no_velocity(library, name)
    axis, sign = GAIT_AXES[name]
    rate = velocity.mean[axis] * sign
    if not rate > 0:
        raise TraceError(
            f"gait '{name}': {velocity.describe()} mean velocity {velocity.mean[axis]:+.4g} "
            f"per cycle along {('x', 'y', 'theta')[axis]} does not move it {name}; re-measure "
            "it with `hsagait measure` or re-learn it"
        )
    return rate


def plan_primary(segments: list[Segment], library: GaitLibrary) -> list[PlannedMove]:
    """Primary gaits only, each for the cycles its stored rate says the segment needs."""
    moves: list[PlannedMove] = []
    for index, seg in enumerate(segments):
        name = seg.primary_gait
        amount = abs(seg.turn) if seg.kind == ROTATE else seg.length
        cycles = math.floor(amount / _rate(library, name) + 0.5)
        if cycles > 0:
            moves.append(PlannedMove(index, name, cycles))
    return moves


class ModelPlayer:
    """Stands in for the rig while planning: a gait cycle moves the model pose by the gait's
    stored mean velocity (body frame); every move is recorded as the plan."""

    def __init__(self, library: GaitLibrary, start: Pose, segments: list[Segment]) -> None:
        self.library = library
        self.pose = start
        self.segments = segments
        self.moves: list[PlannedMove] = []

    def say(self, text: str) -> None:
        """The model has nothing to report."""

    def play(self, gait_name: str, cycles: int, event: str, segment: int) -> Pose:
        gait = self.library[gait_name]
        velocity = self.library.velocity(gait_name)
        if velocity is None:
            raise _no_velocity(self.library, gait_name)
        vx, vy, vth = velocity.mean
        x, y, theta = self.pose.x, self.pose.y, self.pose.theta
        for _ in range(cycles):
            c, s = math.cos(theta), math.sin(theta)
            x, y, theta = x + c * vx - s * vy, y + s * vx + c * vy, theta + vth
        cycle_time = len(gait.steps) * self.library.delay(gait_name)
        self.pose = Pose(x, y, wrap_angle(theta), self.pose.t + cycles * cycle_time)
        last = self.moves[-1] if self.moves else None
        if last and (last.segment, last.gait, last.event) == (segment, gait_name, event):
            self.moves[-1] = PlannedMove(segment, gait_name, last.cycles + cycles, event)
        else:
            self.moves.append(PlannedMove(segment, gait_name, cycles, event))
        return self.pose


def plan_model(
    segments: list[Segment],
    library: GaitLibrary,
    start: Pose,
    *,
    tolerance: tuple[float, float, float],
    check_every: int,
    anticipate: bool = True,
) -> list[PlannedMove]:
    """The closed-loop scheduler's sequence on a robot that moves exactly as stored."""
    require_velocities(library)
    for seg in segments:
        _rate(library, seg.primary_gait)
    model = ModelPlayer(library, start, segments)
    loop = ClosedLoop(model, tolerance, check_every, anticipate=anticipate)
    pose = start
    try:
        for index, seg in enumerate(segments):
            pose = loop.run_segment(index, seg, pose)
    except TraceError as exc:
        raise TraceError(f"open-loop plan from the stored velocities failed: {exc}") from None
    return model.moves


def _arc(velocity: tuple[float, float, float], cycles: int) -> tuple[float, float, float]:
    """Body-frame displacement (x, y, theta) of ``cycles`` cycles at ``velocity`` per cycle."""
    vx, vy, vth = velocity
    x = y = theta = 0.0
    for _ in range(cycles):
        c, s = math.cos(theta), math.sin(theta)
        x, y, theta = x + c * vx - s * vy, y + s * vx + c * vy, theta + vth
    return x, y, theta


def _moved(pose: Pose, d: tuple[float, float, float]) -> Pose:
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    return Pose(pose.x + c * d[0] - s * d[1], pose.y + s * d[0] + c * d[1], pose.theta + d[2], 0.0)


def _aim(
    pose: Pose, end: tuple[float, float], velocity: tuple[float, float, float], most: int
) -> tuple[int, float, bool]:
    """Cycles (at most ``most``) of a gait at ``velocity`` whose arc is as long as the way
    from ``pose`` to ``end``, the heading to start it at so that it ends there, and whether
    it gets there (an arc that turns too much, or too few cycles, falls short)."""
    distance = math.dist((pose.x, pose.y), end)
    speed = math.hypot(velocity[0], velocity[1])
    cycles, best = 0, distance
    x = y = theta = 0.0
    vx, vy, vth = velocity
    for n in range(1, most + 1):
        c, s = math.cos(theta), math.sin(theta)
        x, y, theta = x + c * vx - s * vy, y + s * vx + c * vy, theta + vth
        gap = abs(math.hypot(x, y) - distance)
        if gap > best:
            break
        best, cycles = gap, n
    ax, ay, _ = _arc(velocity, cycles)
    bearing = math.atan2(end[1] - pose.y, end[0] - pose.x)
    heading = bearing - (math.atan2(ay, ax) if cycles else 0.0)
    return cycles, heading, best <= speed


@dataclass(frozen=True)
class _Stroke:
    """An arc as planned: ``turn_cycles`` of ``turn_gait``, then ``cycles`` of ``gait``,
    ending (in the model) at ``end``."""

    turn_gait: str
    turn_cycles: int
    gait: str
    cycles: int
    end: Pose


def _stroke(
    pose: Pose,
    target: tuple[float, float],
    gait: str,
    velocity: dict[str, tuple[float, float, float]],
    most: int,
) -> _Stroke:
    """Turn to aim, then the arc of ``gait`` (at most ``most`` cycles) that ends at
    ``target``; the aim is made again from where the turn leaves the robot."""
    turn_cycles, turn_gait = 0, "turn-left"
    for _ in range(AIM_ITERATIONS):
        before = pose
        if turn_cycles:
            before = _moved(pose, _arc(velocity[turn_gait], turn_cycles))
        _, heading, _ = _aim(before, target, velocity[gait], most)
        needed = wrap_angle(heading - pose.theta)
        turn_gait = "turn-left" if needed > 0 else "turn-right"
        turn_cycles = math.floor(abs(needed) / abs(velocity[turn_gait][2]) + 0.5)
    at = _moved(pose, _arc(velocity[turn_gait], turn_cycles)) if turn_cycles else pose
    cycles, _, _ = _aim(at, target, velocity[gait], most)
    return _Stroke(turn_gait, turn_cycles, gait, cycles, _moved(at, _arc(velocity[gait], cycles)))


def plan_aimed(segments: list[Segment], library: GaitLibrary, start: Pose) -> list[PlannedMove]:
    """The ``aimed`` plan (module docstring): per stroke, turn to the heading from which the
    stroke gait's arc ends at the stroke's end, then that arc; a gait that turns more than
    ``MAX_ARC_TURN`` on the way does the stroke in arcs of that much, each aimed at the
    point on the stroke it can reach."""
    velocity = {}
    for name in PRIMARY_GAITS:
        use = library.velocity(name)
        if use is None:
            raise _no_velocity(library, name)
        velocity[name] = use.mean
    for seg in segments:
        _rate(library, seg.primary_gait)
    moves: list[PlannedMove] = []
    pose = start
    for index, seg in enumerate(segments):
        if seg.kind != TRANSLATE:
            continue  # a rotation is planned with the stroke it turns to
        gait = seg.primary_gait
        v = velocity[gait]
        speed = math.hypot(v[0], v[1])
        most = max(1, math.floor(MAX_ARC_TURN / abs(v[2]))) if v[2] else 1_000_000
        turning = index > 0 and segments[index - 1].kind == ROTATE
        for arc in range(MAX_ARCS):
            distance = math.dist((pose.x, pose.y), seg.end)
            if distance <= speed / 2:
                break
            target = seg.end
            _, _, reached = _aim(pose, seg.end, v, most)
            if not reached:  # as far along the way to the end as one arc gets
                x, y, _ = _arc(v, most)
                reach = min(math.hypot(x, y), distance) / distance
                target = (
                    pose.x + reach * (seg.end[0] - pose.x),
                    pose.y + reach * (seg.end[1] - pose.y),
                )
            stroke = _stroke(pose, target, gait, velocity, most)
            if stroke.turn_cycles:
                first = arc == 0 and turning
                moves.append(
                    PlannedMove(
                        index - 1 if first else index,
                        stroke.turn_gait,
                        stroke.turn_cycles,
                        PRIMARY if first else CORRECTION,
                    )
                )
            if stroke.cycles:
                moves.append(PlannedMove(index, stroke.gait, stroke.cycles))
            pose = stroke.end
            if reached or not stroke.cycles:
                break
    return moves


def plan_open_loop(
    segments: list[Segment],
    library: GaitLibrary,
    start: Pose | None = None,
    *,
    plan: str = "primary",
    tolerance: tuple[float, float, float] = (0.05, 0.05, 0.05),
    check_every: int = 4,
    anticipate: bool = True,
) -> list[PlannedMove]:
    """The gait sequence for ``segments`` from the library's stored mean velocities."""
    chosen = known_plan(plan)
    if chosen == Plan.PRIMARY:
        return plan_primary(segments, library)
    if start is None:
        seg = segments[0]
        start = Pose(seg.start[0], seg.start[1], seg.heading_from, 0.0)
    if chosen == Plan.AIMED:
        return plan_aimed(segments, library, start)
    return plan_model(
        segments,
        library,
        start,
        tolerance=tolerance,
        check_every=check_every,
        anticipate=anticipate,
    )


def trace_open_loop(
    rig: Rig,
    path: Polyline,
    library: GaitLibrary,
    *,
    plan: str = "primary",
    tolerance: tuple[float, float, float] | None = None,
    check_every: int | None = None,
    anticipate: bool = True,
    log_path: Path | None = None,
    observer: Observer | None = None,
    on_row: RowObserver | None = None,
) -> TraceResult:
    """Trace ``path`` open loop; the pose is logged every ``check_every`` cycles (default
    ``trace.check_every``), which is also the planner's check interval, and ``tolerance``
    the planner's. Raises TraceStopped (log saved) on a safety stop."""
    every = check_every if check_every is not None else rig.config.trace.check_every
    check_whole("check_every", every, TraceError)
    chosen = known_plan(plan)
    log = PoseLog(
        path=path,
        mode="open loop" if chosen == Plan.PRIMARY else f"open loop, {chosen} plan",
    )
    driver = TraceSession(rig, library, log, observer=observer, on_row=on_row)
    with driver.session(log_path):
        pose = driver.read_pose()
        driver.segments = decompose(path, (pose.x, pose.y), pose.theta)
        moves = plan_open_loop(
            driver.segments,
            library,
            pose,
            plan=plan,
            tolerance=tolerance if tolerance is not None else rig.config.trace.tolerance,
            check_every=every,
            anticipate=anticipate,
        )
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
                driver.play(move.gait, n, move.event, move.segment)
                left -= n
    return driver.result(log_path)
