"""The predictive tracer (the default controller; docs/tracing.md): a pose every gait cycle,
and the next gait chosen from the error predicted over the next few cycles.

A path is cut into **pivots** (turn in place at a sharp corner) and **runs** (follow the
polyline between sharp corners, straight or curved, driven forward or backward, whichever
takes less time). After every cycle the pose is read and every plan of two moves (each one of
the six gaits for 1, 2 or 4 cycles) is predicted with each gait's velocity per cycle (its mean
and spread, body frame; the stored figures to start with, then blended with what it did on
this run). The first cycle of the cheapest plan is played, and the plan is made again. On a
run the cost weighs the cross-track error a short way ahead (where the heading error takes
the robot), the heading error and the predicted spread against progress along the path; on a
pivot, the drift from the corner against the turn still to go. So forward cycles interleave
with turn cycles on a curve in proportion to its curvature, and a lateral error is taken out
with the sideways gaits as soon as it pays, rather than after it crosses a threshold.

``check_motion`` refuses a path with a curve tighter than the library can follow before the
robot moves: the largest curvature the six gaits can hold without sideways drift, at a third
of the straight-line speed or better, is a small linear programme over their mean velocities
(scipy's ``linprog``).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hsagait.errors import TraceError
from hsagait.interfaces import Pose, wrap_angle
from hsagait.rig import Rig
from hsagait.trace.library import GAIT_NAMES, GaitLibrary
from hsagait.trace.log import CORRECTION, PRIMARY, START, PoseLog
from hsagait.trace.paths import Point, Polyline
from hsagait.trace.segments import APPROACH, PATH, ROTATE, TRANSLATE, Segment
from hsagait.trace.session import GaitPlayer, Observer, RowObserver, TraceResult, TraceSession

CORNER = math.radians(25.0)  # a vertex turning more than this is a pivot; gentler ones a curve
LOOKAHEAD = 0.03  # m: cross-track error is judged where the heading error takes the robot
BLEND = 0.25  # weight of each measured cycle in a gait's running velocity
PROGRESS_WEIGHT = 3.0  # cost of one horizon's worth of primary-gait progress forgone
LATERAL_SCALE = 0.2  # share of the tolerance whose cross-track error costs one unit
HEADING_WEIGHT = 0.2  # relative weight of the heading error itself (beyond its lookahead)
SLOWDOWN = 3.0  # on the tightest curve it follows, the robot is this many times slower
CURVATURE_MARGIN = 0.7  # a curve may use this share of the largest curvature the gaits hold
MAX_CYCLES_PER_METRE = 4000  # a run or pivot that takes longer than this has stalled
MAX_PIVOT_CYCLES = 400
COMMIT = 2  # most cycles of the primary gait played between two pose readings
STALL_DECISIONS = 30  # decisions in a row with no progress before a run gives up


@dataclass
class GaitModel:
    """Each gait's velocity per cycle (mean and variance, body frame), learned as it goes."""

    mean: dict[str, np.ndarray]
    var: dict[str, np.ndarray]

    @classmethod
    def from_library(cls, library: GaitLibrary) -> GaitModel:
        mean, var = {}, {}
        for name in GAIT_NAMES:
            v = library.velocity(name)  # the online estimate once it has enough cycles
            if v is None:
                raise TraceError(
                    f"gait '{name}' ({library.path(name)}) has no stored "
                    "velocity; the predictive tracer starts from it: run `hsagait measure`"
                )
            mean[name] = np.array(v.mean, dtype=float)
            var[name] = np.square(np.array(v.std or (0.0, 0.0, 0.0), dtype=float))
        return cls(mean, var)

    def update(self, name: str, moved: tuple[float, float, float]) -> None:
        """Blend in one measured cycle of ``name`` (body-frame displacement)."""
        d = np.array(moved, dtype=float)
        old = self.mean[name]
        self.mean[name] = (1 - BLEND) * old + BLEND * d
        self.var[name] = (1 - BLEND) * self.var[name] + BLEND * np.square(d - old)

    def matrix(self) -> tuple[np.ndarray, np.ndarray]:
        """(6, 3) means and variances in GAIT_NAMES order."""
        return (
            np.array([self.mean[n] for n in GAIT_NAMES]),
            np.array([self.var[n] for n in GAIT_NAMES]),
        )


# -- how tight a curve the library can follow ----------------------------------------------


def max_curvature(library: GaitLibrary) -> dict[tuple[int, int], float]:
    """The largest path curvature (1/m) the gaits can hold, per (direction, turn sign):
    time-sharing the six gaits so that the robot moves along body x (forward +1 or backward
    -1) with no sideways drift, at no less than ``1 / SLOWDOWN`` of its straight-line speed,
    how fast can it turn? (Mixing turns that cancel, it could turn on the spot; the speed
    floor is what makes a curve too tight.)"""
    from scipy.optimize import linprog

    means, _ = GaitModel.from_library(library).matrix()
    out: dict[tuple[int, int], float] = {}
    for direction in (1, -1):
        primary = means[GAIT_NAMES.index("forward" if direction > 0 else "backward")]
        speed = direction * primary[0]  # m per cycle of the primary gait, straight
        for sign in (1, -1):
            if speed <= 0:
                out[(direction, sign)] = 0.0
                continue
            # mu: cycles of each gait per metre of travel. Maximise the turn per metre,
            # sign * sum(mu * omega), with sum(mu * vx) = direction (one metre along x),
            # sum(mu * vy) = 0 and sum(mu) <= SLOWDOWN / speed (cycles per metre).
            result = linprog(
                c=-sign * means[:, 2],
                A_ub=np.ones((1, len(GAIT_NAMES))),
                b_ub=np.array([SLOWDOWN / speed]),
                A_eq=np.array([means[:, 0], means[:, 1]]),
                b_eq=np.array([float(direction), 0.0]),
                bounds=[(0, None)] * len(GAIT_NAMES),
                method="highs",
            )
            out[(direction, sign)] = (
                max(0.0, sign * float(means[:, 2] @ result.x)) if result.success else 0.0
            )
    return out


def smallest_radius(library: GaitLibrary, sign: int) -> float:
    """The smallest radius (m) of a curve turning ``sign`` (+1 left) the library can follow."""
    best = max(max_curvature(library)[(d, sign)] for d in (1, -1)) * CURVATURE_MARGIN
    return math.inf if best <= 0 else 1.0 / best


# -- cutting a path into pivots and runs ---------------------------------------------------


@dataclass(frozen=True)
class Pivot:
    """Turn in place at ``at`` from ``heading_from`` to ``heading``."""

    at: Point
    heading_from: float
    heading: float
    phase: str = PATH


@dataclass(frozen=True)
class Run:
    """Follow ``points`` (two or more), the robot's back (``direction`` -1) or front first."""

    points: Polyline
    direction: int
    phase: str = PATH


Piece = Pivot | Run


def _bearing(a: Point, b: Point) -> float:
    return math.atan2(b[1] - a[1], b[0] - a[0])


def _turning(points: Polyline, k: int) -> float:
    """Signed turn (rad) of the polyline at vertex ``k``."""
    return wrap_angle(_bearing(points[k], points[k + 1]) - _bearing(points[k - 1], points[k]))


def split_runs(points: Polyline, corner: float = CORNER) -> list[Polyline]:
    """The stretches of ``points`` between its sharp corners."""
    runs: list[Polyline] = []
    start = 0
    for k in range(1, len(points) - 1):
        if abs(_turning(points, k)) > corner:
            runs.append(points[start : k + 1])
            start = k
    runs.append(points[start:])
    return runs


def path_curvature(points: Polyline) -> tuple[float, float]:
    """The largest left and right curvature (1/m) of a polyline's gentle bends (turn over the
    mean of the two neighbouring edge lengths)."""
    left = right = 0.0
    for k in range(1, len(points) - 1):
        turn = _turning(points, k)
        if abs(turn) > CORNER:
            continue
        edge = 0.5 * (math.dist(points[k - 1], points[k]) + math.dist(points[k], points[k + 1]))
        kappa = abs(turn) / max(edge, 1e-9)
        if turn > 0:
            left = max(left, kappa)
        else:
            right = max(right, kappa)
    return left, right


def check_motion(points: Polyline, library: GaitLibrary, label: str) -> None:
    """Refuse a path with a curve tighter than the library can follow (before moving)."""
    left, right = path_curvature(points)
    for sign, kappa, side in ((1, left, "left"), (-1, right, "right")):
        if kappa <= 0:
            continue
        radius = smallest_radius(library, sign)
        if math.isinf(radius):
            raise TraceError(
                f"{label}: has a {side} curve of radius {1000 / kappa:.0f} mm, and this gait "
                f"library cannot curve {side} at all (its gaits cannot turn {side} while "
                "moving along body x); give the path sharp corners, which the robot turns on "
                "the spot, or re-learn the turn gaits"
            )
        if 1.0 / kappa < radius:
            raise TraceError(
                f"{label}: a {side} curve of radius {1000 / kappa:.0f} mm is tighter than "
                f"this gait library can follow; the smallest {side} radius it can do is "
                f"{1000 * radius:.0f} mm (make the curve wider, or give it a sharp corner, "
                "which the robot turns on the spot)"
            )


def plan_pieces(
    path: Polyline,
    start: Pose,
    model: GaitModel,
    *,
    approach_tolerance: float = 0.01,
) -> list[Piece]:
    """Pivots and runs that take a robot at ``start`` along ``path``; each run driven in the
    direction that makes its pivot plus its run quickest at the model's speeds."""
    pieces: list[Piece] = []
    heading = start.theta
    here = (start.x, start.y)
    stretches: list[tuple[Polyline, str]] = []
    if math.dist(here, path[0]) > approach_tolerance:
        stretches.append(((here, path[0]), APPROACH))
    stretches += [(run, PATH) for run in split_runs(path)]
    speed = {1: model.mean["forward"][0], -1: -model.mean["backward"][0]}
    turn_rate = 0.5 * (abs(model.mean["turn-left"][2]) + abs(model.mean["turn-right"][2]))
    for points, phase in stretches:
        tangent = _bearing(points[0], points[1])
        length = sum(math.dist(a, b) for a, b in itertools.pairwise(points))
        options = []
        for direction in (1, -1):
            if speed[direction] <= 0:
                continue
            target = wrap_angle(tangent + (0.0 if direction > 0 else math.pi))
            turn = abs(wrap_angle(target - heading))
            cost = turn / max(turn_rate, 1e-6) + length / speed[direction]
            options.append((cost, direction, target))
        if not options:
            raise TraceError("neither forward nor backward moves the robot along body x")
        _, direction, target = min(options)
        if abs(wrap_angle(target - heading)) > 0.02:
            pieces.append(Pivot(points[0], heading, target, phase))
        pieces.append(Run(points, direction, phase))
        end_tangent = _bearing(points[-2], points[-1])
        heading = wrap_angle(end_tangent + (0.0 if direction > 0 else math.pi))
    return pieces


def as_segment(piece: Piece) -> Segment:
    """A piece as the trace log's segment (a run's ends, its first heading)."""
    if isinstance(piece, Pivot):
        return Segment(
            ROTATE, piece.at, piece.at, piece.heading, piece.heading_from, phase=piece.phase
        )
    first = _bearing(piece.points[0], piece.points[1])
    heading = wrap_angle(first + (0.0 if piece.direction > 0 else math.pi))
    return Segment(
        TRANSLATE,
        piece.points[0],
        piece.points[-1],
        heading,
        heading,
        piece.direction,
        phase=piece.phase,
    )


# -- prediction ----------------------------------------------------------------------------


def _plans() -> tuple[np.ndarray, np.ndarray]:
    """Every plan of two moves, each one gait for 1, 2 or 4 cycles: (P, MAX) gait indices per
    cycle (padded with 0) and (P,) lengths. The first cycle of the best plan is played."""
    moves = [(g, r) for g in range(len(GAIT_NAMES)) for r in REPEATS]
    plans, lengths = [], []
    for (g1, r1), (g2, r2) in itertools.product(moves, moves):
        if g1 == g2 and r1 != max(REPEATS):
            continue  # the same gait twice is a longer first move
        cycles = [g1] * r1 + [g2] * r2
        lengths.append(len(cycles))
        plans.append(cycles + [0] * (2 * max(REPEATS) - len(cycles)))
    return np.array(plans), np.array(lengths)


REPEATS = (1, 2, 4)
_PLANS, _LENGTHS = _plans()
_VALID = np.arange(_PLANS.shape[1])[None, :] < _LENGTHS[:, None]  # (P, MAX)


def predict(pose: Pose, means: np.ndarray, variances: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Poses (P, MAX, 3) after each cycle of every plan, and the positional variance (P, MAX)
    accumulated along the way (each cycle's spread; padded cycles repeat the last pose)."""
    steps = means[_PLANS] * _VALID[..., None]  # (P, MAX, 3); padding moves nothing
    spread = variances[_PLANS] * _VALID[..., None]
    count, horizon = _PLANS.shape
    x = np.full(count, pose.x)
    y = np.full(count, pose.y)
    th = np.full(count, pose.theta)
    var = np.zeros(count)
    out = np.empty((count, horizon, 3))
    out_var = np.empty((count, horizon))
    for k in range(horizon):
        c, s = np.cos(th), np.sin(th)
        x = x + c * steps[:, k, 0] - s * steps[:, k, 1]
        y = y + s * steps[:, k, 0] + c * steps[:, k, 1]
        th = th + steps[:, k, 2]
        var = var + spread[:, k, 0] + spread[:, k, 1]
        out[:, k] = np.stack([x, y, th], axis=-1)
        out_var[:, k] = var
    return out, out_var


def _mean_over_plan(values: np.ndarray) -> np.ndarray:
    """(P, MAX) per-cycle values averaged over each plan's own cycles."""
    return np.sum(values * _VALID, axis=1) / _LENGTHS


def _last(values: np.ndarray) -> np.ndarray:
    """(P, MAX) values at each plan's last cycle."""
    return values[np.arange(len(_LENGTHS)), _LENGTHS - 1]


class Polyline2:
    """A run's polyline for projections: points, edge directions, arc length."""

    def __init__(self, points: Polyline) -> None:
        p = np.array(points, dtype=float)
        self.a = p[:-1]
        self.d = p[1:] - p[:-1]
        self.length = np.linalg.norm(self.d, axis=1)
        self.u = self.d / np.maximum(self.length, 1e-12)[:, None]
        self.s0 = np.concatenate([[0.0], np.cumsum(self.length)[:-1]])
        self.total = float(np.sum(self.length))
        self.angle = np.arctan2(self.u[:, 1], self.u[:, 0])

    def project(
        self, xy: np.ndarray, near: float, window: float
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """For points (N, 2): arc length, signed lateral offset (left +) and tangent angle of
        the closest point on the edges within ``window`` of arc length ``near`` (so that a
        figure-8's crossing is never taken for the other branch)."""
        edges = np.nonzero((self.s0 + self.length >= near - window) & (self.s0 <= near + window))[0]
        if len(edges) == 0:
            edges = np.array([int(np.searchsorted(self.s0, near, side="right") - 1)])
        a, u = self.a[edges], self.u[edges]
        rel = xy[:, None, :] - a[None, :, :]  # (N, E, 2)
        along = rel[..., 0] * u[None, :, 0] + rel[..., 1] * u[None, :, 1]
        # The first edge extends backwards and the last one forwards without end, so that
        # progress is measured before the start and past the end too.
        low = np.where(edges == 0, -np.inf, 0.0)
        high = np.where(edges == len(self.a) - 1, np.inf, self.length[edges])
        np.clip(along, low[None, :], high[None, :], out=along)
        gx = rel[..., 0] - along * u[None, :, 0]
        gy = rel[..., 1] - along * u[None, :, 1]
        best = np.argmin(gx * gx + gy * gy, axis=1)
        rows = np.arange(len(xy))
        ub = u[best]
        bx, by = gx[rows, best], gy[rows, best]
        cross = ub[:, 0] * by - ub[:, 1] * bx
        lateral = np.sign(cross) * np.hypot(bx, by)
        s = self.s0[edges][best] + along[rows, best]
        return s, lateral, self.angle[edges][best]


@dataclass(frozen=True)
class Weights:
    """Cost scales: the cross-track and heading errors that cost one unit."""

    lateral: float
    heading: float


class PredictiveTracer:
    """Plays the pieces of a path with a gait chosen every cycle (see the module docstring)."""

    def __init__(self, player: GaitPlayer, tolerance: tuple[float, float, float]) -> None:
        self.player = player
        self.model = GaitModel.from_library(player.library)
        # The tolerances (config trace.tolerance) set the scale: an error of a fifth of the
        # tolerance costs as much as standing still for one horizon.
        self.weights = Weights(lateral=tolerance[1] * LATERAL_SCALE, heading=tolerance[2])
        self.position = tolerance[0] * LATERAL_SCALE
        self.decisions = 0

    def _play(self, gait: str, event: str, segment: int, pose: Pose, cycles: int = 1) -> Pose:
        after = self.player.play(gait, cycles, event, segment)
        moved = after.relative_to(pose)
        self.model.update(gait, (moved[0] / cycles, moved[1] / cycles, moved[2] / cycles))
        self.decisions += 1
        return after

    def run(self, index: int, run: Run, pose: Pose) -> Pose:
        """Follow ``run`` from ``pose``; return the pose at its end."""
        line = Polyline2(run.points)
        primary = "forward" if run.direction > 0 else "backward"
        flip = 0.0 if run.direction > 0 else math.pi
        w = self.weights
        s_now = 0.0
        best_s, stalled = 0.0, 0
        limit = int(MAX_CYCLES_PER_METRE * max(line.total, 0.05))
        for _ in range(limit):
            xy = np.array([[pose.x, pose.y]])
            s_now = float(line.project(xy, s_now, 0.05)[0][0])
            speed = max(abs(self.model.mean[primary][0]), 1e-4)
            if s_now >= line.total - speed / 2:
                return pose
            means, variances = self.model.matrix()
            poses, spread = predict(pose, means, variances)
            shape = poses.shape[:2]
            flat = poses.reshape(-1, 3)
            # Within a horizon the robot gets no further than its fastest gait takes it.
            reach = 0.01 + _PLANS.shape[1] * float(np.max(np.hypot(means[:, 0], means[:, 1])))
            s, lateral, tangent = line.project(flat[:, :2], s_now, reach)
            heading_error = wrap_angle(flat[:, 2] + flip - tangent)
            ahead = lateral + LOOKAHEAD * np.sin(heading_error)
            per_cycle = (
                np.square(ahead / w.lateral)
                + HEADING_WEIGHT * np.square(heading_error / w.heading)
                + spread.reshape(-1) / w.lateral**2
            ).reshape(shape)
            rate = (_last(s.reshape(shape)) - s_now) / (speed * _LENGTHS)
            cost = _mean_over_plan(per_cycle) - PROGRESS_WEIGHT * np.minimum(rate, 1.0)
            best = int(np.argmin(cost))
            gait = GAIT_NAMES[int(_PLANS[best, 0])]
            cycles = 1
            if gait == primary and COMMIT > 1:
                # The plan goes on with the primary gait: play up to COMMIT cycles of it before
                # the next pose (each pose reading waits for a camera frame).
                same = int(np.argmax(_PLANS[best, : _LENGTHS[best]] != _PLANS[best, 0]))
                run_length = same if same > 0 else int(_LENGTHS[best])
                cycles = min(COMMIT, run_length)
                remaining = (line.total - s_now) / speed
                cycles = max(1, min(cycles, int(remaining)))
            if stalled >= STALL_DECISIONS // 2:
                gait, cycles = primary, 1  # a stalled run makes headway; errors are taken out after
            event = PRIMARY if gait == primary else CORRECTION
            pose = self._play(gait, event, index, pose, cycles)
            if s_now > best_s + 1e-4:
                best_s, stalled = s_now, 0
            else:
                stalled += 1
                if stalled >= STALL_DECISIONS:
                    raise TraceError(
                        f"segment {index + 1}: no progress along the path in "
                        f"{STALL_DECISIONS} cycles; check the gaits with `hsagait measure`"
                    )
        raise TraceError(f"segment {index + 1}: the run did not end within {limit} cycles")

    @staticmethod
    def _turn_gait(pivot: Pivot) -> str:
        return "turn-left" if wrap_angle(pivot.heading - pivot.heading_from) > 0 else "turn-right"

    def turned(self, pivot: Pivot, pose: Pose) -> bool:
        """Whether ``pose`` heads within half a cycle of the pivot's turn gait of its heading."""
        rate = max(abs(self.model.mean[self._turn_gait(pivot)][2]), 1e-4)
        return abs(wrap_angle(pivot.heading - pose.theta)) <= rate / 2

    def pivot(self, index: int, pivot: Pivot, pose: Pose) -> Pose:
        """Turn to ``pivot.heading`` at ``pivot.at``; return the pose when done."""
        primary = self._turn_gait(pivot)
        at = np.array(pivot.at)
        for _ in range(MAX_PIVOT_CYCLES):
            if self.turned(pivot, pose):
                return pose
            remaining = wrap_angle(pivot.heading - pose.theta)
            rate_primary = max(abs(self.model.mean[primary][2]), 1e-4)
            means, variances = self.model.matrix()
            poses, spread = predict(pose, means, variances)
            shape = poses.shape[:2]
            flat = poses.reshape(-1, 3)
            drift = np.linalg.norm(flat[:, :2] - at, axis=1)
            per_cycle = (
                np.square(drift / self.position) + spread.reshape(-1) / self.position**2
            ).reshape(shape)
            left = np.abs(wrap_angle(pivot.heading - _last(poses[:, :, 2])))
            rate = (abs(remaining) - left) / (rate_primary * _LENGTHS)
            cost = _mean_over_plan(per_cycle) - PROGRESS_WEIGHT * np.minimum(rate, 1.0)
            gait = GAIT_NAMES[int(_PLANS[int(np.argmin(cost)), 0])]
            pose = self._play(gait, PRIMARY if gait == primary else CORRECTION, index, pose)
        raise TraceError(
            f"segment {index + 1}: the turn did not end within {MAX_PIVOT_CYCLES} cycles"
        )

    def follow(self, pieces: Sequence[Piece], pose: Pose) -> Pose:
        for index, piece in enumerate(pieces):
            seg = as_segment(piece)
            self.player.say(f"segment {index + 1}/{len(pieces)} ({seg.phase}): {seg.describe()}")
            if isinstance(piece, Pivot):
                pose = self.pivot(index, piece, pose)
            else:
                pose = self.run(index, piece, pose)
        return pose


def trace_predictive(
    rig: Rig,
    path: Polyline,
    library: GaitLibrary,
    *,
    tolerance: tuple[float, float, float] | None = None,
    log_path: Path | None = None,
    observer: Observer | None = None,
    on_row: RowObserver | None = None,
) -> TraceResult:
    """Trace ``path`` (table frame) with the predictive tracer; the robot ends at neutral.

    Raises :class:`~hsagait.trace.session.TraceStopped` (log saved) on a safety stop.
    """
    log = PoseLog(path=path, mode="closed loop")
    session = TraceSession(rig, library, log, observer=observer, on_row=on_row)
    tracer = PredictiveTracer(session, tolerance or rig.config.trace.tolerance)
    with session.session(log_path):
        pose = session.read_pose()
        pieces = plan_pieces(path, pose, tracer.model)
        session.segments = [as_segment(p) for p in pieces]
        session.record(pose, START, 0)
        tracer.follow(pieces, pose)
    return session.result(log_path)
