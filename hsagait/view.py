"""A live view of the robot at work, in Rerun (the optional ``view`` extra; docs/view.md).

A :class:`View` streams what a run does — camera frames and detected tags, the robot's pose
and trail on the table with the cage, the target path and where corrections ran, each
search evaluation's reward with the best so far, the servo states, the gaits' velocities —
to a spawned Rerun viewer, a viewer (or relay) already listening at a ``rerun+http://`` URL,
or an ``.rrd`` recording. A viewer's gRPC port is checked before connecting, within
:data:`REACH_TIMEOUT` seconds: no viewer reached is a one-line :class:`ViewError` saying how
to save the recording instead, never a gRPC error later in the run (:func:`open_viewer`).

The view never slows the run it shows: the run only puts small records on a bounded queue
(``put_nowait``; when the queue is full the record is dropped and counted), a worker thread
turns them into Rerun entities, camera frames are sent at most every ``frame_interval``
seconds of rig time and downscaled in the worker, and the Rerun SDK sends on threads of its
own. A slow viewer therefore drops records rather than stalling the robot.

Entity paths and timelines are listed in docs/view.md; :func:`wrap_rig` adds the view to a
rig (its robot and pose source log what passes through them), the callers add the rest.
"""

from __future__ import annotations

import importlib.util
import math
import os
import queue
import shutil
import socket
import subprocess
import sys
import tempfile
import threading
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING
from urllib.parse import urlsplit

import numpy as np

from hsagait.config import RobotConfig
from hsagait.errors import HsagaitError
from hsagait.fileio import check_output_path
from hsagait.gait import Velocity
from hsagait.interfaces import Pose, PoseSource, Robot
from hsagait.rig import Rig
from hsagait.search.algorithm import SearchEvent
from hsagait.trace.log import CORRECTION, LogRow

if TYPE_CHECKING:
    from hsagait.search.log import SearchLog
    from hsagait.tracking.tracker import FrameResult

SPAWN = "spawn"  # the view target that starts a viewer (or uses one running here)
RRD_SUFFIX = ".rrd"
URL_SCHEMES = ("rerun://", "rerun+http://", "rerun+https://")  # a viewer or relay to connect to
EXTRA = "view"  # the pyproject extra that installs rerun-sdk
VIEWER_HOST = "127.0.0.1"  # where a spawned viewer listens
VIEWER_PORT = 9876  # Rerun's default gRPC port
REACH_TIMEOUT = 2.0  # s to reach a viewer's gRPC port (or for a spawned one to listen)
SPAWN_SETTLE = 0.5  # s a spawned viewer must live (one without a window dies in that time)
SAVE_HINT = (
    "save the recording instead with {view} FILE.rrd (open it later with `rerun FILE.rrd`), "
    "or serve it for a remote viewer: `rerun --serve-relay --bind 0.0.0.0` here, "
    "{view} rerun+http://127.0.0.1:9876/proxy, and `rerun --connect "
    "rerun+http://THIS-HOST:9876/proxy` on the machine with the display"
)

# Timelines (docs/view.md).
RIG_TIME = "rig_time"  # s on the rig's clock: simulated seconds, or wall seconds on hardware
FRAME = "frame"  # camera frame number
EVALUATION = "evaluation"  # search evaluation number
WALL_TIME = "wall_time"  # when the record was made


class ViewError(HsagaitError):
    """The live view cannot be opened (rerun-sdk missing, no viewer, unwritable file)."""


@dataclass(frozen=True)
class ViewSettings:
    """How much the view sends: frame rate and size, queue length, trail length."""

    frame_interval: float = 0.2  # s of rig time between camera frames sent
    frame_scale: float = 0.25  # camera frames downscaled by this factor
    queue_size: int = 1024  # records waiting for the worker; more are dropped
    trail: int = 2000  # poses kept in the drawn trail


def check_rerun() -> None:
    """Refuse at once, before the slow import, when rerun-sdk is not installed."""
    if importlib.util.find_spec("rerun") is None:
        rerun_module()


def rerun_module() -> ModuleType:
    """The rerun package, or a one-line error naming the extra that installs it. The SDK's
    own log lines are off (RUST_LOG, unless set): a viewer lost mid-run is reported once,
    by :class:`View`'s closing line, not on every record."""
    os.environ.setdefault("RUST_LOG", "off")
    try:
        import rerun
    except ImportError:
        raise ViewError(
            f"the live view needs rerun-sdk: install the '{EXTRA}' extra "
            f"(pip install -e '.[{EXTRA}]')"
        ) from None
    return rerun


def is_url(target: str) -> bool:
    """Whether ``target`` names a running viewer or relay (``rerun+http://HOST:PORT/proxy``)."""
    return target.lower().startswith(URL_SCHEMES)


def _address(url: str) -> tuple[str, int]:
    """The host and gRPC port of a viewer URL (Rerun's default port when none is given)."""
    parts = urlsplit(url)
    try:
        port = parts.port
    except ValueError:
        port = -1
    if not parts.hostname or port == -1:
        raise ViewError(
            f"{{view}} {url}: not a viewer address; expected rerun+http://HOST:PORT/proxy",
            fields=("view",),
        )
    return parts.hostname, port or VIEWER_PORT


def check_target(target: str) -> None:
    """Refuse a view target that is neither 'spawn', a viewer URL nor an .rrd file that can
    be written."""
    if target == SPAWN:
        return
    if is_url(target):
        _address(target)
        return
    path = Path(target)
    if path.suffix.lower() != RRD_SUFFIX:
        raise ViewError(
            f"{{view}} {target}: a recording must end in {RRD_SUFFIX} (or give no file to "
            "spawn a viewer, or a viewer's rerun+http:// address)",
            fields=("view",),
        )
    # Not a folder, in a writable folder (a missing one is made): checked before the run.
    check_output_path(path, f"{{view}} {target}", ViewError, fields=("view",), history=False)


def reachable(host: str, port: int, timeout: float) -> bool:
    """Whether something accepts TCP connections on ``host:port`` within ``timeout`` s."""
    try:
        with socket.create_connection((host, port), timeout=timeout):
            return True
    except OSError:
        return False


def has_display() -> bool:
    """Whether a viewer window could open here (on Linux: an X11 or Wayland display)."""
    if not sys.platform.startswith("linux"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _no_viewer(reason: str) -> ViewError:
    return ViewError(
        f"no Rerun viewer reached ({reason}); " + SAVE_HINT.format(view="{view}"),
        fields=("view",),
    )


def _viewer_executable() -> str | None:
    """The Rerun viewer binary rerun-sdk installs (its ``rerun_cli`` package), else on PATH."""
    spec = importlib.util.find_spec("rerun_cli")
    if spec is not None and spec.origin is not None:
        binary = Path(spec.origin).parent / ("rerun.exe" if os.name == "nt" else "rerun")
        if binary.is_file():
            return str(binary)
    return shutil.which("rerun")


def open_viewer(
    target: str,
    *,
    host: str = VIEWER_HOST,
    port: int = VIEWER_PORT,
    timeout: float = REACH_TIMEOUT,
) -> str:
    """The gRPC URL of a viewer that listens now, for ``target`` (:data:`SPAWN` or a URL).

    A URL's port must accept a connection within ``timeout``. For SPAWN, a viewer already
    listening on ``host:port`` is used; else one is started (detached: it outlives the run)
    and must listen within ``timeout``. No display, a viewer that exits at once or one that
    does not listen in time is a :class:`ViewError` saying how to save the recording instead.
    """
    if is_url(target):
        where = _address(target)
        if not reachable(*where, timeout):
            raise _no_viewer(f"nothing listens at {where[0]}:{where[1]} within {timeout:g} s")
        return target
    url = f"rerun+http://{host}:{port}/proxy"
    if reachable(host, port, min(timeout, 0.25)):
        return url  # a viewer (or relay) is running here already
    if not has_display():
        raise _no_viewer("no display to open one on: DISPLAY and WAYLAND_DISPLAY are unset")
    executable = _viewer_executable()
    if executable is None:
        raise _no_viewer("the `rerun` viewer program was not found")
    with tempfile.TemporaryFile() as errors:
        viewer = subprocess.Popen(
            [executable, "--port", str(port), "--expect-data-soon"],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=errors,
            start_new_session=True,  # detached: Ctrl-C of the run leaves the window open
            env=dict(os.environ, RERUN_APP_ONLY="true"),
        )
        started = time.monotonic()
        # The viewer listens before it opens its window: one that cannot dies just after.
        while not reachable(host, port, 0.1) or time.monotonic() < started + SPAWN_SETTLE:
            if viewer.poll() is not None:
                errors.seek(0)
                said = errors.read().decode(errors="replace").strip().splitlines()
                last = said[-1].rsplit(": ", 1)[-1] if said else f"exit {viewer.returncode}"
                raise _no_viewer(f"the viewer exited at once: {last}")
            if time.monotonic() > started + timeout:
                viewer.kill()
                viewer.wait()
                raise _no_viewer(f"the viewer did not listen on port {port} within {timeout:g} s")
            time.sleep(0.05)
    return url


class View:
    """One recording of one run (see the module docstring). Use as a context manager."""

    def __init__(
        self,
        target: str,
        config: RobotConfig,
        *,
        application: str = "hsagait",
        settings: ViewSettings | None = None,
    ) -> None:
        check_target(target)
        check_rerun()
        # A viewer is reached (or refused) before the SDK's slow import: within REACH_TIMEOUT.
        url = open_viewer(target) if target == SPAWN or is_url(target) else None
        rr = rerun_module()
        self.rr = rr
        self.target = target
        self.config = config
        self.settings = settings or ViewSettings()
        self.rec = rr.RecordingStream(application)
        self.lost: str | None = None  # why the viewer was lost while closing, if it was
        try:
            if url is not None:
                self.rec.connect_grpc(url)
            else:
                self.rec.save(target)
        except ViewError:
            raise
        except Exception as exc:  # the SDK raises its own types for a missing viewer or file
            raise ViewError(
                f"cannot open the view ({type(exc).__name__}: {exc}); "
                + SAVE_HINT.format(view="{view}"),
                fields=("view",),
            ) from None
        self.dropped = 0
        self.sent = 0
        self._queue: queue.Queue[tuple[Callable[..., None], tuple[object, ...]] | None] = (
            queue.Queue(maxsize=self.settings.queue_size)
        )
        self._trail: deque[tuple[float, float]] = deque(maxlen=self.settings.trail)
        self._corrections: list[tuple[float, float]] = []
        self._last_frame_t = -math.inf
        self._frames = 0
        self._closed = False
        self._log_static()
        self._worker = threading.Thread(target=self._work, name="hsagait-view", daemon=True)
        self._worker.start()

    # -- what runs put on the queue (cheap, never blocking) -------------------------------

    def _put(self, handler: Callable[..., None], *args: object) -> None:
        if self._closed:
            return
        try:
            self._queue.put_nowait((handler, (time.time(), *args)))
        except queue.Full:
            self.dropped += 1

    def pose(self, pose: Pose, truth: Pose | None = None) -> None:
        """A pose reading (table frame), with the ground truth where there is one."""
        self._put(self._log_pose, pose, truth)

    def states(self, states: Sequence[float], t: float) -> None:
        """The 16 servo states just applied, at rig time ``t``."""
        self._put(self._log_states, tuple(float(s) for s in states), t)

    def frame(self, image: np.ndarray, result: FrameResult) -> None:
        """A camera frame and what the tracker made of it (sent at most every
        ``frame_interval`` s of rig time)."""
        if result.t - self._last_frame_t < self.settings.frame_interval:
            return
        self._last_frame_t = result.t
        self._put(self._log_frame, image, result)

    def evaluation(self, preset: str, event: SearchEvent) -> None:
        """A finished evaluation of the search for ``preset`` (from the robot or a log)."""
        self._put(self._log_evaluation, preset, event)

    def target_path(self, points: Sequence[tuple[float, float]]) -> None:
        """The path a trace follows (table frame)."""
        self._put(self._log_path, tuple(points))

    def trace_row(self, row: LogRow) -> None:
        """A trace's pose-log row: its cross-track error and, after a correction, where."""
        self._put(self._log_row, row)

    def velocity(self, gait: str, velocity: Velocity, t: float | None = None) -> None:
        """A gait's measured velocity per cycle."""
        self._put(self._log_velocity, gait, velocity, t)

    def text(self, entity: str, message: str, t: float | None = None) -> None:
        """A line of text on ``entity`` (e.g. a stop reason)."""
        self._put(self._log_text, entity, message, t)

    # -- the worker -----------------------------------------------------------------------

    def _work(self) -> None:
        while True:
            item = self._queue.get()
            if item is None:
                return
            handler, args = item
            try:
                handler(*args)
                self.sent += 1
            except Exception:  # a record the SDK refuses must not end the view
                self.dropped += 1

    def _time(self, wall: float, rig: float | None = None) -> None:
        self.rec.set_time(WALL_TIME, timestamp=wall)
        if rig is not None and math.isfinite(rig):
            self.rec.set_time(RIG_TIME, duration=rig)

    def _log_static(self) -> None:
        rr, w = self.rr, self.config.workspace
        cx, cy = w.center
        half, inner = w.size / 2, w.size / 2 - w.margin

        def square(h: float) -> list[list[float]]:
            return [
                [cx - h, cy - h],
                [cx + h, cy - h],
                [cx + h, cy + h],
                [cx - h, cy + h],
                [cx - h, cy - h],
            ]

        self.rec.log(
            "table/cage", rr.LineStrips2D([square(half)], colors=[120, 120, 140]), static=True
        )
        self.rec.log(
            "table/margin", rr.LineStrips2D([square(inner)], colors=[200, 170, 60]), static=True
        )
        self.rec.log(
            "table/origin_tag",
            rr.Points2D([[0.0, 0.0]], radii=0.01, labels=["origin"]),
            static=True,
        )

    def _log_pose(self, wall: float, pose: Pose, truth: Pose | None) -> None:
        rr = self.rr
        self._time(wall, pose.t)
        heading = [0.04 * math.cos(pose.theta), 0.04 * math.sin(pose.theta)]
        self.rec.log(
            "table/robot", rr.Points2D([[pose.x, pose.y]], radii=0.008, colors=[230, 90, 40])
        )
        self.rec.log(
            "table/robot/heading",
            rr.Arrows2D(origins=[[pose.x, pose.y]], vectors=[heading], colors=[230, 90, 40]),
        )
        self.rec.log("robot/pose/theta", rr.Scalars(pose.theta))
        self.rec.log("robot/pose/quality", rr.Scalars(pose.quality))
        self._trail.append((pose.x, pose.y))
        if len(self._trail) >= 2:
            self.rec.log("table/trail", rr.LineStrips2D([list(self._trail)], colors=[230, 90, 40]))
        if truth is not None:
            self.rec.log(
                "table/truth", rr.Points2D([[truth.x, truth.y]], radii=0.004, colors=[60, 160, 60])
            )

    def _log_states(self, wall: float, states: tuple[float, ...], t: float) -> None:
        self._time(wall, t)
        self.rec.log("robot/servos", self.rr.Scalars(states))  # 16 series: servo 4L + i

    def _log_frame(self, wall: float, image: np.ndarray, result: FrameResult) -> None:
        import cv2

        rr, scale = self.rr, self.settings.frame_scale
        self._frames += 1
        self.rec.set_time(FRAME, sequence=self._frames)
        self._time(wall, result.t)
        small = cv2.resize(image, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
        self.rec.log("camera/image", rr.Image(small))
        strips, labels = [], []
        roles = {id(result.origin): "origin", id(result.robot): "robot"}
        for sighting in result.sightings:
            corners = (np.asarray(sighting.corners, float) * scale).tolist()
            strips.append([*corners, corners[0]])
            labels.append(roles.get(id(sighting), f"id {sighting.tag_id}"))
        self.rec.log("camera/tags", rr.LineStrips2D(strips, labels=labels, colors=[250, 220, 0]))
        if result.problem:
            self.rec.log("camera/problem", rr.TextLog(result.problem, level="WARN"))

    def _log_evaluation(self, wall: float, preset: str, event: SearchEvent) -> None:
        rr, root = self.rr, f"search/{preset}"
        self.rec.set_time(EVALUATION, sequence=event.number)
        self._time(wall)
        self.rec.log(f"{root}/reward", rr.Scalars(float(event.result.reward)))
        if math.isfinite(event.best_reward):
            self.rec.log(f"{root}/best", rr.Scalars(float(event.best_reward)))
        a, b = event.candidate
        self.rec.log(
            f"{root}/candidate",
            rr.TextLog(
                f"round {event.round + 1} leg {event.leg} {a}>{b}: "
                f"{event.result.reward:+.4f} (best {event.best_reward:+.4f})",
                level="INFO" if event.improved else "DEBUG",
            ),
        )
        self.rec.log(f"{root}/leg", rr.Scalars(float(self.config.legs.index(event.leg))))

    def _log_path(self, wall: float, points: tuple[tuple[float, float], ...]) -> None:
        self.rec.log(
            "table/target", self.rr.LineStrips2D([list(points)], colors=[60, 120, 230]), static=True
        )

    def _log_row(self, wall: float, row: LogRow) -> None:
        rr = self.rr
        self._time(wall, row.pose.t)
        if row.cross_track is not None:
            self.rec.log("trace/cross_track_mm", rr.Scalars(1000.0 * row.cross_track))
        if row.event == CORRECTION:
            self._corrections.append((row.pose.x, row.pose.y))
            self.rec.log(
                "table/corrections",
                rr.Points2D(self._corrections, radii=0.005, colors=[200, 40, 160]),
            )
            self.rec.log("trace/correction", rr.TextLog(f"{row.gait} x {row.cycles}"))

    def _log_velocity(self, wall: float, gait: str, velocity: Velocity, t: float | None) -> None:
        self._time(wall, t)
        bl = self.config.body_length
        x, y, theta = velocity.mean
        self.rec.log(f"gaits/{gait}/x_bl", self.rr.Scalars(x / bl))
        self.rec.log(f"gaits/{gait}/y_bl", self.rr.Scalars(y / bl))
        self.rec.log(f"gaits/{gait}/theta_rad", self.rr.Scalars(theta))

    def _log_text(self, wall: float, entity: str, message: str, t: float | None) -> None:
        self._time(wall, t)
        self.rec.log(entity, self.rr.TextLog(message))

    # -- closing --------------------------------------------------------------------------

    def close(self) -> None:
        """Send what is queued, then close the recording; safe to call twice."""
        if self._closed:
            return
        self._closed = True
        self._queue.put(None)
        self._worker.join(timeout=30.0)
        try:  # a viewer closed during the run must not cost the run its ending
            self.rec.flush(timeout_sec=REACH_TIMEOUT if self.target != SPAWN else 10.0)
        except Exception as exc:
            self.lost = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        if self.target != SPAWN:
            self.rec.disconnect()

    def __enter__(self) -> View:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class ViewedPoses:
    """A pose source that shows every pose it reads (and the ground truth beside it)."""

    def __init__(self, inner: PoseSource, view: View, truth: PoseSource | None) -> None:
        self.inner = inner
        self.view = view
        self.truth = truth

    def pose(self) -> Pose:
        pose = self.inner.pose()
        truth = None
        if self.truth is not None and self.truth is not self.inner:
            try:
                truth = self.truth.pose()
            except HsagaitError:
                truth = None
        self.view.pose(pose, truth)
        return pose

    def close(self) -> None:
        self.inner.close()


class ViewedRobot:
    """A robot that shows the servo states it is given."""

    def __init__(self, inner: Robot, view: View, now: Callable[[], float]) -> None:
        self.inner = inner
        self.view = view
        self.now = now

    def apply(self, states: Sequence[float]) -> None:
        self.inner.apply(states)
        self.view.states(states, self.now())

    def neutral(self) -> None:
        self.inner.neutral()

    def relax(self) -> None:
        self.inner.relax()

    def close(self) -> None:
        self.inner.close()


def wrap_rig(rig: Rig, view: View) -> Rig:
    """``rig`` with its robot and pose source shown in ``view`` (and the camera frames, when
    the poses come through the tracker)."""
    from hsagait.tracking.tracker import TrackedPoseSource

    if isinstance(rig.poses, TrackedPoseSource):
        rig.poses.add_frame_observer(view.frame)
    return rig.with_(
        robot=ViewedRobot(rig.robot, view, rig.clock.now),
        poses=ViewedPoses(rig.poses, view, rig.truth),
    )


def replay_search_log(view: View, log: SearchLog) -> int:
    """Show a search log after the fact: every evaluation's reward and poses, the final
    velocity. Returns the number of evaluations shown."""
    from hsagait.search.log import MeasureRecord

    h = log.header
    total = h.rounds * len(h.legs) * len(h.primitives) ** 2
    for ev in log.evaluations:
        for pose in (ev.start, ev.end):
            if pose is not None:
                view.pose(Pose(*pose[:4]))
        view.evaluation(
            h.reward.name,
            SearchEvent(
                round=ev.round,
                index=ev.index,
                number=ev.n,
                total=total,
                leg=ev.leg or h.legs[0],
                candidate=ev.candidate or ("?", "?"),
                pairs=ev.pairs,
                result=ev,
                best_reward=ev.best_reward if ev.best_reward is not None else ev.reward,
                best_pairs=ev.best_pairs or ev.pairs,
                improved=bool(ev.improved),
            ),
        )
    for record in log.records:
        if isinstance(record, MeasureRecord):
            view.velocity(Path(h.out).stem, record.velocity)
    return len(log.evaluations)


PoseEntry = tuple[Pose, Pose | None, LogRow | None]


def pose_log_entries(rows: Sequence[dict[str, str]], name: str) -> list[PoseEntry]:
    """The poses of a pose log's rows: a trace's (``t, x, y, theta, event, …``) or the
    tracker's (``frame, t, x, y, theta, quality``), each with its ground truth and trace row
    where the log has them; rows without a pose are skipped. A value that is not a number is
    refused in one line naming the row (before anything is shown)."""

    def number(row: dict[str, str], key: str, line: int) -> float | None:
        text = row.get(key) or ""
        try:
            return float(text) if text else None
        except ValueError:
            raise HsagaitError(f"{name} row {line}: {key} {text!r} is not a number") from None

    def whole(row: dict[str, str], key: str, line: int) -> int:
        value = number(row, key, line)
        return 0 if value is None else int(value)

    entries: list[PoseEntry] = []
    for line, row in enumerate(rows, start=2):  # (row 1 is the header)
        t, x, y, theta = (number(row, k, line) for k in ("t", "x", "y", "theta"))
        if t is None or x is None or y is None or theta is None:
            continue
        quality = number(row, "quality", line)
        pose = Pose(x, y, theta, t, 1.0 if quality is None else quality)
        tx, ty, tth = (number(row, k, line) for k in ("truth_x", "truth_y", "truth_theta"))
        truth = None if tx is None or ty is None or tth is None else Pose(tx, ty, tth, t)
        trace_row = None
        if "event" in row:
            trace_row = LogRow(
                pose=pose,
                event=row["event"],
                phase=row.get("phase", ""),
                segment=whole(row, "segment", line),
                kind=row.get("kind", ""),
                gait=row.get("gait", ""),
                cycles=whole(row, "cycles", line),
                cross_track=number(row, "cross_track", line),
                truth=truth,
            )
        entries.append((pose, truth, trace_row))
    return entries


def replay_pose_log(view: View, entries: Sequence[PoseEntry]) -> int:
    """Show a pose log's entries (:func:`pose_log_entries`) after the fact; returns how many."""
    for pose, truth, trace_row in entries:
        view.pose(pose, truth)
        if trace_row is not None:
            view.trace_row(trace_row)
    return len(entries)
