"""The sim rig's Robot, Clock, PoseSource and simulator controls: thin views on one
:class:`SimWorld`."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from hsagait.config import SimFault
from hsagait.errors import RigError, TagNotVisible
from hsagait.interfaces import NEUTRAL, Pose, check_states
from hsagait.sim.world import SimWorld


class SimRobot:
    """The simulated HSABot's servos. ``apply`` takes any 16-state vector in [0, 1]."""

    def __init__(self, world: SimWorld) -> None:
        self.world = world
        self.closed = False

    def apply(self, states: Sequence[float]) -> None:
        if self.closed:
            raise RigError("the simulated robot is closed; build a new rig")
        self.world.set_states(np.array(check_states(states)))

    def neutral(self) -> None:
        self.apply(NEUTRAL)

    def relax(self) -> None:
        if not self.closed:
            self.world.relax()

    def close(self) -> None:
        """Leave the legs neutral; safe to call twice."""
        if not self.closed:
            self.world.set_states(np.array(NEUTRAL))
            self.closed = True


class SimClock:
    """Physics time. ``sleep_until(t)`` advances the physics to ``t`` (paced if realtime)."""

    def __init__(self, world: SimWorld) -> None:
        self.world = world

    def now(self) -> float:
        return self.world.time

    def sleep_until(self, t: float) -> None:
        self.world.advance_to(t)


class GroundTruthPoses:
    """The body origin's true planar pose, stamped with physics time.

    ``overhead``: as the overhead camera would give it, i.e. :class:`TagNotVisible` while the
    robot has tipped over (its tag is then out of the camera's view); the poses of a rig
    with ``sim.pose: truth``. Without, always the pose (``rig.truth``)."""

    def __init__(self, world: SimWorld, *, overhead: bool = False) -> None:
        self.world = world
        self.overhead = overhead

    def pose(self) -> Pose:
        if self.overhead and self.world.tipped():
            tilt = math.degrees(math.acos(max(-1.0, min(1.0, self.world.upright()))))
            raise TagNotVisible(
                f"the simulated robot has tipped over (body tilted {tilt:.0f} deg); the "
                "overhead camera cannot see its tag"
            )
        x, y, theta = self.world.pose()
        return Pose(x=x, y=y, theta=theta, t=self.world.time)

    def close(self) -> None:
        """Nothing to release."""


class SimControls:
    """The simulator-only controls of a sim rig (:class:`~hsagait.rig.SimulatorControls`),
    plus the :class:`SimWorld` itself (MuJoCo model and data, robot parameters) for tests
    and benchmarks."""

    def __init__(self, world: SimWorld) -> None:
        self.world = world

    def age(self, hours: float) -> None:
        """Wear the robot as ``hours`` of typical walking would, without simulating them."""
        if not hours >= 0:
            raise RigError(f"age: hours {hours!r} must be a number >= 0")
        self.world.age(float(hours))

    def inject(self, faults: Sequence[SimFault]) -> None:
        """Damage the robot now: ``faults`` in place of those before (``()``: healthy)."""
        self.world.inject(faults)

    def place(self, xy: tuple[float, float], theta: float) -> None:
        self.world.place(xy, theta)

    def recenter(self, *, reset_heading: bool = False) -> None:
        self.world.recenter(reset_heading=reset_heading)

    @property
    def wear(self) -> np.ndarray:
        """Accumulated wear per servo (16,), in hours of typical walking."""
        return self.world.params.wear_hours.ravel().copy()
