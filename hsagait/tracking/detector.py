"""AprilTag detection with pupil-apriltags: one detector per thread, created once.

pupil-apriltags detectors are not safe to share across threads and have crashed when
destroyed at interpreter exit, so each thread gets its own, built on first use and kept
alive (never destroyed) for the life of the process.
"""

from __future__ import annotations

import atexit
import threading
from dataclasses import dataclass
from typing import Any

import numpy as np

from hsagait.config import TagsConfig
from hsagait.errors import TrackingError

# Gaussian pre-blur (px) of the image the detector thresholds to find quads. Sensor noise
# otherwise breaks the flat table into thousands of tiny segments (a 1280 x 720 frame with
# 1.5 grey levels of noise takes ~145 ms at decimate 1 without it, ~35 ms with it). Corner
# precision does not suffer: the tracker refits the edges on the raw image (refine.py).
QUAD_SIGMA = 0.8

_local = threading.local()
_keep_alive: list[Any] = []  # never destroyed: see the module docstring
_keep_lock = threading.Lock()


@atexit.register
def _forget_detectors() -> None:
    """Stop pupil-apriltags' destructor from freeing native memory during interpreter exit."""
    with _keep_lock:
        for detector in _keep_alive:
            detector.tag_detector_ptr = None


@dataclass(frozen=True, eq=False)
class TagSighting:
    """One detected tag: id, corners (4 x 2 px, OpenCV pixel-centre convention), margin."""

    tag_id: int
    corners: np.ndarray
    margin: float
    hamming: int

    @property
    def centre(self) -> np.ndarray:
        return self.corners.mean(axis=0)

    @property
    def side_px(self) -> float:
        """Mean side length in pixels."""
        return float(np.mean(np.linalg.norm(self.corners - np.roll(self.corners, 1, 0), axis=1)))


def apriltag_detector(family: str, decimate: float, threads: int) -> Any:
    """This thread's pupil-apriltags detector for these settings (created once)."""
    cache: dict[tuple[str, float, int], Any] | None = getattr(_local, "detectors", None)
    if cache is None:
        cache = _local.detectors = {}
    key = (family, float(decimate), int(threads))
    detector = cache.get(key)
    if detector is None:
        try:
            import pupil_apriltags
        except ImportError as exc:  # pragma: no cover - a declared dependency
            raise TrackingError(
                f"pupil-apriltags is not installed ({exc}); pip install pupil-apriltags"
            ) from None
        detector = pupil_apriltags.Detector(
            families=family,
            nthreads=threads,
            quad_decimate=decimate,
            quad_sigma=QUAD_SIGMA,
            refine_edges=1,
        )
        cache[key] = detector
        with _keep_lock:
            _keep_alive.append(detector)
    return detector


class TagDetector:
    """Finds tags of the configured family in a grayscale image, optionally in a window."""

    def __init__(self, tags: TagsConfig, *, family: str | None = None) -> None:
        self.family = family or tags.family
        self.decimate = tags.decimate
        self.threads = tags.threads

    def detect(
        self, image: np.ndarray, window: tuple[int, int, int, int] | None = None
    ) -> list[TagSighting]:
        """Tags in ``image`` (or in ``window`` = x0, y0, x1, y1 of it), corners in image px."""
        detector = apriltag_detector(self.family, self.decimate, self.threads)
        x0 = y0 = 0
        if window is not None:
            x0, y0, x1, y1 = window
            image = image[y0:y1, x0:x1]
        image = np.ascontiguousarray(image, dtype=np.uint8)
        found = []
        for det in detector.detect(image):
            if det.hamming > 1:
                continue  # two or more corrected bits: too likely a false positive
            # pupil-apriltags puts pixel centres at +0.5; OpenCV (and the camera model) at 0.
            corners = np.asarray(det.corners, np.float64) + np.array([x0 - 0.5, y0 - 0.5])
            found.append(
                TagSighting(int(det.tag_id), corners, float(det.decision_margin), int(det.hamming))
            )
        return found
