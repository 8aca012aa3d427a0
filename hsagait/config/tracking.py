"""The settings hsagait/tracking reads: the lab's overhead camera and the AprilTags.

(They live here, not in hsagait/tracking, because the config layer sits below the devices:
the method layers read the config but may not import a device package.)
"""

from __future__ import annotations

import math
import typing
from typing import Annotated, Any, Literal

from pydantic import AfterValidator, Field, field_validator, model_validator
from pydantic.dataclasses import dataclass

from hsagait.config.validation import SECTION, Number, Pair, Positive, Whole, invalid, show

# The calibrated intrinsics of a camera: all five come from `hsagait calibrate camera` together.
INTRINSICS = ("fx", "fy", "cx", "cy", "distortion")
MAX_TILT = 0.35  # rad (about 20 degrees) of mount tilt that hsagait accepts
TagFamily = Literal["tag36h11", "tag25h9", "tag16h5", "tagStandard41h12", "tagCircle21h7"]
TAG_FAMILIES: tuple[str, ...] = typing.get_args(TagFamily)


def _radians(value: float) -> float:
    """A tilt angle within +-MAX_TILT; the error says radians (and converts a likely degree).
    Hand-written for that message: a Field bound would only say the range."""
    if abs(value) > MAX_TILT:
        hint = (
            f"; was it meant in degrees? {value:g} deg is {math.radians(value):.4f} rad"
            if abs(value) <= 20
            else ""
        )
        raise invalid(
            f"value {value:g} rad is outside [{-MAX_TILT:g}, {MAX_TILT:g}] rad "
            f"(about +-{math.degrees(MAX_TILT):.0f} deg); the tilt is in radians{hint}"
        )
    return value


def _coefficients(values: tuple[float, ...]) -> tuple[float, ...]:
    # Hand-written: a set of allowed lengths is no Field constraint.
    if len(values) not in (4, 5, 8, 12, 14):
        raise invalid(f"expected 4, 5, 8, 12 or 14 coefficients, got {len(values)}")
    return values


Angle = Annotated[Number, AfterValidator(_radians)]
Tilt = tuple[Angle, Angle]  # rad, about camera x then y; see CameraConfig
Distortion = Annotated[tuple[Number, ...], AfterValidator(_coefficients)]
Size = Annotated[Whole, Field(ge=16)]


@dataclass(frozen=True, config=SECTION)
class CameraConfig:
    """The overhead camera the tracker reads: the device, the mode asked of it, its lens, tilt.

    ``fx``, ``fy``, ``cx``, ``cy`` (px) and ``distortion`` (OpenCV's k1, k2, p1, p2[, k3, ...])
    are this camera's calibrated intrinsics. They come together from
    ``hsagait calibrate camera`` and are all None until then (:attr:`calibrated`): the
    tracker refuses an uncalibrated camera rather than assume some other lens.

    ``tilt`` (rad, both components) is how far the camera is turned from looking straight
    down, as a turn about the camera's own x axis (image right), then its y axis (image
    down). Sign: ``tilt[0] > 0`` shifts the view towards the bottom edge of the image (the
    point straight below the camera appears above the image centre, ``fx * tan(tilt[0])``
    px up); ``tilt[1] > 0`` shifts it towards the left edge (that point appears right of the
    centre). ``hsagait calibrate tags`` reports a measured tilt in this convention.

    A copy describing the simulated camera (device "sim", always calibrated) comes
    from :meth:`RobotConfig.with_sim_camera`.
    """

    device: str | int
    width: Size
    height: Size
    fps: Positive
    max_frame_age: Positive
    fx: Positive | None
    fy: Positive | None
    cx: Number | None
    cy: Number | None
    distortion: Distortion | None
    tilt: Tilt

    @property
    def calibrated(self) -> bool:
        """Whether the intrinsics are set (the loader allows all five or none)."""
        return all(getattr(self, key) is not None for key in INTRINSICS)

    @model_validator(mode="before")
    @classmethod
    def _moved(cls, data: Any) -> Any:
        # Hand-written: a removed key gets where it went, not just "unknown field".
        if isinstance(data, dict) and "mount_height" in data:
            raise invalid(
                "moved to sim.camera.mount_height: it places the simulated camera (the tracker "
                "measures a real camera's height from the origin tag); move or delete it",
                "mount_height",
            )
        return data

    @field_validator("device", mode="before")
    @classmethod
    def _device(cls, value: Any) -> Any:
        # A union's errors would name each member; one message says what a device is.
        if isinstance(value, bool) or not isinstance(value, (int, str)):
            raise invalid(f"expected a camera index or path, got {show(value)}")
        return value

    @model_validator(mode="after")
    def _intrinsics_together(self) -> CameraConfig:
        # Hand-written: a rule across five fields.
        given = [k for k in INTRINSICS if getattr(self, k) is not None]
        if given and len(given) < len(INTRINSICS):
            missing = [k for k in INTRINSICS if getattr(self, k) is None]
            raise invalid(
                f"not set while {', '.join(f'camera.{k}' for k in given)} "
                f"{'is' if len(given) == 1 else 'are'}: the intrinsics belong together; set all "
                f"of {', '.join(INTRINSICS)} (`hsagait calibrate camera` writes them) or none",
                missing[0],
            )
        return self


@dataclass(frozen=True, config=SECTION)
class TagsConfig:
    family: TagFamily
    origin_id: Annotated[Whole, Field(ge=0)]
    origin_size: Positive
    robot_id: Annotated[Whole, Field(ge=0)]
    robot_size: Positive
    robot_height: Annotated[Number, Field(ge=0.0, le=1.0)]
    robot_offset: Pair
    decimate: Annotated[Number, Field(ge=1.0, le=8.0)]
    threads: Annotated[Whole, Field(ge=1, le=64)]
    frames_per_measurement: Annotated[Whole, Field(ge=1, le=100)]
    lost_tag_timeout: Annotated[Number, Field(ge=0.0)]
    max_blur: Annotated[Number, Field(ge=0.3, le=10.0)]  # px, Gaussian sigma beyond which a
    # frame is refused
    origin_hold: Annotated[Number, Field(ge=0.0, le=600.0)]  # s the table frame is kept while
    # the origin tag is unseen

    @model_validator(mode="after")
    def _distinct_ids(self) -> TagsConfig:
        # Hand-written: a rule across two fields.
        if self.origin_id == self.robot_id:
            raise invalid(
                f"value {self.robot_id} equals tags.origin_id; the two tags need distinct ids",
                "robot_id",
            )
        return self
