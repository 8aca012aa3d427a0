"""Events as MCAP with Foxglove's well-known schemas (protobuf, from foxglove-sdk) and JSON.

Poses are ``foxglove.PoseInFrame`` in the table frame plus a ``foxglove.FrameTransform``
table -> robot on ``/tf``, servo commands ``foxglove.JointStates``, log lines
``foxglove.Log``; the search's evaluations and a trace's pose-log rows are JSON messages with
a JSON Schema, which Foxglove's Plot and Raw Messages panels read without set-up. Messages
go into zstd-compressed chunks; :meth:`McapEvents.flush` closes the chunk under way and
writes it out, so a recording killed later still holds everything up to that flush.
"""

from __future__ import annotations

import json
import math
from typing import IO, Any

from hsagait import __version__
from hsagait.export.model import (
    CAMERA,
    CAMERA_FRAME,
    JSON_SCHEMAS,
    LOG,
    POSE,
    ROBOT_FRAME,
    SERVOS,
    TABLE_FRAME,
    TARGET,
    TF,
    TRUTH,
    TRUTH_FRAME,
    DataEvent,
    Event,
    ImageEvent,
    JointsEvent,
    NoteEvent,
    PathEvent,
    PoseEvent,
    json_safe,
    nanoseconds,
)

PROFILE = ""  # no ROS profile: Foxglove's own schemas
CHUNK_SIZE = 256 * 1024  # bytes of messages per chunk (a flush closes one sooner)


def _messages() -> Any:
    import foxglove.messages

    return foxglove.messages


class McapEvents:
    """Writes events to an MCAP stream; ``finish`` writes the summary (index, statistics)."""

    def __init__(self, stream: IO[bytes], *, chunk_size: int = CHUNK_SIZE) -> None:
        from mcap.writer import CompressionType, Writer

        self._m = _messages()
        self._writer = Writer(stream, chunk_size=chunk_size, compression=CompressionType.ZSTD)
        self._writer.start(profile=PROFILE, library=f"hsagait {__version__}")
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self._sequence: dict[int, int] = {}
        self.counts: dict[str, int] = {}

    def _channel(self, topic: str, schema: str, encoding: str, data: bytes, message: str) -> int:
        if topic not in self._channels:
            if schema not in self._schemas:
                self._schemas[schema] = self._writer.register_schema(schema, encoding, data)
            self._channels[topic] = self._writer.register_channel(
                topic, message, self._schemas[schema]
            )
        return self._channels[topic]

    def _proto(self, topic: str, t: float, message: Any) -> None:
        schema = type(message).get_schema()
        channel = self._channel(topic, schema.name, schema.encoding, schema.data, "protobuf")
        self._add(topic, channel, t, message.encode())

    def _add(self, topic: str, channel: int, t: float, data: bytes) -> None:
        sequence = self._sequence.get(channel, 0)
        self._sequence[channel] = sequence + 1
        stamp = nanoseconds(t)
        self._writer.add_message(
            channel, log_time=stamp, data=data, publish_time=stamp, sequence=sequence
        )
        self.counts[topic] = self.counts.get(topic, 0) + 1

    def _stamp(self, t: float) -> Any:
        ns = nanoseconds(t)
        return self._m.Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)

    def write(self, event: Event) -> None:
        """Add one event as its topic's message."""
        m = self._m
        if isinstance(event, PoseEvent):
            position = m.Vector3(x=event.x, y=event.y, z=0.0)
            half = event.theta / 2
            rotation = m.Quaternion(x=0.0, y=0.0, z=math.sin(half), w=math.cos(half))
            pose = m.Pose(position=position, orientation=rotation)
            stamp = self._stamp(event.t)
            self._proto(
                event.topic,
                event.t,
                m.PoseInFrame(timestamp=stamp, frame_id=TABLE_FRAME, pose=pose),
            )
            child = ROBOT_FRAME if event.topic == POSE else TRUTH_FRAME
            if event.topic in (POSE, TRUTH):
                self._proto(
                    TF,
                    event.t,
                    m.FrameTransform(
                        timestamp=stamp,
                        parent_frame_id=TABLE_FRAME,
                        child_frame_id=child,
                        translation=position,
                        rotation=rotation,
                    ),
                )
        elif isinstance(event, JointsEvent):
            joints = [
                m.JointState(name=name, position=float(p))
                for name, p in zip(event.names, event.positions, strict=True)
            ]
            self._proto(
                SERVOS, event.t, m.JointStates(timestamp=self._stamp(event.t), joints=joints)
            )
        elif isinstance(event, NoteEvent):
            level = {
                "debug": m.LogLevel.Debug,
                "info": m.LogLevel.Info,
                "warning": m.LogLevel.Warning,
                "error": m.LogLevel.Error,
            }[event.level]
            log = m.Log(
                timestamp=self._stamp(event.t), level=level, message=event.text, name=event.name
            )
            self._proto(LOG, event.t, log)
        elif isinstance(event, PathEvent):
            line = m.LinePrimitive(
                type=m.LinePrimitiveLineType.LineStrip,
                thickness=0.004,
                points=[m.Point3(x=x, y=y, z=0.0) for x, y in event.points],
                color=m.Color(r=0.24, g=0.47, b=0.9, a=1.0),
            )
            entity = m.SceneEntity(
                timestamp=self._stamp(event.t), frame_id=TABLE_FRAME, id="target", lines=[line]
            )
            self._proto(TARGET, event.t, m.SceneUpdate(entities=[entity]))
        elif isinstance(event, ImageEvent):
            image = m.CompressedImage(
                timestamp=self._stamp(event.t),
                frame_id=CAMERA_FRAME,
                data=event.jpeg,
                format="jpeg",
            )
            self._proto(CAMERA, event.t, image)
        else:
            self._json(event)

    def _json(self, event: DataEvent) -> None:
        name, schema = JSON_SCHEMAS[event.topic]
        channel = self._channel(
            event.topic, name, "jsonschema", json.dumps(schema).encode(), "json"
        )
        data = json.dumps(json_safe(event.data), separators=(",", ":"), allow_nan=False)
        self._add(event.topic, channel, event.t, data.encode())

    def flush(self) -> None:
        """Close the chunk under way and write everything out (not fsynced)."""
        self._writer.flush()  # type: ignore[no-untyped-call]

    def finish(self) -> None:
        """Write the last chunk and the summary: the file is complete."""
        self._writer.finish()  # type: ignore[no-untyped-call]
