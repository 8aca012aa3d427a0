"""The rig: a robot, a pose source and a clock that belong together, plus what else a caller
may ask of them as typed, optional capabilities.

The method code (player, evaluate, search, trace, measure) takes a :class:`Rig` and never asks
which kind it is: where the simulator and the lab differ, the rig carries a capability
(``recenter``, ``replays_on_resume``, ``truth``, ``sim``) that is present or ``None``.
Rigs are built by :mod:`hsagait.factory`, the only module that knows the kinds. A rig is
immutable; to change a part (a test's pose source, say) wrap it with :meth:`Rig.with_`.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Protocol

from hsagait.config import RobotConfig, SimFault
from hsagait.interfaces import Clock, PoseSource, Robot


@dataclass(frozen=True)
class RigIdentity:
    """Which robot a rig drives, as search logs record it: the kind (``robot:`` in the config),
    the simulator seed (``None`` on hardware) and a phrase for messages."""

    robot: str
    seed: int | None
    description: str


class SimulatorControls(Protocol):
    """What only a simulated robot offers: wear it, damage it, set it down, carry it back."""

    def age(self, hours: float) -> None:
        """Wear the robot as ``hours`` of walking would, without simulating them."""
        ...

    def inject(self, faults: Sequence[SimFault]) -> None:
        """Put ``faults`` in effect now, in place of those before (docs/simulator.md)."""
        ...

    def place(self, xy: tuple[float, float], theta: float) -> None:
        """Set the robot down at ``xy`` (table frame, m) with heading ``theta``; let it settle."""
        ...

    def recenter(self, *, reset_heading: bool = False) -> None:
        """Carry the robot back to the workspace centre at neutral."""
        ...


@dataclass(frozen=True)
class Rig:
    """A robot, a pose source and a clock that belong together. Use as a context manager.

    Capabilities (``None`` / ``False`` where the rig lacks them):

    - ``recenter``: carries the robot back to the cage centre by itself (the simulator);
      on hardware the user does it when prompted.
    - ``replays_on_resume``: the rig starts in the same state every time it is built from
      the same config, so a resumed search can re-play the logged evaluations to bring the
      robot back to where it was (the simulator's pose, wear and noise).
    - ``truth``: a ground-truth pose source (the simulator), for logs, tests and benchmarks;
      the method never steers by it.
    - ``sim``: the simulator's own controls (ageing, placement), for tests, benchmarks and
      ageing a robot before a trace.
    """

    robot: Robot
    poses: PoseSource
    clock: Clock
    config: RobotConfig
    identity: RigIdentity
    recenter: Callable[[], None] | None = None
    replays_on_resume: bool = False
    truth: PoseSource | None = None
    sim: SimulatorControls | None = None

    @property
    def label(self) -> str:
        """The rig kind, for messages ('sim', 'hsabot'); never branch on it."""
        return self.identity.robot

    def with_(self, **changes: object) -> Rig:
        """A rig sharing these devices with some parts replaced (a wrapper; closing either
        closes the shared devices once)."""
        return replace(self, **changes)  # type: ignore[arg-type]

    def close(self) -> None:
        """Leave the robot safe and release devices; safe to call twice."""
        try:
            self.robot.close()
        finally:
            self.poses.close()
            if self.truth is not None and self.truth is not self.poses:
                self.truth.close()

    def __enter__(self) -> Rig:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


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
