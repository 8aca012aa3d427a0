"""Sub-pixel refinement of a tag's outer corners from its four border edges.

The detector's corners carry a bias of a few hundredths of a pixel that does not average out
on a static tag (the origin) and grows with blur. Here each edge of the black border is
located independently along ~30 intensity profiles across it: with the dark level ``D``
(border) and bright level ``B`` (white margin) measured on the profiles, an ideal step at
``d*`` satisfies ``integral of (I - D) / (B - D) over [-r, r] = r - d*``, which holds for any
symmetric blur and averages the sensor noise over the profile. The edge points are
undistorted first (lens distortion bends straight edges), a line is fitted to each edge
and neighbouring lines are intersected: four corners in normalized image coordinates.

Written by hand because no maintained library does this: pupil-apriltags returns only its
own corners, and OpenCV's ``cornerSubPix`` wants saddle-point (checkerboard) corners, which
a tag's outer corner on its white margin is not. It takes the error from ~0.5 mm to ~0.05 mm
(benchmarks/tracker.py, "detector corners only" row).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hsagait.tracking.geometry import CameraModel

# Cells across the black border square, for the families whose border is the outer square.
BORDER_CELLS = {"tag36h11": 8, "tag25h9": 7, "tag16h5": 6}
STEP = 0.25  # px between profile samples
MIN_CELL_PX = 2.5  # below this the one-cell border and margin are too thin to profile


@dataclass(frozen=True)
class RefinedCorners:
    """Edge-refined corners (4 x 2, undistorted, normalized) and the edges' blur (px)."""

    normalized: np.ndarray
    blur: float  # Gaussian sigma of the border edges, in pixels


def refine_corners(
    image: np.ndarray, corners: np.ndarray, model: CameraModel, family: str
) -> RefinedCorners | None:
    """Refine a tag's corners; None when its family, size or contrast does not allow it."""
    cells = BORDER_CELLS.get(family)
    if cells is None:
        return None
    corners = np.asarray(corners, np.float64)
    centre = corners.mean(axis=0)
    sides = np.linalg.norm(np.roll(corners, -1, axis=0) - corners, axis=1)
    cell = float(np.mean(sides)) / cells
    if cell < MIN_CELL_PX:
        return None
    reach = 0.45 * cell
    offsets = np.arange(-reach, reach + 1e-9, STEP)
    ends = max(round(0.6 / STEP), 1)
    h, w = image.shape[:2]
    edge_points = []
    blurs = []
    for i in range(4):
        a, b = corners[i], corners[(i + 1) % 4]
        along = (b - a) / sides[i]
        normal = np.array([along[1], -along[0]])
        if np.dot((a + b) / 2 - centre, normal) < 0:
            normal = -normal  # point outwards, from the black border to the white margin
        count = max(int(sides[i] / 1.5), 8)
        fractions = np.linspace(0.12, 0.88, count)
        base = a + fractions[:, None] * (b - a)
        xs = base[:, None, 0] + offsets[None, :] * normal[0]
        ys = base[:, None, 1] + offsets[None, :] * normal[1]
        if xs.min() < 1 or ys.min() < 1 or xs.max() > w - 2 or ys.max() > h - 2:
            return None
        profiles = _bilinear(image, xs, ys)
        dark = float(profiles[:, :ends].mean())
        bright = float(profiles[:, -ends:].mean())
        if bright - dark < 20:
            return None  # no contrast: not a clean border edge
        fraction = np.clip((profiles - dark) / (bright - dark), -0.25, 1.25)
        # Each sample stands for STEP px of the profile: integral of the fraction up to the
        # last sample's far side = that side's offset minus the edge position.
        position = offsets[-1] + STEP / 2 - fraction.sum(axis=1) * STEP
        position = np.clip(position, -reach, reach)
        # For a Gaussian-blurred step, the integral of f (1 - f) is sigma / sqrt(pi).
        inside = np.clip(fraction, 0.0, 1.0)
        blurs.append(float(np.median((inside * (1 - inside)).sum(axis=1))) * STEP * np.sqrt(np.pi))
        edge_points.append(base + position[:, None] * normal[None, :])
    # One undistortion call for all edges (lens distortion bends the straight edges).
    normalized = model.normalize(np.vstack(edge_points))
    lines = []
    first = 0
    for pts in edge_points:
        lines.append(_fit_line(normalized[first : first + len(pts)]))
        first += len(pts)
    out = np.empty((4, 2))
    for i in range(4):
        # Corner i joins the edge before it (i-1 -> i) and the edge after it (i -> i+1).
        out[i] = _intersect(lines[(i - 1) % 4], lines[i])
    return RefinedCorners(out, float(np.mean(blurs)))


def _bilinear(image: np.ndarray, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """Exact bilinear interpolation of ``image`` at (xs, ys), pixel centres at integers."""
    x0 = np.floor(xs).astype(np.intp)
    y0 = np.floor(ys).astype(np.intp)
    fx, fy = xs - x0, ys - y0

    def at(y: np.ndarray, x: np.ndarray) -> np.ndarray:
        return image[y, x].astype(np.float64)

    top = at(y0, x0) * (1 - fx) + at(y0, x0 + 1) * fx
    bottom = at(y0 + 1, x0) * (1 - fx) + at(y0 + 1, x0 + 1) * fx
    return top * (1 - fy) + bottom * fy


def _fit_line(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Total-least-squares line (point, unit direction), with one round of outlier rejection."""
    keep = np.ones(len(points), bool)
    for _ in range(2):
        sel = points[keep]
        centre = sel.mean(axis=0)
        d = sel - centre
        sxx, syy, sxy = float(d[:, 0] @ d[:, 0]), float(d[:, 1] @ d[:, 1]), float(d[:, 0] @ d[:, 1])
        angle = 0.5 * np.arctan2(2 * sxy, sxx - syy)  # principal axis of the 2 x 2 scatter
        direction = np.array([np.cos(angle), np.sin(angle)])
        distance = (points - centre) @ np.array([-direction[1], direction[0]])
        spread = float(np.std(distance[keep]))
        keep = np.abs(distance) <= max(3 * spread, 1e-12)
        if keep.sum() < 4:
            break
    return centre, direction


def _intersect(
    first: tuple[np.ndarray, np.ndarray], second: tuple[np.ndarray, np.ndarray]
) -> np.ndarray:
    (p, d), (q, e) = first, second
    matrix = np.column_stack([d, -e])
    s, _ = np.linalg.solve(matrix, q - p)
    return p + s * d
