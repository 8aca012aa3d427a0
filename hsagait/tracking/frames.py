"""Frame sources: one small interface for a camera device, a video file and a folder of images.

Contract: ``read()`` returns the next frame (a grayscale ``uint8`` image and its time ``t`` in
seconds on the source's time line) or raises :class:`~hsagait.errors.TrackingError` with a
one-line reason (camera gone, video ended, stale frame); ``close()`` releases the device and
may be called twice. The simulated overhead camera (:mod:`hsagait.sim.camera`) satisfies the
same contract; :func:`open_frame_source` builds any of them from a device, file or folder.
"""

from __future__ import annotations

import glob
import os
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np

from hsagait.config import CameraConfig
from hsagait.errors import TrackingError

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm")
VIDEO_SUFFIXES = (".mp4", ".avi", ".mkv", ".mov", ".m4v", ".webm", ".mpg", ".mpeg")


# The fix for a missing camera when the device came from the config; a command that has
# its own source option adds that option itself (see :class:`NoCameraError`).
CAMERA_DEVICE_HINT = "set camera.device in hsagait.yaml"


class SourceEnded(TrackingError):
    """A video file or image folder has no more frames."""


class NoCameraError(TrackingError):
    """No camera at the device tried (``device``); the message lists the cameras found.

    The message names no option: the caller knows whether the device came from
    ``camera.device`` or from its own option and adds the fitting hint.
    """

    def __init__(self, message: str, device: str | int) -> None:
        super().__init__(message)
        self.device = device


@dataclass(frozen=True)
class Frame:
    """One grayscale image (H x W, uint8) and its capture time (s, the source's time line)."""

    image: np.ndarray
    t: float


class FrameLike(Protocol):
    """Anything with an ``image`` and a time ``t`` (the sim camera's frames carry more)."""

    @property
    def image(self) -> np.ndarray: ...

    @property
    def t(self) -> float: ...


@runtime_checkable
class FrameSource(Protocol):
    """A source of frames; see the module docstring for the contract."""

    name: str

    def read(self) -> FrameLike: ...

    def close(self) -> None: ...


def to_gray(image: np.ndarray) -> np.ndarray:
    """A contiguous uint8 grayscale copy of a BGR, BGRA or gray image."""
    import cv2

    if image.ndim == 3 and image.shape[2] == 3:
        image = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
    elif image.ndim == 3 and image.shape[2] == 4:
        image = cv2.cvtColor(image, cv2.COLOR_BGRA2GRAY)
    elif image.ndim == 3 and image.shape[2] == 1:
        image = image[:, :, 0]
    if image.dtype != np.uint8:
        image = np.clip(image, 0, 255).astype(np.uint8)
    return np.ascontiguousarray(image)


def check_size(what: str, width: int, height: int, size: tuple[int, int] | None) -> None:
    """Refuse a frame of another size than the configured ``size`` (None: any size)."""
    if size is None or (width, height) == size:
        return
    raise TrackingError(
        f"{what} is {width}x{height} px, but camera.width x camera.height is "
        f"{size[0]}x{size[1]}: the camera's intrinsics apply only at that size; use frames of "
        f"that size, or calibrate for this one (`hsagait calibrate camera`)"
    )


def list_cameras() -> list[str]:
    """Video devices that exist on this machine (``/dev/video*``), sorted by index."""
    found = glob.glob("/dev/video*")

    def index(path: str) -> tuple[int, str]:
        tail = path.removeprefix("/dev/video")
        return (int(tail), path) if tail.isdigit() else (10**6, path)

    return sorted(found, key=index)


def _cameras_found() -> str:
    cameras = list_cameras()
    return ", ".join(cameras) if cameras else "none (no /dev/video* devices)"


# A network camera (or `hsagait virtual`) is opened by URL: http://, https://, rtsp://, ...
STREAM_OPEN_TIMEOUT_MS = 5000
STREAM_READ_TIMEOUT_MS = 5000


def is_stream_url(spec: str | int) -> bool:
    """True for a network stream's URL (``scheme://...``) as ``camera.device``."""
    return isinstance(spec, str) and "://" in spec


def shown_url(url: str) -> str:
    """``url`` with any password masked (``rtsp://user:***@host/...``), for messages."""
    scheme, _, rest = url.partition("://")
    credentials, at, host = rest.partition("@")
    if at and ":" in credentials.split("/", 1)[0]:
        return f"{scheme}://{credentials.split(':', 1)[0]}:***@{host}"
    return url


def _quietly_open(spec: str | int) -> Any:
    """cv2.VideoCapture(spec) without OpenCV's or FFmpeg's own log lines (our error says it).

    OpenCV's logging is silenced around the call; FFmpeg's (``[mov,mp4,...] moov atom not
    found``) only obeys ``OPENCV_FFMPEG_LOGLEVEL``, read when OpenCV first opens a file with
    FFmpeg, so it is set (to quiet, unless the user set it) before any capture opens. A
    stream URL is opened with FFmpeg and timeouts, so an unreachable camera fails in seconds.
    """
    os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")  # AV_LOG_QUIET
    import cv2

    def capture() -> Any:
        if is_stream_url(spec):
            timeouts = [
                cv2.CAP_PROP_OPEN_TIMEOUT_MSEC,
                STREAM_OPEN_TIMEOUT_MS,
                cv2.CAP_PROP_READ_TIMEOUT_MSEC,
                STREAM_READ_TIMEOUT_MS,
            ]
            return cv2.VideoCapture(spec, cv2.CAP_FFMPEG, timeouts)
        return cv2.VideoCapture(spec)

    logging = getattr(getattr(cv2, "utils", None), "logging", None)
    if logging is None:
        return capture()
    level = logging.getLogLevel()
    logging.setLogLevel(logging.LOG_LEVEL_SILENT)
    try:
        return capture()
    finally:
        logging.setLogLevel(level)


class CameraSource:
    """A camera device read by a grab thread that keeps only the newest frame.

    OpenCV buffers several frames, so a plain ``read()`` would hand out an old image; the
    thread grabs continuously and keeps the newest frame with its (monotonic) timestamp.
    ``read()`` returns a frame that arrived after it was called (so a pose taken when a gait
    ends shows the robot after the gait, as the simulated camera's next frame does, not a frame
    from during its last step); if none arrives within a few frame periods (dropped or late
    frames), the newest one not yet returned; it refuses frames older than
    ``camera.max_frame_age``.
    ``clock`` stamps the frames and judges their age (monotonic seconds; injectable so that
    tests need not wait on the wall clock).
    """

    def __init__(
        self,
        camera: CameraConfig,
        *,
        device: str | int | None = None,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        import cv2

        self.clock = clock
        self.camera = camera
        self.device: str | int = camera.device if device is None else device
        spec: str | int = self.device
        if isinstance(spec, str) and spec.isdigit():
            spec = int(spec)
        self.stream = is_stream_url(spec)
        shown = shown_url(spec) if isinstance(spec, str) else spec
        self.name = f"camera {shown}"
        what = f"index {spec}" if isinstance(spec, int) else str(shown)
        self._cap = _quietly_open(spec)
        if not self._cap.isOpened():
            self._cap.release()
            if self.stream:
                raise NoCameraError(
                    f"no video stream at {what}: check that the camera (or `hsagait virtual`) "
                    f"runs and serves that URL",
                    spec,
                )
            raise NoCameraError(f"no camera at {what}; cameras found: {_cameras_found()}", spec)
        self._cap.set(cv2.CAP_PROP_FRAME_WIDTH, camera.width)
        self._cap.set(cv2.CAP_PROP_FRAME_HEIGHT, camera.height)
        self._cap.set(cv2.CAP_PROP_FPS, camera.fps)
        self._lock = threading.Condition()
        self._latest: Frame | None = None
        self._returned_t = -np.inf
        self._error: str | None = None
        self._running = True
        try:
            self._check_mode(what)
        except BaseException:
            self._cap.release()
            raise
        # Not a daemon: a daemon thread still inside OpenCV's read when the interpreter exits is
        # ended by a forced unwind that OpenCV's catch-all swallows, and the process aborts
        # ("FATAL: exception not rethrown", exit 134). This one ends with the main thread and
        # releases the capture itself, and the interpreter waits for it before exiting.
        self._thread = threading.Thread(target=self._grab_loop, name=self.name)
        self._thread.start()

    def _check_mode(self, what: str) -> None:
        import cv2

        ok, image = self._cap.read()
        if not ok or image is None:
            raise TrackingError(
                f"camera at {what} opened but delivers no frames; cameras found: {_cameras_found()}"
            )
        self._latest = Frame(to_gray(image), self.clock())  # the first read may take it
        height, width = image.shape[:2]
        fps = float(self._cap.get(cv2.CAP_PROP_FPS) or 0.0)
        want = self.camera
        if (width, height) != (want.width, want.height):
            raise TrackingError(
                f"camera at {what} ignores the requested size: it delivers {width}x{height}, "
                f"config asks camera.width x camera.height = {want.width}x{want.height}; "
                f"choose a size the camera supports"
            )
        # Some backends report 0 fps; only a reported, different rate is an error. A stream's
        # rate cannot be asked for, and FFmpeg reports 25 fps for any MJPEG stream: not checked.
        if not self.stream and fps > 0 and abs(fps - want.fps) > 0.1 * want.fps:
            raise TrackingError(
                f"camera at {what} ignores the requested rate: it runs at {fps:g} fps, "
                f"config asks camera.fps = {want.fps:g}; choose a rate the camera supports"
            )

    def _grab_loop(self) -> None:
        try:
            self._grab_frames()
        finally:
            self._cap.release()  # in the thread that reads: never while a read is under way

    def _grab_frames(self) -> None:
        main = threading.main_thread()
        while self._running and main.is_alive():
            ok, image = self._cap.read()
            stamp = self.clock()
            if not self._running or not main.is_alive():
                break
            if not ok or image is None:
                with self._lock:
                    self._error = f"{self.name} stopped delivering frames (unplugged?)"
                    self._lock.notify_all()
                return
            frame = Frame(to_gray(image), stamp)
            with self._lock:
                self._latest = frame
                self._lock.notify_all()

    def read(self) -> Frame:
        """The newest frame: one arrived since this call, else (after the wait) the newest not
        yet returned; never one older than the age limit."""
        limit = self.camera.max_frame_age
        # Wait up to a few frame periods (at least the age limit) for a fresh frame.
        wait = max(limit, 3.0 / self.camera.fps)
        asked = self.clock()
        deadline = asked + wait
        with self._lock:
            while True:
                frame = self._latest
                now = self.clock()
                fresh = frame is not None and frame.t > self._returned_t and now - frame.t <= limit
                # Late or dropped frames: the newest one within the age limit will do.
                if frame is not None and fresh and (frame.t >= asked or now >= deadline):
                    self._returned_t = frame.t
                    return frame
                if self._error is not None:
                    raise TrackingError(self._error)
                if now >= deadline:
                    break
                self._lock.wait(timeout=min(deadline - now, 0.05))
        if frame is None or frame.t <= self._returned_t or now - frame.t <= limit:
            age = "no frame yet" if frame is None else f"newest frame is {now - frame.t:.2f} s old"
            raise TrackingError(
                f"{self.name}: no new frame within {wait:.2f} s ({age}); "
                f"check the camera connection"
            )
        raise TrackingError(
            f"{self.name}: stale frame refused: newest frame is {now - frame.t:.2f} s old, "
            f"limit camera.max_frame_age = {limit:g} s; check the camera connection and CPU load"
        )

    def close(self) -> None:
        """Stop the grab thread and wait for it to release the camera (one read: a frame
        period, or the stream's read timeout at most)."""
        self._running = False
        self._thread.join()


class _Numbered(Protocol):
    """A recorded source: frame ``count`` is stamped ``count / fps``; ``size`` is expected."""

    count: int
    fps: float
    size: tuple[int, int] | None


def _numbered_frame(image: np.ndarray, what: str, source: _Numbered) -> Frame:
    """The next frame of a recorded ``source`` (its size checked, named ``what`` if wrong)."""
    height, width = image.shape[:2]
    check_size(what, width, height, source.size)
    return Frame(to_gray(image), source.count / source.fps)


class VideoSource:
    """Frames of a video file; the time is the file's timestamp; a clear error at the end.

    With ``size`` (width, height; ``camera.width`` x ``camera.height``) a video of another
    frame size is refused: the calibrated intrinsics would not apply to it.
    """

    def __init__(self, path: Path, fps: float, size: tuple[int, int] | None = None) -> None:
        import cv2

        self.path = Path(path)
        self.name = f"video {self.path}"
        self.size = size
        if not self.path.is_file():
            raise TrackingError(f"{self.path}: video file not found")
        self._cap = _quietly_open(str(self.path))
        if not self._cap.isOpened():
            self._cap.release()
            raise TrackingError(f"{self.path}: cannot open as a video (unknown format?)")
        width = int(self._cap.get(cv2.CAP_PROP_FRAME_WIDTH) or 0)
        height = int(self._cap.get(cv2.CAP_PROP_FRAME_HEIGHT) or 0)
        if width > 0 and height > 0:  # some backends report 0 until the first frame
            try:
                check_size(f"video {self.path}: its frame", width, height, size)
            except TrackingError:
                self._cap.release()
                raise
        reported = float(self._cap.get(cv2.CAP_PROP_FPS) or 0.0)
        self.fps = reported if reported > 0 else fps
        self.count = 0

    def read(self) -> Frame:
        ok, image = self._cap.read()
        if not ok or image is None:
            raise SourceEnded(f"video {self.path} ended after {self.count} frames")
        frame = _numbered_frame(image, f"video {self.path}: frame {self.count}", self)
        self.count += 1
        return frame

    def close(self) -> None:
        self._cap.release()


class ImageFolderSource:
    """The images of a folder in name order, spaced at ``fps``; a clear error after the last.

    With ``size`` (width, height) an image of another size is refused, as in
    :class:`VideoSource`.
    """

    def __init__(self, folder: Path, fps: float, size: tuple[int, int] | None = None) -> None:
        self.folder = Path(folder)
        self.size = size
        self.name = f"images in {self.folder}"
        if not self.folder.is_dir():
            raise TrackingError(f"{self.folder}: image folder not found")
        self.files = sorted(p for p in self.folder.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)
        if not self.files:
            raise TrackingError(
                f"{self.folder}: no images ({', '.join(IMAGE_SUFFIXES)}) in this folder"
            )
        self.fps = fps
        self.count = 0

    def read(self) -> Frame:
        import cv2

        if self.count >= len(self.files):
            raise SourceEnded(f"image folder {self.folder}: all {len(self.files)} images read")
        path = self.files[self.count]
        image = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
        if image is None:
            raise TrackingError(f"{path}: cannot read as an image")
        frame = _numbered_frame(image, f"image {path}", self)
        self.count += 1
        return frame

    def close(self) -> None:
        self.count = len(self.files)


def open_frame_source(spec: str | int, camera: CameraConfig, *, any_size: bool = False) -> Any:
    """A camera (index, /dev path or stream URL), video file or image folder named by ``spec``.

    Video and image frames must be ``camera.width`` x ``camera.height`` (a camera is asked for
    that mode and refused if it ignores it) unless ``any_size``: camera calibration measures
    the size instead. The simulated camera needs a rig and is built by the rig factory.
    """
    if isinstance(spec, int) or (isinstance(spec, str) and spec.isdigit()):
        return CameraSource(camera, device=int(spec))
    if is_stream_url(spec):
        return CameraSource(camera, device=spec)
    path = Path(spec)
    if str(spec).startswith("/dev/"):
        return CameraSource(camera, device=str(spec))
    size = None if any_size else (camera.width, camera.height)
    if path.is_dir():
        return ImageFolderSource(path, camera.fps, size)
    if path.is_file():
        if path.suffix.lower() in IMAGE_SUFFIXES:
            raise TrackingError(f"{path}: a single image; pass the folder that holds the images")
        return VideoSource(path, camera.fps, size)
    raise TrackingError(
        f"source '{spec}': no such file or folder; expected a camera index, /dev/videoN, "
        f"a stream URL, a video file or an image folder (cameras found: {_cameras_found()})"
    )


def open_configured_camera(
    camera: CameraConfig, *, hint: str = CAMERA_DEVICE_HINT, any_size: bool = False
) -> Any:
    """The source ``camera.device`` names; a missing camera's error ends with ``hint``."""
    try:
        return open_frame_source(camera.device, camera, any_size=any_size)
    except NoCameraError as exc:
        raise NoCameraError(f"{exc}; {hint}", exc.device) from None
