"""The virtual HSABot (``hsagait virtual``): the hardware path end to end with no board.

The firmware core's host build on a pty drives the MuJoCo robot through a wiring file; the
rendered overhead camera is served as an MJPEG stream on 127.0.0.1. Every lab command then
runs against it unchanged, through the real serial driver, frame-grab thread and tracker.
It knows the simulator and the hardware's host build, so it sits beside the rig factory,
above the devices (docs/hardware.md, "Try your session on the virtual robot first").
"""

from __future__ import annotations

from hsagait.virtual.robot import (
    DEFAULT_CAMERA_PORT,
    Event,
    Faults,
    LegReport,
    VirtualRobot,
    default_link,
    describe_wiring,
    parse_faults,
    runtime_dir,
)
from hsagait.virtual.wiring import (
    Wiring,
    default_wiring,
    load_wiring,
    parse_channel_pair,
    parse_servo,
)

__all__ = [
    "DEFAULT_CAMERA_PORT",
    "Event",
    "Faults",
    "LegReport",
    "VirtualRobot",
    "Wiring",
    "default_link",
    "default_wiring",
    "describe_wiring",
    "load_wiring",
    "parse_channel_pair",
    "parse_faults",
    "parse_servo",
    "runtime_dir",
]
