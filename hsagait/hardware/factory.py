"""The hardware rig: the servo bus, the wall clock and the overhead-camera tracker."""

from __future__ import annotations

from hsagait.config import RobotConfig
from hsagait.errors import RigError
from hsagait.hardware.robot import ServoBus
from hsagait.rig import Rig, WallClock


def make_hardware_rig(config: RobotConfig, *, port: str | None = None) -> Rig:
    """Open the servo bus first, then the camera; if the camera fails the servos are parked."""
    robot = ServoBus.open(config, port=port)
    try:
        try:
            from hsagait.tracking import open_camera_tracker
        except ImportError as exc:
            raise RigError(
                f"the camera tracker is not available ({exc}); reinstall hsagait"
            ) from None
        poses = open_camera_tracker(config)
    except BaseException:
        robot.close()
        raise
    return Rig(robot=robot, poses=poses, clock=WallClock(), kind="hsabot", config=config)
