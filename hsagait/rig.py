"""The rig: the three interfaces behind which the physical world sits, and the factory.

Contract (both the simulated and the hardware rig honour it; ``tests/test_rig_conformance.py``
checks every implementation):

- ``Robot.apply(states)`` sets all 16 servo states at once (floats in [0, 1], index 4L+i is
  servo i of leg L). ``relax()`` turns outputs off; ``neutral()`` sets every state to 0.5;
  ``close()`` leaves the robot safe (neutral or relaxed) and may be called twice.
- ``PoseSource.pose()`` returns a fresh planar :class:`Pose` of the robot in the table
  (origin-tag) frame, or raises :class:`~hsagait.errors.TagNotVisible`.
- ``Clock.now()`` is seconds on the rig's time line; ``sleep_until(t)`` returns at ``t``
  (the simulator advances physics to ``t``; hardware sleeps on the monotonic clock).

The method (player, evaluate, search, trace) knows only these; the factory knows the kinds.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

from hsagait.config import N_SERVOS, RobotConfig
from hsagait.errors import RigError


@dataclass(frozen=True)
class Pose:
    """Planar pose in the table frame: metres, radians (CCW), seconds; quality in [0, 1]."""

    x: float
    y: float
    theta: float
    t: float
    quality: float = 1.0

    def relative_to(self, start: Pose) -> tuple[float, float, float]:
        """Displacement from ``start`` to ``self`` in ``start``'s body frame (dx, dy, dtheta)."""
        dx, dy = self.x - start.x, self.y - start.y
        c, s = math.cos(start.theta), math.sin(start.theta)
        return (c * dx + s * dy, -s * dx + c * dy, wrap_angle(self.theta - start.theta))


def wrap_angle(angle: float) -> float:
    """Wrap an angle to [-pi, pi)."""
    return (angle + math.pi) % (2 * math.pi) - math.pi


@runtime_checkable
class Robot(Protocol):
    def apply(self, states: Sequence[float]) -> None: ...
    def neutral(self) -> None: ...
    def relax(self) -> None: ...
    def close(self) -> None: ...


@runtime_checkable
class PoseSource(Protocol):
    def pose(self) -> Pose: ...


@runtime_checkable
class Clock(Protocol):
    def now(self) -> float: ...
    def sleep_until(self, t: float) -> None: ...


class WallClock:
    """Monotonic wall clock for hardware."""

    def now(self) -> float:
        return time.monotonic()

    def sleep_until(self, t: float) -> None:
        while True:
            remaining = t - time.monotonic()
            if remaining <= 0:
                return
            time.sleep(min(remaining, 0.05))


def check_states(states: Sequence[float]) -> list[float]:
    """Validate a 16-state vector; return it as floats."""
    if len(states) != N_SERVOS:
        raise RigError(f"expected {N_SERVOS} servo states, got {len(states)}")
    out = [float(s) for s in states]
    for i, s in enumerate(out):
        if not 0.0 <= s <= 1.0 or math.isnan(s):
            raise RigError(f"servo {i}: state {s:g} is outside [0, 1]")
    return out


NEUTRAL = (0.5,) * N_SERVOS


@dataclass
class Rig:
    """A robot, a pose source and a clock that belong together. Use as a context manager."""

    robot: Robot
    poses: PoseSource
    clock: Clock
    kind: str
    config: RobotConfig
    # Simulator hook for the search's workspace recovery; None on hardware (the user moves it).
    recenter: Any = None
    # Ground-truth pose source where one exists (the simulator); for tests and benchmarks.
    truth: PoseSource | None = None
    extras: dict[str, Any] = field(default_factory=dict)

    def close(self) -> None:
        """Leave the robot safe and release devices; safe to call twice."""
        self.robot.close()
        closer = getattr(self.poses, "close", None)
        if callable(closer):
            closer()

    def __enter__(self) -> Rig:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def make_rig(config: RobotConfig) -> Rig:
    """Build the rig the config asks for (``robot: sim`` or ``robot: hsabot``)."""
    if config.robot == "sim":
        from hsagait.sim import make_sim_rig

        rig = make_sim_rig(config)
        if config.sim.pose == "tracker" and rig.truth is not None:
            # The simulator measures like the lab: rendered camera frames through the tracker.
            from hsagait.sim.camera import SimCamera
            from hsagait.tracking import make_tracked_pose_source

            camera = SimCamera(config, rig.truth, rig.clock)
            rig.poses = make_tracked_pose_source(camera, config)
            rig.extras["camera"] = camera
        return rig
    if config.robot == "hsabot":
        from hsagait.hardware import make_hardware_rig

        return make_hardware_rig(config)
    raise RigError(f"unknown robot '{config.robot}'; allowed: 'sim' or 'hsabot'")
