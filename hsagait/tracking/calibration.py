"""Camera calibration from a ChArUco board (OpenCV >= 4.7 API) and the tag check.

``CharucoBoard`` + ``CharucoDetector.detectBoard`` find the board's chessboard corners in
each view, ``CharucoBoard.matchImagePoints`` pairs them with the board's 3-D points, and
``cv2.calibrateCamera`` solves for the intrinsics and distortion. The result is merged into
the user's robot config (other fields kept; written atomically).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hsagait.config import RobotConfig, config_section, read_config_file, write_config_file
from hsagait.errors import TrackingError
from hsagait.tracking.frames import FrameLike
from hsagait.tracking.geometry import TableFrame
from hsagait.tracking.tracker import Tracker

MIN_CORNERS = 8  # board corners a view needs to count
DICTIONARIES = ("DICT_4X4_50", "DICT_5X5_100", "DICT_6X6_250", "DICT_APRILTAG_36h11")


@dataclass(frozen=True)
class BoardSpec:
    """A ChArUco board: squares across and down, square and marker side (m), dictionary."""

    columns: int = 7
    rows: int = 5
    square: float = 0.035
    marker: float = 0.026
    dictionary: str = "DICT_5X5_100"

    def __post_init__(self) -> None:
        if self.columns < 3 or self.rows < 3:
            raise TrackingError(
                f"board: {self.columns}x{self.rows} squares is too small; use at least 3x3"
            )
        if not 0 < self.marker < self.square:
            raise TrackingError(
                f"board: marker side {self.marker:g} m must be between 0 and the square "
                f"side {self.square:g} m"
            )
        if self.dictionary not in DICTIONARIES:
            raise TrackingError(
                f"board: unknown dictionary '{self.dictionary}'; allowed: {', '.join(DICTIONARIES)}"
            )

    def board(self) -> Any:
        import cv2

        dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, self.dictionary))
        return cv2.aruco.CharucoBoard(
            (self.columns, self.rows), self.square, self.marker, dictionary
        )


def board_image(spec: BoardSpec, dpi: float = 300.0, margin: float = 0.01) -> np.ndarray:
    """A printable image of the board at ``dpi`` with a white ``margin`` (m) around it."""
    px_per_m = dpi / 0.0254
    width = round((spec.columns * spec.square + 2 * margin) * px_per_m)
    height = round((spec.rows * spec.square + 2 * margin) * px_per_m)
    return spec.board().generateImage((width, height), None, round(margin * px_per_m), 1)


@dataclass(frozen=True)
class Calibration:
    """Intrinsics found by :func:`calibrate` and how well they fit."""

    matrix: np.ndarray
    distortion: np.ndarray
    rms: float  # px, reprojection error over all used corners
    views: int
    corners: int
    size: tuple[int, int]  # width, height

    @property
    def fx(self) -> float:
        return float(self.matrix[0, 0])

    @property
    def fy(self) -> float:
        return float(self.matrix[1, 1])

    @property
    def cx(self) -> float:
        return float(self.matrix[0, 2])

    @property
    def cy(self) -> float:
        return float(self.matrix[1, 2])


def find_board(image: np.ndarray, spec: BoardSpec, detector: Any = None) -> tuple[Any, Any] | None:
    """Board corners in one view as (object points, image points), or None if too few."""
    import cv2

    detector = detector or cv2.aruco.CharucoDetector(spec.board())
    corners, ids, _, _ = detector.detectBoard(image)
    if corners is None or ids is None or len(ids) < MIN_CORNERS:
        return None
    obj, img = spec.board().matchImagePoints(corners, ids)
    if obj is None or len(obj) < MIN_CORNERS:
        return None
    return obj.astype(np.float32), img.astype(np.float32)


def calibrate(images: Iterable[np.ndarray], spec: BoardSpec, *, min_views: int = 6) -> Calibration:
    """Calibrate from views of the board; too few usable views is an error."""
    import cv2

    detector = cv2.aruco.CharucoDetector(spec.board())
    objects, points = [], []
    size: tuple[int, int] | None = None
    total = 0
    for image in images:
        total += 1
        h, w = image.shape[:2]
        if size is None:
            size = (w, h)
        elif size != (w, h):
            raise TrackingError(
                f"calibration views differ in size: {size[0]}x{size[1]} and {w}x{h}; "
                f"use one camera mode for all views"
            )
        found = find_board(image, spec, detector)
        if found is not None:
            objects.append(found[0])
            points.append(found[1])
    if len(objects) < min_views or size is None:
        raise TrackingError(
            f"too few board views: {len(objects)} of {total} images show at least "
            f"{MIN_CORNERS} corners of the {spec.columns}x{spec.rows} {spec.dictionary} board, "
            f"need {min_views}; show the whole board at several angles and distances"
        )
    rms, matrix, distortion, _, _ = cv2.calibrateCamera(objects, points, size, None, None)
    return Calibration(
        matrix=matrix,
        distortion=distortion.ravel()[:5],
        rms=float(rms),
        views=len(objects),
        corners=int(sum(len(p) for p in points)),
        size=size,
    )


def write_calibration(path: Path, result: Calibration) -> dict[str, Any]:
    """Merge the intrinsics into the robot config at ``path`` (created if missing), atomically."""
    path = Path(path)
    data = read_config_file(path, missing_ok=True)
    camera = config_section(path, data, "camera")
    camera.update(
        {
            "width": int(result.size[0]),
            "height": int(result.size[1]),
            "fx": round(result.fx, 3),
            "fy": round(result.fy, 3),
            "cx": round(result.cx, 3),
            "cy": round(result.cy, 3),
            "distortion": [round(float(v), 6) for v in result.distortion],
        }
    )
    data["camera"] = camera
    write_config_file(path, data)
    return data


@dataclass
class TagReport:
    """What ``hsagait calibrate tags`` found over a few frames."""

    frames: int
    seen: dict[str, int]  # role -> frames in which it was seen
    other_ids: list[int]
    origin_side_px: float | None = None
    robot_size: float | None = None  # m, measured on its plane
    camera_position: tuple[float, float, float] | None = None  # m, in the table frame
    table_yaw: float | None = None  # rad, table x axis relative to image x
    tilt: tuple[float, float] | None = None  # rad, from the origin tag's homography
    pose: tuple[float, float, float] | None = None
    problems: list[str] = field(default_factory=list)


def check_tags(frames: Iterable[FrameLike], config: RobotConfig) -> TagReport:
    """Run the tracker over ``frames``; measure both tags, the table frame and the tilt."""
    tracker = Tracker(config)
    tags = config.tags
    seen = {"origin": 0, "robot": 0}
    others: set[int] = set()
    origin_pts: list[np.ndarray] = []
    robot_sizes: list[float] = []
    sides: list[float] = []
    last = None
    n = 0
    for frame in frames:
        n += 1
        result = tracker.process(frame)
        for role in seen:
            if role not in result.missing:
                seen[role] += 1
        others |= {s.tag_id for s in result.sightings} - {tags.origin_id, tags.robot_id}
        if result.origin is not None:
            origin_pts.append(tracker.corners(frame.image, result.origin)[0])
            sides.append(result.origin.side_px)
        if result.robot is not None and result.table is not None:
            on_plane = result.table.intersect(
                tracker.corners(frame.image, result.robot)[0], tags.robot_height
            )
            edges = np.linalg.norm(on_plane - np.roll(on_plane, 1, axis=0), axis=1)
            robot_sizes.append(float(np.mean(edges)))
        if result.pose is not None:
            last = result
    report = TagReport(frames=n, seen=seen, other_ids=sorted(others))
    if origin_pts:
        mean = np.mean(origin_pts, axis=0)
        table = TableFrame.from_origin(mean, tags.origin_size, config.camera.tilt)
        measured = TableFrame.from_origin_homography(mean, tags.origin_size)
        report.origin_side_px = float(np.mean(sides))
        pos = table.camera_position
        report.camera_position = (float(pos[0]), float(pos[1]), float(pos[2]))
        x_axis = table.rotation[:, 0]
        report.table_yaw = math.atan2(float(x_axis[1]), float(x_axis[0]))
        report.tilt = measured.tilt
    if robot_sizes:
        report.robot_size = float(np.median(robot_sizes))
        if abs(report.robot_size - tags.robot_size) > 0.02 * tags.robot_size:
            report.problems.append(
                f"robot tag measures {1000 * report.robot_size:.1f} mm, config says "
                f"tags.robot_size = {1000 * tags.robot_size:g} mm: check tags.robot_size, "
                f"tags.origin_size (sets the scale) and tags.robot_height"
            )
    if last is not None and last.pose is not None:
        report.pose = (last.pose.x, last.pose.y, last.pose.theta)
    for role, count in seen.items():
        if count == 0:
            tag_id = tags.origin_id if role == "origin" else tags.robot_id
            hint = f"; tags seen: {', '.join(map(str, report.other_ids))}" if others else ""
            report.problems.append(
                f"{role} tag (id {tag_id}, {tags.family}) never seen in {n} frames{hint}"
            )
    return report
