"""The simulated overhead camera: renders what the lab's camera would see.

Each frame is a 1280 x 720 (``sim.camera.width`` x ``sim.camera.height``) grayscale image of
the table with the origin tag at the table-frame origin (axes aligned) and the robot, carrying
its tag ``tags.robot_height`` above the table, at the ground-truth pose. The tags are real
tag36h11 markers drawn by OpenCV's aruco module; the camera is the simulator's own
(``sim.camera``, never the lab camera's ``camera:`` section): a pinhole with its intrinsics
and lens distortion, hanging ``sim.camera.mount_height`` above ``workspace.center`` (a
seeded twist and offset, tilted by ``sim.camera.tilt``), plus optical blur, sensor noise and
lighting variation, all seeded. Frames are spaced ``1 / sim.camera.fps`` apart in simulated
time: ``read()`` sleeps the rig clock to the next frame tick, as a real camera makes the
reader wait. The tracker reading these frames takes the same lens from
:meth:`~hsagait.config.RobotConfig.with_sim_camera`.

Rendering is cheap: the table, cage outline and origin tag are drawn once; per frame only
the robot's patch is re-rendered, by an inverse map from (supersampled) pixels through the
lens model onto the tag plane, so no full-frame warp is needed.

This module satisfies the frame-source contract of :mod:`hsagait.tracking.frames`
structurally and does not import the tracker; the rig factory wires the two.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from hsagait.config import RobotConfig
from hsagait.errors import RigError
from hsagait.interfaces import Clock, Pose, PoseSource

PAPER = 232.0  # grey level of the tags' white paper
INK = 22.0  # grey level of the printed black
TABLE = 150.0  # mean grey level of the table
BODY = 55.0  # the robot's black resin body
SUPERSAMPLE = 3  # sub-samples per pixel side when rendering a tag patch
CELLS = 8  # tag36h11: 6 data cells + a black border cell each side
TEXELS_PER_CELL = 16


_NORMALIZED_MAPS: dict[tuple[bytes, bytes, int, int], np.ndarray] = {}
NOISE_MARGIN = 128  # px of extra noise field, so each frame can take a different window


@dataclass(frozen=True)
class SimFrame:
    """A rendered frame, its simulated time and the ground-truth pose it shows."""

    image: np.ndarray
    t: float
    truth: Pose


def _marker_texture(tag_id: int) -> np.ndarray:
    """The tag36h11 marker with a one-cell white margin, as a float32 texture."""
    import cv2

    dictionary = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_APRILTAG_36h11)
    if not 0 <= tag_id < 587:
        raise RigError(f"tags: id {tag_id} is not a tag36h11 id (0-586)")
    marker = cv2.aruco.generateImageMarker(dictionary, tag_id, CELLS * TEXELS_PER_CELL, None, 1)
    texture = np.where(marker > 127, PAPER, INK).astype(np.float32)
    pad = TEXELS_PER_CELL
    return cv2.copyMakeBorder(texture, pad, pad, pad, pad, cv2.BORDER_CONSTANT, value=PAPER)


def _cv_seed(seed: int, k: int) -> int:
    """A seed for OpenCV's RNG (a C int) for noise field ``k``, defined for any seed >= 0.

    Reduced mod 2**31, so the seeds that always fitted (up to 271 000) keep their images.
    """
    return (int(seed) * 7919 + 17 + k) % 2**31


def _rotation(roll: float, pitch: float, yaw: float) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = (
        math.cos(roll),
        math.sin(roll),
        math.cos(pitch),
        math.sin(pitch),
        math.cos(yaw),
        math.sin(yaw),
    )
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rx @ ry @ rz


class SimCamera:
    """A seeded, rendered overhead camera looking at the simulated robot.

    ``truth`` gives the ground-truth pose and ``clock`` the simulated time line; both come
    from the simulated rig. ``blur`` (px, Gaussian sigma), ``noise`` (grey levels) and
    ``lighting`` (relative gain swing) set the image degradation; ``misalignment`` scales
    the mount's seeded twist and offset (0 = aligned and centred); ``tilt`` (rad) overrides
    ``sim.camera.tilt``, e.g. to show what an unconfigured tilt costs. ``hidden`` says when
    the robot's tag is out of view (the robot has tipped over): its frames then show no
    robot tag.
    """

    def __init__(
        self,
        config: RobotConfig,
        truth: PoseSource,
        clock: Clock,
        *,
        seed: int | None = None,
        blur: float = 0.7,
        noise: float = 1.5,
        lighting: float = 0.04,
        misalignment: float = 1.0,
        tilt: tuple[float, float] | None = None,
        hidden: Callable[[], bool] | None = None,
    ) -> None:
        import cv2

        cam, tags = config.sim.camera, config.tags
        if tags.family != "tag36h11":
            raise RigError(
                f"tags.family: the simulated camera draws tag36h11 tags, config asks "
                f"'{tags.family}'"
            )
        self.name = "sim camera"
        self.config = config
        self.truth = truth
        self.clock = clock
        self.hidden = hidden
        self.seed = config.sim.seed if seed is None else seed
        self.blur = blur
        self.noise = noise
        self.lighting = lighting
        self.width, self.height, self.fps = cam.width, cam.height, cam.fps
        self.matrix = np.array([[cam.fx, 0.0, cam.cx], [0.0, cam.fy, cam.cy], [0.0, 0.0, 1.0]])
        self.distortion = np.array(cam.distortion, dtype=np.float64)
        rng = np.random.default_rng([self.seed, 4242])
        # The mount: straight down (camera x along table x, y along -table y) turned by a
        # seeded twist about the vertical, tilted by ``sim.camera.tilt`` (or ``tilt``) about the
        # camera's x then y axis, and hung a seeded few mm off the cage centre.
        twist = rng.uniform(-0.05, 0.05) * misalignment
        c, s = math.cos(twist), math.sin(twist)
        level = np.array([[c, -s, 0.0], [-s, -c, 0.0], [0.0, 0.0, -1.0]])
        a, b = cam.tilt if tilt is None else tilt
        self.rotation = _rotation(a, 0.0, 0.0) @ _rotation(0.0, b, 0.0) @ level
        centre = np.array(
            [
                config.workspace.center[0] + rng.uniform(-0.01, 0.01) * misalignment,
                config.workspace.center[1] + rng.uniform(-0.01, 0.01) * misalignment,
                cam.mount_height,
            ]
        )
        self.position = centre
        self.translation = -self.rotation @ centre
        self._robot_texture = _marker_texture(tags.robot_id)
        self._origin_texture = _marker_texture(tags.origin_id)
        self._normals = self._normalized_map()
        # Sensor noise: a seeded bank of noise fields; each frame adds a seeded window of one
        # (drawing 0.9 million normals per frame would cost more than detecting the tags).
        self._noise_bank = []
        if noise > 0:
            for k in range(2):
                field = np.empty((self.height + NOISE_MARGIN, self.width + NOISE_MARGIN), np.int16)
                cv2.setRNGSeed(_cv_seed(self.seed, k))
                # OpenCV's stubs take arrays only; the C++ API takes these scalars.
                cv2.randn(field, 0.0, noise)  # type: ignore[call-overload]
                self._noise_bank.append(field)
        self._occluded: dict[str, float] = {}
        self._last_t = -math.inf
        self.frames = 0
        background = self._table()
        self._draw_patch(
            background, self._origin_texture, tags.origin_size, (0.0, 0.0, 0.0), 0.0, body=False
        )
        if blur > 0:
            background = cv2.GaussianBlur(background, (0, 0), blur)
        self._background = background

    # -- geometry -------------------------------------------------------------------------

    def project(self, points_table: np.ndarray) -> np.ndarray:
        """Distorted pixel coordinates (N x 2) of table-frame points (N x 3)."""
        import cv2

        pts = np.asarray(points_table, np.float64).reshape(-1, 1, 3)
        rvec, _ = cv2.Rodrigues(self.rotation)
        out, _ = cv2.projectPoints(pts, rvec, self.translation, self.matrix, self.distortion)
        return out.reshape(-1, 2)

    def _normalized_map(self) -> np.ndarray:
        """Undistorted normalized coordinates of every pixel centre (H x W x 2), cached."""
        key = (self.matrix.tobytes(), self.distortion.tobytes(), self.width, self.height)
        cached = _NORMALIZED_MAPS.get(key)
        if cached is None:
            import cv2

            gx, gy = np.meshgrid(
                np.arange(self.width, dtype=np.float64), np.arange(self.height, dtype=np.float64)
            )
            pixels = np.column_stack([gx.ravel(), gy.ravel()]).reshape(-1, 1, 2)
            out = cv2.undistortPoints(pixels, self.matrix, self.distortion)
            cached = out.reshape(self.height, self.width, 2)
            _NORMALIZED_MAPS.clear()  # one camera model at a time is plenty
            _NORMALIZED_MAPS[key] = cached
        return cached

    def _plane_to_normalized(self, height: float) -> np.ndarray:
        """Homography from normalized image points to table (x, y) on ``z = height``."""
        cx, cy, cz = self.position
        lift = np.array([[height - cz, 0.0, cx], [0.0, height - cz, cy], [0.0, 0.0, 1.0]])
        return lift @ self.rotation.T

    # -- rendering ------------------------------------------------------------------------

    def _table(self) -> np.ndarray:
        """The static table: a mottled surface, vignetting and the cage outline."""
        import cv2

        rng = np.random.default_rng([self.seed, 7])
        coarse = rng.normal(0.0, 1.0, (self.height // 40 + 2, self.width // 40 + 2))
        small = np.ascontiguousarray(coarse, dtype=np.float32)
        mottle = cv2.resize(small, (self.width, self.height))  # bilinear
        ys, xs = np.mgrid[0 : self.height, 0 : self.width].astype(np.float32)
        r2 = ((xs - self.matrix[0, 2]) / self.matrix[0, 0]) ** 2 + (
            (ys - self.matrix[1, 2]) / self.matrix[1, 1]
        ) ** 2
        vignette = 1.0 / (1.0 + r2) ** 2  # cos^4 falloff
        image = (TABLE + 6.0 * mottle) * (0.75 + 0.25 * vignette)
        ws = self.config.workspace
        half = ws.size / 2
        t = np.linspace(-half, half, 200)
        cx, cy = ws.center
        edges = [
            np.column_stack([cx + t, np.full_like(t, cy - half)]),
            np.column_stack([np.full_like(t, cx + half), cy + t]),
            np.column_stack([cx - t, np.full_like(t, cy + half)]),
            np.column_stack([np.full_like(t, cx - half), cy - t]),
        ]
        outline = np.vstack(edges)
        pixels = self.project(np.column_stack([outline, np.zeros(len(outline))]))
        cv2.polylines(
            image, [np.round(pixels * 16).astype(np.int32)], True, 90.0, 3, cv2.LINE_AA, 4
        )
        return image.astype(np.float32)

    def _draw_patch(
        self,
        image: np.ndarray,
        texture: np.ndarray,
        size: float,
        tag_pose: tuple[float, float, float],
        height: float,
        *,
        body: bool,
    ) -> tuple[int, int, int, int] | None:
        """Render a tag (and the robot body under it) into ``image``; return the ROI drawn."""
        import cv2

        x, y, theta = tag_pose
        c, s = math.cos(theta), math.sin(theta)
        patch = size * (CELLS + 2) / CELLS
        outline = [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)]
        corners = [(x + patch * (c * u - s * v), y + patch * (s * u + c * v)) for u, v in outline]
        body_px = None
        if body:
            half_l, half_w = self.config.body_length / 2, self.config.body_width / 2
            ox, oy = self.config.tags.robot_offset
            bx, by = x + c * ox - s * oy, y + s * ox + c * oy
            box = [(half_l, half_w), (-half_l, half_w), (-half_l, -half_w), (half_l, -half_w)]
            body_pts = [(bx + c * u - s * v, by + s * u + c * v) for u, v in box]
            body_px = self.project(np.array([(*p, height) for p in body_pts]))
        pts = np.array([(*p, height) for p in corners])
        px = self.project(pts)
        every = px if body_px is None else np.vstack([px, body_px])
        x0 = max(math.floor(every[:, 0].min()) - 2, 0)
        y0 = max(math.floor(every[:, 1].min()) - 2, 0)
        x1 = min(math.ceil(every[:, 0].max()) + 3, self.width)
        y1 = min(math.ceil(every[:, 1].max()) + 3, self.height)
        if x1 - x0 < 2 or y1 - y0 < 2:
            return None  # entirely outside the view
        w, h = x1 - x0, y1 - y0
        ss = SUPERSAMPLE
        roi = image[y0:y1, x0:x1]
        big = cv2.resize(roi, (w * ss, h * ss), interpolation=cv2.INTER_NEAREST)
        if body_px is not None:
            # Supersampled pixel (i, j) covers pixel coordinate x0 - 0.5 + (i + 0.5) / ss.
            poly = (body_px - [x0 - 0.5, y0 - 0.5]) * ss - 0.5
            cv2.fillConvexPoly(big, np.round(poly * 16).astype(np.int32), BODY, cv2.LINE_AA, 4)
        # Texture coordinates of every pixel centre of the ROI (exact lens model), then
        # bilinearly up-sampled to the sub-samples (the map is smooth at this scale).
        normalized = self._normals[y0:y1, x0:x1].reshape(-1, 2)
        n_tex = texture.shape[0]
        scale = n_tex / patch
        to_texture = np.array(
            [[scale, 0.0, n_tex / 2 - 0.5], [0.0, -scale, n_tex / 2 - 0.5], [0.0, 0.0, 1.0]]
        )
        tag_from_table = np.array(
            [[c, s, -(c * x + s * y)], [-s, c, s * x - c * y], [0.0, 0.0, 1.0]]
        )
        mapping = to_texture @ tag_from_table @ self._plane_to_normalized(height)
        q = np.column_stack([normalized, np.ones(len(normalized))]) @ mapping.T
        map_u = (q[:, 0] / q[:, 2]).reshape(h, w).astype(np.float32)
        map_v = (q[:, 1] / q[:, 2]).reshape(h, w).astype(np.float32)
        map_u = cv2.resize(map_u, (w * ss, h * ss), interpolation=cv2.INTER_LINEAR)
        map_v = cv2.resize(map_v, (w * ss, h * ss), interpolation=cv2.INTER_LINEAR)
        cv2.remap(
            texture, map_u, map_v, cv2.INTER_LINEAR, dst=big, borderMode=cv2.BORDER_TRANSPARENT
        )
        image[y0:y1, x0:x1] = cv2.resize(big, (w, h), interpolation=cv2.INTER_AREA)
        return (x0, y0, x1, y1)

    def _cover(
        self, image: np.ndarray, tag_pose: tuple[float, float, float], height: float
    ) -> None:
        """Draw a hand-like dark blob over a tag (occlusion)."""
        import cv2

        x, y, _ = tag_pose
        centre = self.project(np.array([[x, y, height]]))[0]
        radius = 1.2 * self.config.tags.robot_size * self.matrix[0, 0] / self.position[2]
        cv2.circle(
            image, tuple(int(v) for v in np.round(centre)), int(radius), 80.0, -1, cv2.LINE_AA
        )

    def occlude(self, role: str, until: float = math.inf) -> None:
        """Cover the ``robot`` or ``origin`` tag until simulated time ``until``."""
        if role not in ("robot", "origin"):
            raise RigError(f"occlude: unknown tag role '{role}'; allowed: 'robot' or 'origin'")
        self._occluded[role] = until

    def render(self, pose: Pose, index: int | None = None, *, tag: bool = True) -> np.ndarray:
        """The frame (uint8) showing the robot at ``pose``; ``index`` seeds its noise; without
        ``tag``, the robot's tag is not in view."""
        import cv2

        index = self.frames if index is None else index
        tags = self.config.tags
        image = self._background.copy()
        c, s = math.cos(pose.theta), math.sin(pose.theta)
        ox, oy = tags.robot_offset
        # robot_offset is the body origin relative to the tag centre, in the tag frame.
        tag_pose = (pose.x - (c * ox - s * oy), pose.y - (s * ox + c * oy), pose.theta)
        roi = self._draw_patch(
            image, self._robot_texture, tags.robot_size, tag_pose, tags.robot_height, body=True
        )
        if roi is not None and self.blur > 0:
            pad = math.ceil(4 * self.blur) + 1
            x0, y0 = max(roi[0] - pad, 0), max(roi[1] - pad, 0)
            x1, y1 = min(roi[2] + pad, self.width), min(roi[3] + pad, self.height)
            image[y0:y1, x0:x1] = cv2.GaussianBlur(image[y0:y1, x0:x1], (0, 0), self.blur)
        t = pose.t
        if not tag or self._occluded.get("robot", -math.inf) > t:
            self._cover(image, tag_pose, tags.robot_height)
        if self._occluded.get("origin", -math.inf) > t:
            self._cover(image, (0.0, 0.0, 0.0), 0.0)
        rng = np.random.default_rng([self.seed, 99, index])
        gain = 1.0 + self.lighting * (
            0.7 * math.sin(2 * math.pi * t / 11.0 + self.seed) + 0.3 * rng.uniform(-1.0, 1.0)
        )
        frame = cv2.convertScaleAbs(image, alpha=gain)
        if self._noise_bank:
            field = self._noise_bank[int(rng.integers(len(self._noise_bank)))]
            dy, dx = (int(v) for v in rng.integers(0, NOISE_MARGIN, 2))
            window = field[dy : dy + self.height, dx : dx + self.width]
            frame = cv2.add(frame, window, dtype=cv2.CV_8U)
        return frame

    # -- frame source ---------------------------------------------------------------------

    def read(self) -> SimFrame:
        """Wait (on the rig clock) for the next frame tick and render the robot there."""
        period = 1.0 / self.fps
        now = self.clock.now()
        tick = math.ceil(now / period - 1e-9) * period
        if tick <= self._last_t + 1e-9:
            tick = self._last_t + period
        self.clock.sleep_until(tick)
        t = max(self.clock.now(), tick)  # the physics lands on its own step at or after tick
        truth = self.truth.pose()
        stamped = Pose(truth.x, truth.y, truth.theta, t, truth.quality)
        in_view = self.hidden is None or not self.hidden()
        image = self.render(stamped, self.frames, tag=in_view)
        self._last_t = tick
        self.frames += 1
        return SimFrame(image, t, stamped)

    def close(self) -> None:
        """Nothing to release; present for the frame-source contract."""
