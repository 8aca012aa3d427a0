"""Events as a ROS 2 bag (rosbag2, through ``rosbags``) with standard message types.

Poses are ``geometry_msgs/msg/PoseStamped`` in the table frame (and ``tf2_msgs/msg/TFMessage``
table -> robot on ``/tf``), servo commands ``sensor_msgs/msg/JointState``, log lines
``rcl_interfaces/msg/Log``, the JSON records ``std_msgs/msg/String`` holding the JSON text.
The bag uses the MCAP storage plugin (ROS 2's default since Iron) and the Jazzy type
definitions.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Literal

from hsagait.export.model import (
    CAMERA,
    CAMERA_FRAME,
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

POSE_STAMPED = "geometry_msgs/msg/PoseStamped"
TF_MESSAGE = "tf2_msgs/msg/TFMessage"
JOINT_STATE = "sensor_msgs/msg/JointState"
LOG_MESSAGE = "rcl_interfaces/msg/Log"
STRING = "std_msgs/msg/String"
PATH = "nav_msgs/msg/Path"
IMAGE = "sensor_msgs/msg/CompressedImage"
BAG_VERSION: Literal[8, 9] = 9
# rcl_interfaces/msg/Log levels
LEVELS = {"debug": 10, "info": 20, "warning": 30, "error": 40}


class BagEvents:
    """Writes events into a new rosbag2 folder at ``path``; ``close`` writes its metadata."""

    def __init__(self, path: Path) -> None:
        from rosbags.rosbag2 import StoragePlugin, Writer
        from rosbags.typesys import Stores, get_typestore

        self._store = get_typestore(Stores.ROS2_JAZZY)
        self._types = self._store.types
        self._writer = Writer(path, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP)
        self._writer.open()
        self._connections: dict[str, Any] = {}
        self.counts: dict[str, int] = {}

    def _write(self, topic: str, msgtype: str, t: float, message: Any) -> None:
        if topic not in self._connections:
            self._connections[topic] = self._writer.add_connection(
                topic, msgtype, typestore=self._store
            )
        data = self._store.serialize_cdr(message, msgtype)
        self._writer.write(self._connections[topic], nanoseconds(t), data)
        self.counts[topic] = self.counts.get(topic, 0) + 1

    def _header(self, t: float, frame: str) -> Any:
        ns = nanoseconds(t)
        stamp = self._types["builtin_interfaces/msg/Time"](
            sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000
        )
        return self._types["std_msgs/msg/Header"](stamp=stamp, frame_id=frame)

    def write(self, event: Event) -> None:
        """Add one event as its topic's message."""
        types = self._types
        if isinstance(event, PoseEvent):
            half = event.theta / 2
            position = types["geometry_msgs/msg/Point"](x=event.x, y=event.y, z=0.0)
            rotation = types["geometry_msgs/msg/Quaternion"](
                x=0.0, y=0.0, z=math.sin(half), w=math.cos(half)
            )
            pose = types["geometry_msgs/msg/Pose"](position=position, orientation=rotation)
            header = self._header(event.t, TABLE_FRAME)
            self._write(event.topic, POSE_STAMPED, event.t, types[POSE_STAMPED](header, pose))
            if event.topic in (POSE, TRUTH):
                child = ROBOT_FRAME if event.topic == POSE else TRUTH_FRAME
                translation = types["geometry_msgs/msg/Vector3"](x=event.x, y=event.y, z=0.0)
                transform = types["geometry_msgs/msg/TransformStamped"](
                    header=header,
                    child_frame_id=child,
                    transform=types["geometry_msgs/msg/Transform"](
                        translation=translation, rotation=rotation
                    ),
                )
                self._write(TF, TF_MESSAGE, event.t, types[TF_MESSAGE](transforms=[transform]))
        elif isinstance(event, JointsEvent):
            import numpy as np

            message = types[JOINT_STATE](
                header=self._header(event.t, ""),
                name=list(event.names),
                position=np.array(event.positions, dtype=np.float64),
                velocity=np.array([], dtype=np.float64),
                effort=np.array([], dtype=np.float64),
            )
            self._write(SERVOS, JOINT_STATE, event.t, message)
        elif isinstance(event, NoteEvent):
            ns = nanoseconds(event.t)
            stamp = types["builtin_interfaces/msg/Time"](
                sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000
            )
            message = types[LOG_MESSAGE](
                stamp=stamp,
                level=LEVELS[event.level],
                name=event.name,
                msg=event.text,
                file="",
                function="",
                line=0,
            )
            self._write(LOG, LOG_MESSAGE, event.t, message)
        elif isinstance(event, PathEvent):
            header = self._header(event.t, TABLE_FRAME)
            level = types["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)
            poses = [
                types[POSE_STAMPED](
                    header=header,
                    pose=types["geometry_msgs/msg/Pose"](
                        position=types["geometry_msgs/msg/Point"](x=x, y=y, z=0.0),
                        orientation=level,
                    ),
                )
                for x, y in event.points
            ]
            self._write(TARGET, PATH, event.t, types[PATH](header=header, poses=poses))
        elif isinstance(event, ImageEvent):
            import numpy as np

            image = types[IMAGE](
                header=self._header(event.t, CAMERA_FRAME),
                format="jpeg",
                data=np.frombuffer(event.jpeg, dtype=np.uint8),
            )
            self._write(CAMERA, IMAGE, event.t, image)
        else:
            self._json(event)

    def _json(self, event: DataEvent) -> None:
        text = json.dumps(json_safe(event.data), separators=(",", ":"), allow_nan=False)
        self._write(event.topic, STRING, event.t, self._types[STRING](data=text))

    def close(self) -> None:
        """Write the bag's metadata: the bag is complete."""
        self._writer.close()
