"""A run recorded to an MCAP file while it goes, crash-safe.

:class:`Recording` wraps the rig as the live view does: every pose reading (and the ground
truth beside it), every servo command at the rig time it was sent, each recentring; the
caller adds the search's evaluations, a trace's pose-log rows and log lines. Messages go into
MCAP chunks (:class:`~hsagait.export.mcap_file.McapEvents`), and each evaluation, log line and
trace row closes its chunk and writes it out and fsyncs, so a run killed with ``kill -9``
leaves a file whose complete chunks a reader still opens (the summary at the end is written
only by :meth:`Recording.close`). Topics, schemas and times are those of ``hsagait export``.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import IO, TYPE_CHECKING

from hsagait import fileio
from hsagait.config import RobotConfig
from hsagait.errors import HsagaitError
from hsagait.export.convert import MCAP_SUFFIX, Format, check_libraries
from hsagait.export.mcap_file import McapEvents
from hsagait.export.model import (
    EVALUATION,
    POSE,
    TRACE_ROW,
    TRUTH,
    DataEvent,
    Event,
    ExportError,
    ImageEvent,
    JointsEvent,
    Level,
    NoteEvent,
    PathEvent,
    PoseEvent,
)
from hsagait.export.sources import evaluation_data
from hsagait.interfaces import NEUTRAL, Pose, PoseSource, Robot
from hsagait.rig import Rig
from hsagait.search.algorithm import SearchEvent
from hsagait.search.evaluator import EvalResult, evaluation_record
from hsagait.search.log import EvaluationRecord
from hsagait.trace.log import CORRECTION, LogRow

if TYPE_CHECKING:
    import numpy as np

    from hsagait.tracking.tracker import FrameResult

RECORD_FIELD = "record"  # the setting a recording's file is given in
FLUSH_EVERY = 2.0  # s of rig time after which a recording is written out even between records
FRAME_INTERVAL = 0.2  # s of rig time between camera frames recorded
FRAME_SCALE = 0.5  # camera frames are downscaled by this factor
JPEG_QUALITY = 80


def check_record_name(path: Path) -> None:
    """Refuse a recording no run could write (the extra missing, not an .mcap name), before
    anything is made for the run's other outputs."""
    check_libraries(Format.MCAP)
    if path.suffix.lower() != MCAP_SUFFIX:
        raise ExportError(
            f"{{{RECORD_FIELD}}} {path}: a recording must end in {MCAP_SUFFIX}",
            fields=(RECORD_FIELD,),
        )


def check_record_path(path: Path) -> Path | None:
    """Refuse a recording that cannot be written (before the rig opens); return a folder
    that was created for it."""
    check_record_name(path)
    label = f"{{{RECORD_FIELD}}} {path}"
    return fileio.check_output_path(path, label, ExportError, fields=(RECORD_FIELD,))


def servo_names(config: RobotConfig) -> tuple[str, ...]:
    """The 16 servos by leg: leg L's servos 4L..4L+3 are L0..L3 (A0, A1, ..., D3)."""
    return tuple(f"{leg}{i}" for leg in config.legs for i in range(4))


class Recording:
    """One run recorded to ``path`` (see the module docstring). Use as a context manager."""

    def __init__(self, path: Path, config: RobotConfig, keep: int = fileio.HISTORY_VERSIONS):
        self.created = check_record_path(path)  # a folder made for it, if any
        self.path = Path(path)
        self.backup = fileio.keep_previous(self.path, ExportError, keep=keep)
        try:
            self._stream: IO[bytes] = open(self.path, "wb")  # noqa: SIM115 - kept open
        except OSError as exc:
            raise ExportError(f"{path}: cannot write ({exc.strerror or exc})") from None
        self._sink = McapEvents(self._stream)
        self._names = servo_names(config)
        self.now = 0.0  # the latest rig time recorded
        self._flushed = 0.0  # the rig time of the latest flush
        self._last_frame = -math.inf  # the rig time of the latest frame recorded
        self._closed = False

    @property
    def counts(self) -> dict[str, int]:
        return self._sink.counts

    def write(self, event: Event) -> None:
        if self._closed:
            return
        self.now = max(self.now, event.t)
        self._sink.write(event)
        if self.now - self._flushed >= FLUSH_EVERY:
            self.flush()

    def flush(self) -> None:
        """Write out the chunk under way and fsync: all so far survives a kill."""
        if self._closed:
            return
        self._sink.flush()
        os.fsync(self._stream.fileno())
        self._flushed = self.now

    def pose(self, pose: Pose, topic: str = POSE) -> None:
        self.write(PoseEvent(pose.t, pose.x, pose.y, pose.theta, topic))

    def states(self, states: Sequence[float], t: float) -> None:
        self.write(JointsEvent(t, self._names, tuple(float(s) for s in states)))

    def note(self, text: str, level: Level = "info", name: str = "hsagait") -> None:
        """A log line at the latest rig time, written out at once."""
        self.write(NoteEvent(self.now, level, text, name))
        self.flush()

    def evaluation(self, event: SearchEvent) -> None:
        """A finished search evaluation (its reward and the best so far), written out at once."""
        result = event.result
        if isinstance(result, EvalResult):
            record = evaluation_record(event, result)
        elif isinstance(result, EvaluationRecord):  # answered from the log on resume
            record = result
        else:
            record = EvaluationRecord(
                n=event.number, round=event.round, index=event.index, pairs=event.pairs,
                reward=result.reward, leg=event.leg, candidate=event.candidate,
                best_reward=event.best_reward, improved=event.improved, phase=event.phase,
            )  # fmt: skip
        t = self.now if record.end is None else max(self.now, float(record.end[3]))
        self.write(DataEvent(t, EVALUATION, evaluation_data(record)))
        self.flush()

    def observer(self, inner: Callable[[SearchEvent], None]) -> Callable[[SearchEvent], None]:
        """``inner``, then the evaluation recorded."""

        def observe(event: SearchEvent) -> None:
            inner(event)
            self.evaluation(event)

        return observe

    def trace_row(self, row: LogRow) -> None:
        """A trace's pose-log row (its pose is recorded as it is read), written out at once."""
        data: dict[str, object] = {
            "event": row.event,
            "phase": row.phase,
            "segment": row.segment,
            "kind": row.kind,
            "gait": row.gait,
            "cycles": row.cycles,
        }
        if row.cross_track is not None:
            data["cross_track_mm"] = 1000.0 * row.cross_track
        self.write(DataEvent(row.pose.t, TRACE_ROW, data))
        if row.event == CORRECTION:
            text = f"correction: {row.gait} x {row.cycles} (segment {row.segment})"
            self.write(NoteEvent(row.pose.t, "info", text, "trace"))
        self.flush()

    def target_path(self, points: Sequence[tuple[float, float]]) -> None:
        """The path a trace follows (table frame), from now on; written out at once."""
        self.write(PathEvent(self.now, tuple((float(x), float(y)) for x, y in points)))
        self.flush()

    def frame(self, image: np.ndarray, result: FrameResult) -> None:
        """A camera frame, at most every ``FRAME_INTERVAL`` s of rig time, downscaled and
        JPEG-compressed, stamped with its capture time."""
        if self._closed or result.t - self._last_frame < FRAME_INTERVAL:
            return
        import cv2

        self._last_frame = result.t
        small = cv2.resize(
            image, None, fx=FRAME_SCALE, fy=FRAME_SCALE, interpolation=cv2.INTER_AREA
        )
        ok, jpeg = cv2.imencode(".jpg", small, [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY])
        if ok:
            self.write(ImageEvent(result.t, jpeg.tobytes()))

    def wrap(self, rig: Rig) -> Rig:
        """``rig`` with its poses, commands, recentring and (from a camera tracker) camera
        frames recorded."""
        from hsagait.tracking.tracker import TrackedPoseSource

        source: object = rig.poses
        while not isinstance(source, TrackedPoseSource) and hasattr(source, "inner"):
            source = source.inner  # through other wrappers (the live view's)
        if isinstance(source, TrackedPoseSource):
            source.add_frame_observer(self.frame)
        recenter = rig.recenter
        wrapped: Callable[[], None] | None = None
        if recenter is not None:
            inner_recenter = recenter

            def wrapped() -> None:
                self.note(
                    "workspace pause: the robot carried back to the centre", "warning", "workspace"
                )
                inner_recenter()

        return rig.with_(
            robot=RecordedRobot(rig.robot, self, rig.clock.now),
            poses=RecordedPoses(rig.poses, self, rig.truth),
            recenter=wrapped,
        )

    def close(self, status: str | None = None) -> None:
        """Write the last chunk and the summary (``status``, if given, as a last log line);
        safe to call twice."""
        if self._closed:
            return
        try:
            if status is not None:
                self.write(NoteEvent(self.now, "info", status, "hsagait"))
            self._sink.finish()
            self._stream.flush()
            os.fsync(self._stream.fileno())
        finally:
            self._closed = True
            self._stream.close()

    def __enter__(self) -> Recording:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class RecordedPoses:
    """A pose source that records every pose it reads (and the ground truth beside it)."""

    def __init__(self, inner: PoseSource, recording: Recording, truth: PoseSource | None) -> None:
        self.inner = inner
        self.recording = recording
        self.truth = truth

    def pose(self) -> Pose:
        pose = self.inner.pose()
        self.recording.pose(pose)
        if self.truth is not None and self.truth is not self.inner:
            try:
                truth = self.truth.pose()
            except HsagaitError:
                return pose
            self.recording.pose(Pose(truth.x, truth.y, truth.theta, pose.t), TRUTH)
        return pose

    def close(self) -> None:
        self.inner.close()


class RecordedRobot:
    """A robot that records the servo states it is sent, at the rig time they were sent."""

    def __init__(self, inner: Robot, recording: Recording, now: Callable[[], float]) -> None:
        self.inner = inner
        self.recording = recording
        self.now = now

    def apply(self, states: Sequence[float]) -> None:
        t = self.now()
        self.inner.apply(states)
        self.recording.states(states, t)

    def neutral(self) -> None:
        t = self.now()
        self.inner.neutral()
        self.recording.states(NEUTRAL, t)

    def relax(self) -> None:
        self.inner.relax()

    def close(self) -> None:
        self.inner.close()
