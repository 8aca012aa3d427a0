"""What an export holds, independent of the file format: the topics and the events on them.

A run (a log read back, or a run under way) becomes a sequence of events, each at a time on
the rig's clock (simulated seconds on the simulator, monotonic seconds on hardware: the clock
every pose and command of the run is stamped with); each writer (MCAP, rosbag2) turns an
event into its format's well-known message on its topic.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

from hsagait.errors import HsagaitError

EXTRA = "export"  # the pyproject extra that installs mcap, rosbags and foxglove-sdk

# Topics (docs/export.md lists them with their message types).
POSE = "/robot/pose"  # the robot's pose in the table frame
TRUTH = "/robot/truth"  # the simulator's ground truth, where the run had one
TF = "/tf"  # table -> robot, so that a 3D view shows the robot's frame
SERVOS = "/servo/commands"  # the 16 servo states sent, as joint states
LOG = "/log"  # corrections, pauses, rounds, stops: log messages
EVALUATION = "/search/evaluation"  # each evaluation's reward and the best so far (JSON)
TRACE_ROW = "/trace/pose_log"  # a trace's pose-log row: event, gait, cross-track error (JSON)
CAMERA = "/camera/image"  # the overhead camera's frames, JPEG (recordings, tracked rigs)
TARGET = "/trace/target"  # the path a trace follows, or goto's line to its target (recordings)

TABLE_FRAME = "table"
ROBOT_FRAME = "robot"
TRUTH_FRAME = "robot_truth"
CAMERA_FRAME = "camera"

Level = Literal["debug", "info", "warning", "error"]


class ExportError(HsagaitError):
    """A log that cannot be exported, or an export that cannot be written."""


@dataclass(frozen=True)
class PoseEvent:
    """A planar pose in the table frame (m, m, rad) at rig time ``t``."""

    t: float
    x: float
    y: float
    theta: float
    topic: str = POSE


@dataclass(frozen=True)
class JointsEvent:
    """Servo states sent at rig time ``t`` (each in [0, 1] of its travel), by servo name."""

    t: float
    names: tuple[str, ...]
    positions: tuple[float, ...]


@dataclass(frozen=True)
class NoteEvent:
    """A line of text: a correction, a pause, a round, the end of the run."""

    t: float
    level: Level
    text: str
    name: str = "hsagait"


@dataclass(frozen=True)
class ImageEvent:
    """A camera frame, JPEG-compressed, captured at rig time ``t``."""

    t: float
    jpeg: bytes


@dataclass(frozen=True)
class PathEvent:
    """The path a trace follows (table frame, m), from rig time ``t`` on."""

    t: float
    points: tuple[tuple[float, float], ...]


@dataclass(frozen=True)
class DataEvent:
    """A JSON record on one of the ``JSON_SCHEMAS`` topics."""

    t: float
    topic: str
    data: Mapping[str, Any] = field(default_factory=dict)


Event = PoseEvent | JointsEvent | NoteEvent | PathEvent | ImageEvent | DataEvent


def nanoseconds(t: float) -> int:
    """Rig seconds as the integer nanoseconds MCAP and rosbag2 stamp with (never negative)."""
    return max(0, round(t * 1e9))


def json_safe(value: Any) -> Any:
    """``value`` with every non-finite float as null (JSON has no NaN or infinity)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, Mapping):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    return value


def _number(description: str) -> dict[str, Any]:
    return {"type": "number", "description": description}


def _triple(unit: str) -> dict[str, Any]:
    return {
        "type": "object",
        "properties": {
            "x": _number(f"{unit} along the body x axis"),
            "y": _number(f"{unit} along the body y axis"),
            "theta": _number("rad"),
        },
    }


# The JSON topics' schemas (JSON Schema, as Foxglove reads them): name and schema.
JSON_SCHEMAS: dict[str, tuple[str, dict[str, Any]]] = {
    EVALUATION: (
        "hsagait.SearchEvaluation",
        {
            "type": "object",
            "title": "hsagait.SearchEvaluation",
            "description": "One finished search evaluation (docs/search.md, the search log).",
            "properties": {
                "n": {"type": "integer", "description": "0-based over the search"},
                "round": {"type": "integer"},
                "index": {"type": "integer"},
                "leg": {"type": "string"},
                "candidate": {"type": "string", "description": "the pair tried, a>b"},
                "phase": {"type": "string"},
                "reward": _number("this evaluation's reward"),
                "best_reward": _number("the best reward so far"),
                "improved": {"type": "boolean"},
                "velocity": _triple("m per cycle"),
                "velocity_bl": _triple("body lengths per cycle"),
                "gait": {"type": "object", "additionalProperties": {"type": "string"}},
                "wall": _number("s of wall time the evaluation took"),
                "time": {"type": "string", "description": "wall clock when logged, ISO 8601"},
            },
        },
    ),
    TRACE_ROW: (
        "hsagait.TracePoseLogRow",
        {
            "type": "object",
            "title": "hsagait.TracePoseLogRow",
            "description": "A trace's pose-log row (docs/tracing.md, the pose log).",
            "properties": {
                "event": {"type": "string", "description": "start, primary or correction"},
                "phase": {"type": "string", "description": "approach or path"},
                "segment": {"type": "integer"},
                "kind": {"type": "string"},
                "gait": {"type": "string", "description": "the gait played before the pose"},
                "cycles": {"type": "integer"},
                "cross_track_mm": _number("mm to the target path (path phase only)"),
            },
        },
    ),
}
