"""Logs read back as export events: a search log, a trace's or goto's pose log, a track CSV.

The kind of log is told from its first line, not its name; anything else (or a search log of
a format this hsagait does not read) is refused in one line. A log cut short by a crash
exports what it has: a search log's torn last line is ignored (as a resumed search does), and so
is a pose log's last row when it has no line end.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

from hsagait.errors import HsagaitError
from hsagait.export.model import (
    EVALUATION,
    TRACE_ROW,
    TRUTH,
    DataEvent,
    Event,
    ExportError,
    NoteEvent,
    PoseEvent,
)
from hsagait.search.log import (
    LOG_KIND,
    DoneRecord,
    EvaluationRecord,
    InterruptedRecord,
    MeasureRecord,
    ResumedRecord,
    RoundRecord,
    SearchLog,
    WorkspaceRecord,
    read_log,
)

SEARCH, TRACE, TRACK = "search", "trace", "track"  # the kinds of log
TRACE_COLUMNS = ("t", "x", "y", "theta", "event")  # a trace's (or goto's) pose log begins so
TRACK_COLUMNS = ("frame", "t", "x", "y", "theta")  # the CSV hsagait track writes


@dataclass(frozen=True)
class LogEvents:
    """A log read back: its kind, its events in order, and whether it was cut short."""

    kind: str
    events: list[Event]
    truncated: bool = False


def read_events(path: Path) -> LogEvents:
    """The events of the log at ``path``; an ``ExportError`` (one line) for anything else."""
    path = Path(path)
    try:
        blob = path.read_bytes()
    except FileNotFoundError:
        raise ExportError(f"{path}: log not found") from None
    except IsADirectoryError:
        raise ExportError(f"{path}: is a folder, expected a log file") from None
    except OSError as exc:
        raise ExportError(f"{path}: cannot read ({exc.strerror or exc})") from None
    first = blob.split(b"\n", 1)[0].strip()
    if first.startswith(b"{"):
        try:
            head = json.loads(first)
        except (UnicodeDecodeError, json.JSONDecodeError):
            head = None
        if isinstance(head, dict) and head.get("kind") == LOG_KIND:
            try:
                log = read_log(path)
            except HsagaitError as exc:
                raise ExportError(str(exc)) from None
            return LogEvents(SEARCH, search_events(log), log.truncated)
    try:
        text = blob.decode("utf-8")
    except UnicodeDecodeError:
        text = ""
    columns = tuple(c.strip() for c in text.split("\n", 1)[0].split(","))
    if columns[: len(TRACE_COLUMNS)] == TRACE_COLUMNS:
        events, truncated = _csv_events(path, text, _trace_row)
        return LogEvents(TRACE, events, truncated)
    if columns[: len(TRACK_COLUMNS)] == TRACK_COLUMNS:
        events, truncated = _csv_events(path, text, _track_row)
        return LogEvents(TRACK, events, truncated)
    raise ExportError(
        f"{path}: not an hsagait log; export reads a search log (.jsonl), a trace's or "
        "goto's pose log (.csv) and the CSV of hsagait track"
    )


def _pose(values: Sequence[float] | None) -> PoseEvent | None:
    if values is None or len(values) < 4:
        return None
    x, y, theta, t = (float(v) for v in values[:4])
    return PoseEvent(t, x, y, theta)


def _triple(values: Sequence[float] | None) -> dict[str, float] | None:
    if values is None or len(values) < 3:
        return None
    return {"x": float(values[0]), "y": float(values[1]), "theta": float(values[2])}


def evaluation_data(ev: EvaluationRecord) -> dict[str, object]:
    """An evaluation record as the ``/search/evaluation`` JSON message."""
    data: dict[str, object] = {
        "n": ev.n,
        "round": ev.round,
        "index": ev.index,
        "leg": ev.leg or "",
        "candidate": "" if ev.candidate is None else f"{ev.candidate[0]}>{ev.candidate[1]}",
        "phase": ev.phase,
        "reward": ev.reward,
        "best_reward": ev.reward if ev.best_reward is None else ev.best_reward,
        "improved": bool(ev.improved),
        "gait": {leg: f"{a}>{b}" for leg, (a, b) in ev.pairs.items()},
        "time": ev.time,
    }
    for key, values in (("velocity", ev.velocity), ("velocity_bl", ev.velocity_bl)):
        triple = _triple(values)
        if triple is not None:
            data[key] = triple
    if ev.wall is not None:
        data["wall"] = ev.wall
    return data


def search_events(log: SearchLog) -> list[Event]:
    """A search log's events: the poses each evaluation began and ended at, its reward and
    the best so far, and a log line for the start, each pause, round, re-measurement and
    end. A record without a pose of its own is placed at the latest rig time before it."""
    h = log.header
    events: list[Event] = []
    now = 0.0
    first = next((e.start for e in log.evaluations if e.start is not None), None)
    if first is not None:
        now = float(first[3])
    events.append(
        NoteEvent(
            now,
            "info",
            f"search for {h.reward.describe()} ({h.method}) on {h.robot}"
            + ("" if h.seed is None else f" seed {h.seed}")
            + f", started {h.created}, output {h.out}",
            "search",
        )
    )
    last: PoseEvent | None = None
    for record in log.records:
        if isinstance(record, EvaluationRecord):
            for pose in (_pose(record.start), _pose(record.end)):
                if pose is not None and pose != last:
                    events.append(pose)
                    last = pose
                    now = max(now, pose.t)
            events.append(DataEvent(now, EVALUATION, evaluation_data(record)))
        elif isinstance(record, WorkspaceRecord):
            pose = _pose(record.pose)
            if pose is not None:
                now = max(now, pose.t)
            where = "" if pose is None else f" at ({pose.x:+.3f}, {pose.y:+.3f}) m"
            cut = ", evaluation cut and repeated" if record.cut is not None else ""
            events.append(
                NoteEvent(
                    now,
                    "warning",
                    f"workspace pause ({record.action}): {record.reason}{where}{cut}",
                    "workspace",
                )
            )
        elif isinstance(record, RoundRecord):
            text = f"round {record.round + 1} finished: reward {record.reward:+.5f}"
            events.append(NoteEvent(now, "info", text, "search"))
        elif isinstance(record, MeasureRecord):
            x, y, theta = record.velocity.mean
            text = (
                f"re-measured velocity per cycle: x {1000 * x:+.2f} mm, y {1000 * y:+.2f} mm, "
                f"theta {theta:+.4f} rad ({record.velocity.cycles} cycles)"
            )
            events.append(NoteEvent(now, "info", text, "search"))
        elif isinstance(record, ResumedRecord):
            events.append(
                NoteEvent(now, "info", f"resumed after {record.after} evaluations", "search")
            )
        elif isinstance(record, InterruptedRecord):
            text = f"interrupted after {record.after} evaluations: {record.reason}"
            events.append(NoteEvent(now, "warning", text, "search"))
        elif isinstance(record, DoneRecord):
            where = record.candidate or record.out
            text = f"done: reward {record.reward:+.5f}, gait written to {where}"
            events.append(NoteEvent(now, "info", text, "search"))
    return events


Row = dict[str, str]


def _csv_events(
    path: Path, text: str, convert: Callable[[Row], Iterator[Event]]
) -> tuple[list[Event], bool]:
    """The events of a pose-log CSV: ``convert`` per row; a last row without its line end
    (a cut-short file) is left out, any other unreadable row refused naming its line."""
    truncated = bool(text) and not text.endswith("\n")
    if truncated:
        text = text[: text.rfind("\n") + 1]
    events: list[Event] = []
    reader = csv.DictReader(io.StringIO(text))
    for row in reader:
        try:
            events.extend(convert(row))
        except (TypeError, ValueError):
            raise ExportError(
                f"{path}: line {reader.line_num}: not a pose-log row ({','.join(row.values())!r})"
            ) from None
    return events, truncated


def _finite(row: Row, key: str) -> float:
    value = float(row[key])
    if not math.isfinite(value):
        raise ValueError(key)
    return value


def _optional(row: Row, key: str) -> float | None:
    text = (row.get(key) or "").strip()
    return float(text) if text else None


def _trace_row(row: Row) -> Iterator[Event]:
    t = _finite(row, "t")
    yield PoseEvent(t, _finite(row, "x"), _finite(row, "y"), _finite(row, "theta"))
    tx, ty, tth = (_optional(row, k) for k in ("truth_x", "truth_y", "truth_theta"))
    if tx is not None and ty is not None and tth is not None:
        yield PoseEvent(t, tx, ty, tth, TRUTH)
    data: dict[str, object] = {
        "event": row.get("event", ""),
        "phase": row.get("phase", ""),
        "segment": int(row.get("segment") or 0),
        "kind": row.get("kind", ""),
        "gait": row.get("gait", ""),
        "cycles": int(row.get("cycles") or 0),
    }
    cross = _optional(row, "cross_track")
    if cross is not None:
        data["cross_track_mm"] = 1000.0 * cross
    yield DataEvent(t, TRACE_ROW, data)
    if row.get("event") == "correction":
        text = f"correction: {row.get('gait', '')} x {data['cycles']} (segment {data['segment']})"
        yield NoteEvent(t, "info", text, "trace")


def _track_row(row: Row) -> Iterator[Event]:
    yield PoseEvent(_finite(row, "t"), _finite(row, "x"), _finite(row, "y"), _finite(row, "theta"))
