"""The settings hsagait/sim reads: the simulator, its servo model and its overhead camera.

(They live here, not in hsagait/sim, because the config layer sits below the devices: the
method layers read the config but may not import a device package.)
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field
from pydantic.dataclasses import dataclass

from hsagait.config.tracking import Distortion, Tilt
from hsagait.config.validation import SECTION, Flag, Number, Positive, Whole

MAX_SEED = 1_000_000
SERVO_MODELS = ("datasheet", "lag")
SERVO_VOLTAGE_RANGE = (4.8, 6.0)  # V: the Power HD 1440A datasheet's two operating points
Image = Annotated[Whole, Field(ge=16, le=8192)]
Seconds = Annotated[Number, Field(ge=1e-3, le=10.0)]


@dataclass(frozen=True, config=SECTION)
class SimCameraConfig:
    """The simulated overhead camera's own lens and mount (``sim.camera``).

    It renders ``width`` x ``height`` frames at ``fps`` through the pinhole ``fx``, ``fy``,
    ``cx``, ``cy`` with ``distortion``, hanging ``mount_height`` (m) above the cage centre,
    turned by ``tilt`` (rad, the convention of :class:`CameraConfig`). The tracker reading its
    frames assumes exactly this camera (:meth:`RobotConfig.with_sim_camera`); a real
    camera's config never inherits it.
    """

    width: Image
    height: Image
    fps: Annotated[Number, Field(ge=0.1, le=1000.0)]
    fx: Positive
    fy: Positive
    cx: Number
    cy: Number
    distortion: Distortion
    tilt: Tilt
    mount_height: Annotated[Number, Field(ge=0.2, le=10.0)]


@dataclass(frozen=True, config=SECTION)
class ServoConfig:
    """``sim.servo``: how the simulated servos move (see hsagait/sim/servo.py)."""

    model: Literal["datasheet", "lag"] = "datasheet"  # datasheet (slew and torque limited) or
    # lag (first-order lag)
    voltage: Annotated[Number, Field(ge=SERVO_VOLTAGE_RANGE[0], le=SERVO_VOLTAGE_RANGE[1])] = 4.8
    speed_s_per_60deg: Seconds | None = None  # s per 60° at no load; None: datasheet at voltage
    stall_torque: Seconds | None = None  # N·m (same range); None: datasheet at voltage
    time_constant: Seconds = 0.02  # s, lag model


@dataclass(frozen=True, config=SECTION)
class SimConfig:
    seed: Annotated[Whole, Field(ge=0, le=MAX_SEED)]
    variation: Annotated[Number, Field(ge=0.0, le=0.9)]
    wear_rate: Annotated[Number, Field(ge=0.0, le=1e6)]
    fast_wear: Flag
    noise: Annotated[Number, Field(ge=0.0, le=100.0)]
    tether: Flag
    realtime: Flag
    pose: Literal["tracker", "truth"]
    camera: SimCameraConfig
    servo: ServoConfig
