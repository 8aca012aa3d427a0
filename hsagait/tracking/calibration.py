"""Camera calibration from a ChArUco board (OpenCV >= 4.7 API) and the tag check.

``CharucoBoard`` + ``CharucoDetector.detectBoard`` find the board's chessboard corners in
each view, ``CharucoBoard.matchImagePoints`` pairs them with the board's 3-D points, and
``cv2.calibrateCamera`` solves for the intrinsics and distortion. The result is merged into
the user's robot config (other fields kept; written atomically).

The tag check (:func:`check_tags`) also estimates the mount tilt from the origin tag: the
camera pose (tilt, heading, position) is fitted to the tag's frame-averaged corners by least
squares, and the tilt's uncertainty follows from the fit's covariance scaled by the corner
error the data show (:func:`estimate_tilt`). When that uncertainty is too large for the
estimate to matter, when a second pose fits as well (a square seen nearly square-on) or when
the estimate is out of range, no value is suggested (:func:`tilt_advice`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hsagait.config import (
    MAX_TILT,
    RobotConfig,
    config_section,
    read_config_file,
    write_config_file,
)
from hsagait.errors import TrackingError
from hsagait.tracking.frames import FrameLike
from hsagait.tracking.geometry import TableFrame, tag_corners, tilt_matrix
from hsagait.tracking.tracker import Tracker, decimals

MIN_CORNERS = 8  # board corners a view needs to count
# Corner error (px) assumed at least, whatever the residuals say: the edge refit leaves about
# 0.005 px on rendered frames, and a four-corner fit has only two degrees of freedom left to
# show more. Tilt uncertainties are two standard deviations.
MIN_CORNER_ERROR_PX = 0.02
TILT_RESOLUTION = math.radians(0.3)  # a tilt estimate less certain than this is not suggested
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


def write_calibration(path: Path, result: Calibration) -> Path | None:
    """Merge the intrinsics into the robot config at ``path`` (created if missing), atomically;
    return the copy of the previous version kept in ``.history/`` (None: no earlier file)."""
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
    return write_config_file(path, data)


@dataclass(frozen=True)
class TiltEstimate:
    """The mount tilt fitted to the origin tag, with its uncertainty.

    ``tilt`` and ``uncertainty`` (two standard deviations) are radians in the convention of
    ``camera.tilt``. ``corner_error`` (px) is the corner error the uncertainty assumes (the
    largest of the fit's residual, the frame-to-frame scatter over the frames averaged and
    :data:`MIN_CORNER_ERROR_PX`). ``alternative`` is a second, distinct tilt that fits the
    corners as well (the two-fold ambiguity of a square seen nearly square-on), if any.
    ``offset`` (m) is how far the origin tag lies from the point under the camera: the further,
    the better it fixes the tilt.
    """

    tilt: tuple[float, float]
    uncertainty: tuple[float, float]
    corner_error: float
    frames: int
    offset: float
    alternative: tuple[float, float] | None = None

    @property
    def resolved(self) -> bool:
        """Whether the data support a value: certain enough, unambiguous and in range."""
        return (
            max(self.uncertainty) <= TILT_RESOLUTION
            and self.alternative is None
            and max(abs(v) for v in self.tilt) <= MAX_TILT
        )

    def agrees_with(self, tilt: tuple[float, float]) -> bool:
        """Whether ``tilt`` lies within the uncertainty of the estimate on both axes."""
        return all(
            abs(e - c) <= u for e, c, u in zip(self.tilt, tilt, self.uncertainty, strict=True)
        )


def _level_rotation(phi: float) -> np.ndarray:
    """Camera-from-table rotation of a level camera whose image x is at ``-phi`` to table x."""
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[c, -s, 0.0], [-s, -c, 0.0], [0.0, 0.0, -1.0]])


def _project(params: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Normalized image points (flattened) of table ``points`` (N x 3) for a camera pose
    ``params`` = (tilt x, tilt y, heading, camera x, y, z in the table frame)."""
    rotation = tilt_matrix((float(params[0]), float(params[1]))) @ _level_rotation(float(params[2]))
    q = (points - params[3:6]) @ rotation.T
    return (q[:, :2] / q[:, 2:3]).ravel()


def _jacobian(params: np.ndarray, points: np.ndarray) -> np.ndarray:
    columns = []
    for k in range(len(params)):
        d = np.zeros(len(params))
        d[k] = 1e-7
        columns.append((_project(params + d, points) - _project(params - d, points)) / 2e-7)
    return np.column_stack(columns)


def _fit_pose(
    observed: np.ndarray, points: np.ndarray, start: np.ndarray
) -> tuple[np.ndarray, float, np.ndarray] | None:
    """Gauss-Newton fit of the camera pose to ``observed`` normalized points: the parameters,
    the residual sum of squares and the Jacobian there; None if it does not converge."""
    params = np.array(start, np.float64)
    target = observed.ravel()
    for _ in range(30):
        jac = _jacobian(params, points)
        step = np.linalg.lstsq(jac, target - _project(params, points), rcond=None)[0]
        params = params + step
        if not np.all(np.isfinite(params)) or params[5] <= 0:
            return None
        if float(np.max(np.abs(step))) < 1e-9:  # rad and m: far below what matters
            break
    else:
        return None
    residual = target - _project(params, points)
    return params, float(residual @ residual), _jacobian(params, points)


def _start_poses(mean: np.ndarray, points: np.ndarray, origin_size: float) -> list[np.ndarray]:
    """Starting poses: a level camera, and both planar-PnP (IPPE) solutions."""
    import cv2

    starts = []
    frames = [TableFrame.from_origin(mean, origin_size, (0.0, 0.0))]
    count, rvecs, tvecs, _ = cv2.solvePnPGeneric(
        points, mean.reshape(-1, 1, 2), np.eye(3), None, flags=cv2.SOLVEPNP_IPPE
    )
    for k in range(count):
        rotation, _ = cv2.Rodrigues(rvecs[k])
        frames.append(TableFrame(rotation, np.asarray(tvecs[k], np.float64).ravel()))
    for frame in frames:
        a, b = frame.tilt
        level = tilt_matrix((a, b)).T @ frame.rotation
        phi = math.atan2(-float(level[1, 0]), float(level[0, 0]))
        starts.append(np.array([a, b, phi, *frame.camera_position]))
    return starts


def estimate_tilt(samples: list[np.ndarray], origin_size: float, fx: float) -> TiltEstimate | None:
    """The mount tilt from the origin tag's normalized corners in each frame (``samples``).

    The camera pose is fitted to the frame-averaged corners; the tilt's covariance is the
    fit's, scaled by the corner error (see :class:`TiltEstimate`). None when no pose fits.
    """
    stack = np.asarray(samples, np.float64)
    mean = stack.mean(axis=0)
    points = np.column_stack([tag_corners(origin_size), np.zeros(4)])
    starts = _start_poses(mean, points, origin_size)
    fits = [f for f in (_fit_pose(mean, points, s) for s in starts) if f is not None]
    if not fits:
        return None
    fits.sort(key=lambda f: f[1])
    params, rss, jac = fits[0]
    dof = mean.size - len(params)
    scatter = float(np.mean(stack.var(axis=0, ddof=1))) / len(stack) if len(stack) > 1 else 0.0
    variance = max(rss / dof, scatter, (MIN_CORNER_ERROR_PX / fx) ** 2)
    try:
        covariance = np.linalg.inv(jac.T @ jac) * variance
    except np.linalg.LinAlgError:
        return None
    sd = np.sqrt(np.maximum(np.diag(covariance)[:2], 0.0))
    uncertainty = (float(2 * sd[0]), float(2 * sd[1]))
    alternative = None
    for other, other_rss, _ in fits[1:]:
        distinct = any(abs(other[i] - params[i]) > uncertainty[i] for i in (0, 1))
        if distinct and (other_rss - rss) / variance < 9.0:  # within 3 sd of the best
            alternative = (float(other[0]), float(other[1]))
            break
    return TiltEstimate(
        tilt=(float(params[0]), float(params[1])),
        uncertainty=uncertainty,
        corner_error=math.sqrt(variance) * fx,
        frames=len(stack),
        offset=float(np.hypot(params[3], params[4])),
        alternative=alternative,
    )


def tilt_advice(estimate: TiltEstimate, configured: tuple[float, float]) -> str:
    """One line on the mount tilt: a value only where the data support it."""
    ua, ub = (math.degrees(u) for u in estimate.uncertainty)
    basis = (
        f"2 sd; corner error {estimate.corner_error:.3f} px over {estimate.frames} "
        f"frame{'s' if estimate.frames != 1 else ''}"
    )
    config_rad = f"[{configured[0]:.4f}, {configured[1]:.4f}] rad"
    if not estimate.resolved:
        if estimate.alternative is not None:
            why = "another tilt fits the origin tag as well (it is seen nearly square-on)"
        elif max(abs(v) for v in estimate.tilt) > MAX_TILT:
            why = f"the fit lies outside the plausible +-{math.degrees(MAX_TILT):.0f} deg"
        else:
            why = f"the uncertainty exceeds +-{math.degrees(TILT_RESOLUTION):.2f} deg"
        return (
            f"camera tilt: not determined by the origin tag (uncertainty +-{ua:.2f}, "
            f"+-{ub:.2f} deg, {basis}): {why}, so no value is suggested; camera.tilt stays "
            f"{config_rad}. The tag fixes the tilt better the further it lies from the point "
            f"under the camera ({1000 * estimate.offset:.0f} mm now); or level the mount with "
            f"a spirit level"
        )
    a, b = (math.degrees(v) for v in estimate.tilt)
    rad = f"[{estimate.tilt[0]:.4f}, {estimate.tilt[1]:.4f}]"
    measured = (
        f"camera tilt from the origin tag: {a:+.2f} +- {ua:.2f}, {b:+.2f} +- {ub:.2f} deg "
        f"({basis}) = {rad} rad"
    )
    if estimate.agrees_with(configured):
        return f"{measured}; agrees with camera.tilt {config_rad}: nothing to change"
    return (
        f"{measured}; camera.tilt is {config_rad}: level the mount, or set camera.tilt to "
        f"{rad} (radians)"
    )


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
    tilt: TiltEstimate | None = None  # from the origin tag, with its uncertainty
    blur: dict[str, float] = field(default_factory=dict)  # role -> median edge blur, px
    pose: tuple[float, float, float] | None = None
    problems: list[str] = field(default_factory=list)


def check_tags(frames: Iterable[FrameLike], config: RobotConfig) -> TagReport:
    """Run the tracker over ``frames``; measure both tags, their blur, the table frame and
    the tilt."""
    tracker = Tracker(config)
    tags = config.tags
    seen = {"origin": 0, "robot": 0}
    others: set[int] = set()
    origin_pts: list[np.ndarray] = []
    robot_sizes: list[float] = []
    sides: list[float] = []
    blurs: dict[str, list[float]] = {"origin": [], "robot": []}
    last = None
    n = 0
    for frame in frames:
        n += 1
        result = tracker.process(frame)
        for role in seen:
            if role not in result.missing:
                seen[role] += 1
        for role, blur in result.blur.items():
            blurs[role].append(blur)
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
        report.origin_side_px = float(np.mean(sides))
        pos = table.camera_position
        report.camera_position = (float(pos[0]), float(pos[1]), float(pos[2]))
        x_axis = table.rotation[:, 0]
        report.table_yaw = math.atan2(float(x_axis[1]), float(x_axis[0]))
        report.tilt = estimate_tilt(origin_pts, tags.origin_size, float(tracker.model.matrix[0, 0]))
    report.blur = {role: float(np.median(values)) for role, values in blurs.items() if values}
    over = {role: b for role, b in report.blur.items() if b > tags.max_blur}
    if over:
        d = decimals(list(over.values()), tags.max_blur)
        report.problems.append(
            " and ".join(f"{role} tag edges blurred over {b:.{d}f} px" for role, b in over.items())
            + f" (median over the frames), more than tags.max_blur = {tags.max_blur:.{d}f} px: "
            f"focus the lens, add light or keep the camera still"
        )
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
