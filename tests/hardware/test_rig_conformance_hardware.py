"""The shared rig conformance suite, run on the hardware rig's robot and clock.

The robot is the real :class:`ServoBus` on the virtual device and the clock the wall clock;
the pose source is a stand-in that reports a fixed pose with the clock's time (the camera
tracker has its own tests).
"""

from __future__ import annotations

import pytest

from hsagait.hardware.robot import ServoBus
from hsagait.rig import Pose, Rig, WallClock
from tests import test_rig_conformance as suite


class FixedPoses:
    def __init__(self, clock: WallClock) -> None:
        self.clock = clock

    def pose(self) -> Pose:
        return Pose(0.1, 0.2, 0.3, self.clock.now())


@pytest.fixture
def rig(device, config):
    clock = WallClock()
    bus = ServoBus.open(config, port=device.port)
    rig = Rig(robot=bus, poses=FixedPoses(clock), clock=clock, kind="hsabot", config=config)
    yield rig
    rig.close()
    assert device.current_outputs() == pytest.approx([1610.4] * 16, abs=0.5) or all(
        v is None for v in device.current_outputs()
    )


@pytest.mark.parametrize(
    "check",
    [getattr(suite, name) for name in dir(suite) if name.startswith("test_")],
    ids=lambda f: f.__name__,
)
def test_conformance(rig, check):
    check(rig)
