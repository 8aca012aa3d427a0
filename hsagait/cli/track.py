"""`hsagait track`: live AprilTag poses from the camera, a video, an image folder or the sim."""

from __future__ import annotations

import math
import os
import tempfile
import time
from collections import deque
from contextlib import ExitStack
from pathlib import Path
from typing import Any

import typer
from rich.live import Live
from rich.table import Table

from hsagait.cli import common
from hsagait.config import RobotConfig
from hsagait.errors import TrackingError, check_whole
from hsagait.fileio import atomic_write_text, check_output_path
from hsagait.interfaces import Pose

SOURCE_HELP = (
    "camera (camera.device), a camera index or /dev/videoN, a video FILE, an image DIR, or sim."
)


def open_source(
    ctx: typer.Context,
    config: RobotConfig,
    source: str,
    stack: ExitStack,
    *,
    any_size: bool = False,
) -> Any:
    """The frame source named by ``--source``; closed by ``stack``."""
    from hsagait.factory import open_frames
    from hsagait.tracking.frames import CAMERA_DEVICE_HINT

    frames = open_frames(
        config, source, camera_hint=f"{CAMERA_DEVICE_HINT} or pass --source", any_size=any_size
    )
    stack.callback(frames.close)
    return frames


def _pose_table(
    rows: deque[tuple[float, Any, str]], rate: float, frames: int, missed: int
) -> Table:
    table = Table(title=f"tracking: {frames} frames, {rate:.1f} frames/s, {missed} without a pose")
    for col in ("t s", "x mm", "y mm", "θ deg", "quality", "note"):
        table.add_column(col, justify="left" if col == "note" else "right")
    for t, pose, note in rows:
        if pose is None:
            table.add_row(f"{t:.3f}", "-", "-", "-", "-", note)
        else:
            table.add_row(
                f"{t:.3f}",
                f"{1000 * pose.x:+.2f}",
                f"{1000 * pose.y:+.2f}",
                f"{math.degrees(pose.theta):+.3f}",
                f"{pose.quality:.2f}",
                note,
            )
    return table


def _readable(path: Path) -> None:
    """Give a file made by mkstemp (mode 0600) the usual permissions (0666 less the umask)."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(path, 0o666 & ~umask)


class _VideoOut:
    """An mp4v video written to a temporary file and renamed into place when complete."""

    def __init__(self, path: Path, fps: float) -> None:
        self.path = Path(path)
        self.fps = fps
        self.writer: Any = None
        folder = self.path.parent if str(self.path.parent) else Path(".")
        common.note_created(
            check_output_path(
                self.path, f"{{annotate}} {self.path}", TrackingError, fields=("annotate",)
            )
        )
        fd, tmp = tempfile.mkstemp(
            prefix=f".{self.path.stem}.", suffix=self.path.suffix or ".mp4", dir=folder
        )
        os.close(fd)
        self.tmp = Path(tmp)

    def write(self, image: Any) -> None:
        import cv2

        if self.writer is None:
            h, w = image.shape[:2]
            self.writer = cv2.VideoWriter(
                str(self.tmp), cv2.VideoWriter.fourcc(*"mp4v"), self.fps, (w, h)
            )
            if not self.writer.isOpened():
                raise TrackingError(f"--annotate: cannot write an mp4v video to {self.path}")
        self.writer.write(image)

    def finish(self) -> None:
        if self.writer is not None:
            self.writer.release()
            _readable(self.tmp)
            os.replace(self.tmp, self.path)
        else:
            self.tmp.unlink(missing_ok=True)

    def abandon(self) -> None:
        if self.writer is not None:
            self.writer.release()
        self.tmp.unlink(missing_ok=True)


PIPE_INTERVAL = 0.5  # s of frame time between pose lines when the output is not a terminal
CSV_HEADER = "frame,t,x,y,theta,quality"


def _pose_line(index: int, t: float, pose: Any, note: str) -> str:
    """One frame as a line, for output that is not a terminal (a pipe, a file)."""
    if pose is None:
        return f"frame {index} t {t:.3f} s: no pose ({note or 'robot tag not seen'})"
    return (
        f"frame {index} t {t:.3f} s: x {1000 * pose.x:+.2f} mm, y {1000 * pose.y:+.2f} mm, "
        f"θ {math.degrees(pose.theta):+.3f} deg, quality {pose.quality:.2f}"
    )


def track(
    ctx: typer.Context,
    source: str = typer.Option("camera", "--source", "-s", help=SOURCE_HELP),
    csv: Path | None = typer.Option(
        None, "--csv", help="Write frame, t, x, y, theta, quality per frame with a pose."
    ),
    annotate_to: Path | None = typer.Option(
        None, "--annotate", help="Write an annotated video (mp4v) to FILE.mp4."
    ),
    frames: int | None = typer.Option(None, "--frames", "-n", help="Stop after N frames."),
    seed: int | None = common.SEED_OPTION,
    view: str | None = common.VIEW_OPTION,
) -> None:
    """Track the robot: a live table of poses with frame rate and quality (on a terminal;
    piped, a pose line every half second of frames)."""
    from hsagait.factory import frames_config
    from hsagait.tracking import Tracker
    from hsagait.tracking.annotate import annotate
    from hsagait.tracking.frames import SourceEnded

    if frames is not None:
        check_whole("frames", frames, TrackingError)
    if csv is not None:
        common.note_created(
            check_output_path(csv, f"{{csv}} {csv}", TrackingError, fields=("csv",))
        )
    resolved = common.resolve_config(ctx, seed=seed)
    config = frames_config(resolved, source)  # the camera model of the frames' source
    rows: deque[tuple[float, Any, str]] = deque(maxlen=12)
    lines = [CSV_HEADER]
    trail: deque[tuple[float, float]] = deque(maxlen=2000)
    count = missed = 0
    rate = 0.0
    ended = ""
    live_view = common.console.is_terminal
    printed_at = -math.inf  # frame time of the last pose line (not a terminal)
    video = _VideoOut(annotate_to, config.camera.fps) if annotate_to is not None else None
    interrupted = False
    try:
        with ExitStack() as stack:
            # The source first: a bad --source opens (and leaves) no recording.
            frame_source = open_source(ctx, resolved, source, stack)
            shown = stack.enter_context(common.view_session(view, config, "track"))
            tracker = Tracker(config)  # refuses an uncalibrated camera
            started = time.perf_counter()
            live = (
                stack.enter_context(
                    Live(
                        _pose_table(rows, rate, count, missed),
                        console=common.console,
                        refresh_per_second=4,
                    )
                )
                if live_view
                else None
            )
            while frames is None or count < frames:
                try:
                    frame = frame_source.read()
                except SourceEnded as exc:
                    ended = str(exc)
                    break
                result = tracker.process(frame)
                index = count
                count += 1
                pose = result.pose
                if shown is not None:
                    shown.frame(frame.image, result)
                    if pose is not None:
                        shown.pose(Pose(pose.x, pose.y, pose.theta, pose.t, pose.quality))
                if pose is None:
                    missed += 1
                    rows.append((frame.t, None, result.problem or ""))
                else:
                    trail.append((pose.x, pose.y))
                    rows.append((frame.t, pose, result.note))
                    lines.append(
                        f"{index},{frame.t:.4f},{pose.x:.6f},{pose.y:.6f},{pose.theta:.6f},"
                        f"{pose.quality:.3f}"
                    )
                if video is not None:
                    video.write(
                        annotate(
                            frame.image,
                            result,
                            tracker.model,
                            config.tags.robot_height,
                            list(trail),
                        )
                    )
                rate = count / max(time.perf_counter() - started, 1e-9)
                if live is not None:
                    live.update(_pose_table(rows, rate, count, missed))
                elif frame.t - printed_at >= PIPE_INTERVAL:
                    printed_at = frame.t
                    common.console.print(
                        _pose_line(index, frame.t, pose, result.problem or ""),
                        markup=False,
                        soft_wrap=True,
                    )
                    common.console.file.flush()
    except KeyboardInterrupt:  # the way to end a live view: the summary and files follow
        _, code = common.interrupted()
        ended = "stopped (SIGTERM)" if code == common.EXIT_TERMINATED else "stopped (Ctrl-C)"
        interrupted = True
    except BaseException:
        if video is not None:
            video.abandon()
        raise
    if video is not None:
        video.finish()
    if csv is not None:
        try:
            atomic_write_text(csv, "\n".join(lines) + "\n")
            _readable(csv)
        except OSError as exc:
            raise TrackingError(
                f"{{csv}} {csv}: cannot write ({exc.strerror or exc}); {count} frames tracked",
                fields=("csv",),
            ) from None
    summary = f"{count} frames, {count - missed} poses, {rate:.1f} frames/s"
    if ended:
        summary += f"; {ended}"
    common.console.print(summary)
    if csv is not None:
        common.console.print(f"wrote {csv}")
    if video is not None and count:
        common.console.print(f"wrote {annotate_to}")
    if interrupted:  # exit 130 / 143 as every command (hsagait.cli.app)
        raise common.Interrupted("tracking stopped, camera closed")


def register(app: typer.Typer) -> None:
    app.command()(track)
