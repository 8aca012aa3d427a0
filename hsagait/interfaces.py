"""The contract behind which the physical world sits: three small interfaces and the pose.

Both the simulated and the hardware devices implement these (``tests/test_rig_conformance.py``
checks every implementation); the method code (player, evaluate, search, trace) knows only
them, bundled as a :class:`~hsagait.rig.Rig`.

- ``Robot.apply(states)`` sets all 16 servo states at once (floats in [0, 1], index 4L+i is
  servo i of leg L). ``relax()`` turns outputs off; ``neutral()`` sets every state to 0.5;
  ``close()`` leaves the robot safe (neutral or relaxed) and may be called twice.
- ``PoseSource.pose()`` returns a fresh planar :class:`Pose` of the robot in the table
  (origin-tag) frame, or raises :class:`~hsagait.errors.TagNotVisible`; ``close()`` releases
  its device and may be called twice.
- ``Clock.now()`` is seconds on the rig's time line; ``sleep_until(t)`` returns at ``t``
  (the simulator advances physics to ``t``; hardware sleeps on the monotonic clock).

This module sits below the devices (they implement it) and imports none of them; it sits below
the gait too, whose file steps :func:`check_states` checks like the robot's commands.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from numbers import Real
from typing import TYPE_CHECKING, Protocol, TypeVar, runtime_checkable

from hsagait.config import N_SERVOS
from hsagait.errors import RigError

if TYPE_CHECKING:
    import numpy as np

_Angle = TypeVar("_Angle", float, "np.ndarray")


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


def wrap_angle(angle: _Angle) -> _Angle:
    """Wrap an angle (or an array of them, element-wise) to [-pi, pi)."""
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
    def close(self) -> None: ...


@runtime_checkable
class Clock(Protocol):
    def now(self) -> float: ...
    def sleep_until(self, t: float) -> None: ...


StateFault = Callable[[int | None, str], Exception]


def servo_fault(error: Callable[[str], Exception]) -> StateFault:
    """The fault maker of :func:`check_states` that raises ``error`` naming the servo."""
    return lambda servo, problem: error(problem if servo is None else f"servo {servo}: {problem}")


_rig_fault = servo_fault(RigError)


def check_states(states: Sequence[float], fault: StateFault = _rig_fault) -> list[float]:
    """The one check of 16 servo states, a robot command or a gait file's step: 16 numbers in
    [0, 1], returned as floats. ``fault(servo, problem)`` makes the error (``servo`` None
    when the count is wrong); by default a RigError ``servo 3: state 1.2 is outside [0, 1]``."""
    if len(states) != N_SERVOS:
        raise fault(None, f"expected {N_SERVOS} servo states, got {len(states)}")
    out: list[float] = []
    for i, state in enumerate(states):
        if isinstance(state, bool) or not isinstance(state, Real) or math.isnan(state):
            raise fault(i, f"expected a number, got {state!r}")
        if not 0.0 <= state <= 1.0:
            raise fault(i, f"state {state:g} is outside [0, 1]")
        out.append(float(state))
    return out


NEUTRAL = (0.5,) * N_SERVOS
