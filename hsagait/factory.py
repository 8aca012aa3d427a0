"""Building rigs: the one module that knows the kinds (``robot: sim`` or ``robot: hsabot``).

It sits above the devices (:mod:`hsagait.sim`, :mod:`hsagait.hardware`,
:mod:`hsagait.tracking`), which know nothing of each other, and wires them: the simulated
camera to the tracker, the serial robot to the camera tracker and the wall clock. Heavy
imports (MuJoCo, pyserial, OpenCV) happen only when a rig of that kind is built.

A new kind of rig plugs in here: a branch in :func:`rig_identity` and :func:`make_rig`, the
conformance suite in ``tests/test_rig_conformance.py`` run on it, and its capabilities set on
the :class:`~hsagait.rig.Rig` it returns.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from hsagait.config import ROBOT_KINDS, RobotConfig
from hsagait.errors import RigError, choices, did_you_mean
from hsagait.rig import Rig, RigIdentity, WallClock

if TYPE_CHECKING:
    from hsagait.sim.camera import SimCamera
    from hsagait.tracking.frames import FrameSource


def _unknown(robot: str) -> RigError:
    return RigError(
        f"robot: unknown robot '{robot}'{did_you_mean(robot, ROBOT_KINDS)}; "
        f"allowed: {choices(ROBOT_KINDS)}"
    )


def rig_identity(config: RobotConfig) -> RigIdentity:
    """Which robot ``config`` drives (what a search log records), without opening anything."""
    if config.robot == "sim":
        seed = config.sim.seed
        return RigIdentity("sim", seed, f"the simulated HSABot (seed {seed})")
    if config.robot == "hsabot":
        return RigIdentity("hsabot", None, f"the HSABot (serial port {config.serial.port})")
    raise _unknown(config.robot)


def make_rig(config: RobotConfig) -> Rig:
    """Build the rig the config asks for (``robot: sim`` or ``robot: hsabot``)."""
    if config.robot == "sim":
        # The simulator measures like the lab (rendered frames through the tracker) unless
        # `sim.pose: truth` asks for the ground truth.
        return make_sim_rig(config, tracked=config.sim.pose == "tracker")
    if config.robot == "hsabot":
        return make_hardware_rig(config)
    raise _unknown(config.robot)


def make_sim_rig(config: RobotConfig, *, tracked: bool = False) -> Rig:
    """A rig on a fresh simulated robot at the workspace centre, heading 0, legs neutral.

    Poses are the ground truth, or with ``tracked`` the rendered overhead camera read by the
    AprilTag tracker; either way none while the robot has tipped over (the tag is out of the
    camera's view: the workspace guard's lost-tag pause, whose recenter sets it back on its
    feet). ``rig.truth`` is always the ground truth, ``rig.sim`` the simulator's controls
    (``rig.sim.world`` the :class:`~hsagait.sim.world.SimWorld`).
    """
    from hsagait.sim.robot import GroundTruthPoses, SimClock, SimControls, SimRobot
    from hsagait.sim.world import SimWorld

    world = SimWorld(config)
    truth = GroundTruthPoses(world)
    clock = SimClock(world)
    if tracked:
        from hsagait.sim.camera import SimCamera
        from hsagait.tracking import TrackedPoseSource

        # The tracker reads the rendered frames knowing the simulated camera's own lens.
        poses: GroundTruthPoses | TrackedPoseSource = TrackedPoseSource(
            SimCamera(config, truth, clock, hidden=world.tipped), config.with_sim_camera()
        )
    else:
        poses = GroundTruthPoses(world, overhead=True)  # no pose while the robot has tipped
    return Rig(
        robot=SimRobot(world),
        poses=poses,
        clock=clock,
        config=config,
        identity=rig_identity(config),
        recenter=world.recenter,
        replays_on_resume=True,
        truth=truth,
        sim=SimControls(world),
    )


def make_hardware_rig(config: RobotConfig, *, port: str | None = None) -> Rig:
    """The serial robot first, then the camera; if the camera fails the servos are parked."""
    from hsagait.hardware.robot import SerialRobot

    robot = SerialRobot.open(config, port=port)
    try:
        from hsagait.tracking import open_camera_tracker

        poses = open_camera_tracker(config)
    except BaseException:
        robot.close()
        raise
    return Rig(
        robot=robot,
        poses=poses,
        clock=WallClock(),
        config=config,
        identity=rig_identity(config),
    )


SIMULATED_SOURCE = "sim"  # frames from the simulated overhead camera
CONFIGURED_CAMERA = "camera"  # frames from camera.device


def is_simulated_source(source: str) -> bool:
    """True for the frame source name that means the simulated camera."""
    return source == SIMULATED_SOURCE


def frames_config(config: RobotConfig, source: str) -> RobotConfig:
    """The config to track ``source``'s frames with: for 'sim' its ``camera`` is the simulated
    camera (``sim.camera``, known exactly), for any other source the configured camera."""
    return config.with_sim_camera() if is_simulated_source(source) else config


def open_frames(
    config: RobotConfig,
    source: str,
    *,
    camera_hint: str | None = None,
    any_size: bool = False,
) -> FrameSource:
    """Frames from ``source``: 'camera' (``camera.device``; a missing camera's error ends with
    ``camera_hint``), a camera index or /dev path, a video file, an image folder, or 'sim'
    (the simulated overhead camera on a fresh robot at the cage centre). Video and image
    frames must be ``camera.width`` x ``camera.height`` unless ``any_size`` (calibration,
    which measures the size)."""
    from hsagait.tracking.frames import (
        CAMERA_DEVICE_HINT,
        open_configured_camera,
        open_frame_source,
    )

    if is_simulated_source(source):
        return open_sim_camera(config)
    if source == CONFIGURED_CAMERA:
        return open_configured_camera(
            config.camera, hint=camera_hint or CAMERA_DEVICE_HINT, any_size=any_size
        )
    # Its error names the device tried.
    return open_frame_source(source, config.camera, any_size=any_size)


def open_sim_camera(config: RobotConfig) -> SimCamera:
    """The rendered overhead camera on a fresh simulated robot standing at the cage centre
    (the frame source of ``hsagait track`` from the simulator)."""
    from hsagait.sim.camera import SimCamera
    from hsagait.sim.robot import GroundTruthPoses, SimClock
    from hsagait.sim.world import SimWorld

    world = SimWorld(config)
    return SimCamera(config, GroundTruthPoses(world), SimClock(world), hidden=world.tipped)
