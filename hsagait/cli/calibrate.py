"""`hsagait calibrate board|camera|tags`: ChArUco camera calibration and the tag check."""

from __future__ import annotations

import math
import time
from contextlib import ExitStack
from pathlib import Path
from typing import Any

import typer
from rich.table import Table

from hsagait.cli import common, parsing
from hsagait.cli.layout import folding
from hsagait.cli.track import SOURCE_HELP, open_source
from hsagait.config import USER_CONFIG_NAME
from hsagait.errors import TrackingError, check_whole, command_line
from hsagait.factory import is_simulated_source, rig_identity
from hsagait.fileio import atomic_write_bytes, check_output_path

calibrate_app = parsing.Typer(
    help="Calibrate the camera from a ChArUco board, print a board, check the tags.",
    no_args_is_help=True,
)

COLUMNS = typer.Option(7, "--columns", help="Board squares across.")
ROWS = typer.Option(5, "--rows", help="Board squares down.")
SQUARE = typer.Option(0.035, "--square", help="Square side in metres (as printed).")
MARKER = typer.Option(0.026, "--marker", help="Marker side in metres (as printed).")
DICTIONARY = typer.Option("DICT_5X5_100", "--dictionary", help="ArUco dictionary of the board.")


def _spec(columns: int, rows: int, square: float, marker: float, dictionary: str) -> Any:
    from hsagait.tracking.calibration import BoardSpec

    return BoardSpec(columns, rows, square, marker, dictionary)


# How to calibrate without a real camera: the virtual HSABot holds a board under its camera.
NO_BOARD = (
    "the simulated camera shows no calibration board: run "
    f"{command_line('virtual', '--board', '--write-config', 'virtual.yaml')} and, while it "
    f"runs, {command_line('--config', 'virtual.yaml', 'calibrate', 'camera')}"
)

# Lossless formats OpenCV writes (a JPEG's artefacts blur the marker edges of a printout).
BOARD_SUFFIXES = (".png", ".tif", ".tiff", ".bmp", ".pgm")


@calibrate_app.command("board")
def board(
    output: Path = typer.Option(
        Path("charuco-board.png"),
        "--out",
        "--output",
        "-o",
        help=f"Image to write; the format follows the extension ({', '.join(BOARD_SUFFIXES)}).",
    ),
    dpi: float = typer.Option(300.0, "--dpi", help="Print resolution (dots per inch)."),
    columns: int = COLUMNS,
    rows: int = ROWS,
    square: float = SQUARE,
    marker: float = MARKER,
    dictionary: str = DICTIONARY,
) -> None:
    """Write a printable ChArUco board image (print at 100 %, then measure a square)."""
    import cv2

    from hsagait.tracking.calibration import board_image

    if not 50 <= dpi <= 2400:
        raise TrackingError(f"--dpi: value {dpi:g} is outside [50, 2400]")
    suffix = output.suffix.lower()
    if suffix not in BOARD_SUFFIXES:
        raise TrackingError(
            f"--out: {output} has extension '{output.suffix}'; allowed: {', '.join(BOARD_SUFFIXES)}"
        )
    common.note_created(check_output_path(output, f"--out {output}", TrackingError))
    spec = _spec(columns, rows, square, marker, dictionary)
    image = board_image(spec, dpi=dpi)
    ok, data = cv2.imencode(suffix, image)
    if not ok:
        raise TrackingError(f"--out: OpenCV cannot encode the board as {suffix} for {output}")
    try:
        atomic_write_bytes(output, data.tobytes())
    except OSError as exc:
        raise TrackingError(f"--out {output}: cannot write ({exc.strerror or exc})") from None
    w_mm = 25.4 * image.shape[1] / dpi
    h_mm = 25.4 * image.shape[0] / dpi
    common.console.print(
        f"wrote {output}: {columns}x{rows} squares of {1000 * square:g} mm, markers "
        f"{1000 * marker:g} mm ({dictionary}); {image.shape[1]}x{image.shape[0]} px = "
        f"{w_mm:.0f} x {h_mm:.0f} mm at {dpi:g} dpi. Print at 100 % and check a square's size."
    )


def _views(frame_source: Any, spec: Any, wanted: int, interval: float, timeout: float) -> list[Any]:
    """Board views: every image of a folder; else frames ``interval`` s apart showing the board."""
    from hsagait.tracking.calibration import find_board
    from hsagait.tracking.frames import ImageFolderSource, SourceEnded

    views: list[Any] = []
    if isinstance(frame_source, ImageFolderSource):
        for _ in frame_source.files:
            views.append(frame_source.read().image)
        return views
    last_t = -math.inf
    started = time.monotonic()
    while len(views) < wanted and time.monotonic() - started < timeout:
        try:
            frame = frame_source.read()
        except SourceEnded:
            break
        if frame.t - last_t < interval:
            continue
        found = find_board(frame.image, spec)
        if found is None:
            continue
        last_t = frame.t
        views.append(frame.image)
        common.err_console.print(f"view {len(views)}/{wanted}: {len(found[0])} corners")
    return views


@calibrate_app.command("camera")
def camera(
    ctx: typer.Context,
    source: str = typer.Option("camera", "--source", "-s", help=SOURCE_HELP),
    views: int = typer.Option(20, "--views", help="Board views to collect from a camera or video."),
    min_views: int = typer.Option(6, "--min-views", help="Fewest usable views accepted."),
    interval: float = typer.Option(0.7, "--interval", help="Seconds between collected views."),
    timeout: float = typer.Option(180.0, "--timeout", help="Give up collecting after this (s)."),
    write: bool = typer.Option(True, "--write/--no-write", help="Write the result to the config."),
    columns: int = COLUMNS,
    rows: int = ROWS,
    square: float = SQUARE,
    marker: float = MARKER,
    dictionary: str = DICTIONARY,
) -> None:
    """Calibrate intrinsics and distortion from ChArUco views; write them to the robot config."""
    from hsagait.tracking.calibration import calibrate, write_calibration

    if min_views < 3:
        raise TrackingError(f"--min-views: value {min_views} must be at least 3")
    if views < min_views and not Path(source).is_dir():  # a folder gives all its images
        raise TrackingError(
            f"--views: value {views} is below --min-views {min_views}; collect at least that many"
        )
    if not 0 <= interval <= 60:
        raise TrackingError(f"--interval: value {interval:g} is outside [0, 60] s")
    if timeout <= 0:
        raise TrackingError(f"--timeout: value {timeout:g} must be > 0 s")
    spec = _spec(columns, rows, square, marker, dictionary)
    config = common.resolve_config(ctx)
    target = common.state(ctx).config_path or Path.cwd() / USER_CONFIG_NAME
    if write:  # before any view is collected
        common.note_created(
            check_output_path(target, f"config file {target}", TrackingError, history=False)
        )
    if is_simulated_source(source):
        raise TrackingError(f"--source sim: {NO_BOARD}, or give a folder of board views")
    with ExitStack() as stack:
        # Any frame size: the calibration measures it (and writes camera.width/height).
        try:
            frame_source = open_source(ctx, config, source, stack, any_size=True)
        except TrackingError as exc:
            if rig_identity(config).seed is None:  # a real robot: its camera is a real one
                raise
            # The configured robot is the simulator: its camera is the virtual robot's.
            raise TrackingError(f"{exc.template}; {NO_BOARD}", fields=exc.fields) from None
        images = _views(frame_source, spec, views, interval, timeout)
    result = calibrate(images, spec, min_views=min_views)
    common.console.print(calibration_table(result))
    if result.rms > 1.0:
        common.err_console.print(
            f"warning: reprojection error {result.rms:.2f} px is high; check --square/--marker "
            f"against the printed board and use sharper views"
        )
    if write:
        kept = write_calibration(target, result)
        common.console.print(
            f"wrote camera intrinsics and distortion to {target}" + common.kept_note(kept),
            markup=False,
            soft_wrap=True,
        )


# What each calibrated figure is (a row each: the table stays narrow at any terminal width).
INTRINSICS = (
    ("fx px", "focal length along x"),
    ("fy px", "focal length along y"),
    ("cx px", "principal point x"),
    ("cy px", "principal point y"),
)
DISTORTION = (
    ("k1", "radial distortion"),
    ("k2", "radial distortion"),
    ("p1", "tangential distortion"),
    ("p2", "tangential distortion"),
    ("k3", "radial distortion"),
)


def calibration_table(result: Any) -> Table:
    """The calibrated intrinsics, distortion and reprojection error, a row each."""
    table = Table(title=f"camera calibration from {result.views} views ({result.corners} corners)")
    table.add_column("")
    table.add_column("value", justify="right")
    table.add_column("what")
    values = (result.fx, result.fy, result.cx, result.cy)
    for (name, what), value in zip(INTRINSICS, values, strict=True):
        table.add_row(name, f"{value:.2f}", what)
    d = [*result.distortion, *[0.0] * 5][:5]
    for (name, what), value in zip(DISTORTION, d, strict=True):
        table.add_row(name, f"{value:+.5f}", what)
    table.add_row("reprojection px", f"{result.rms:.3f}", "RMS error of the board corners")
    return folding(table)


@calibrate_app.command("tags")
def tags(
    ctx: typer.Context,
    source: str = typer.Option("camera", "--source", "-s", help=SOURCE_HELP),
    frames: int = typer.Option(30, "--frames", "-n", help="Frames to look at."),
) -> None:
    """Check that both tags are seen; print their sizes, blur, the table frame and the tilt."""
    from hsagait.factory import frames_config
    from hsagait.tracking.calibration import check_tags, tilt_advice
    from hsagait.tracking.frames import SourceEnded

    check_whole("frames", frames, TrackingError)
    resolved = common.resolve_config(ctx)
    config = frames_config(resolved, source)  # the camera model of the frames' source
    t = config.tags
    with ExitStack() as stack:
        frame_source = open_source(ctx, resolved, source, stack)

        def read_frames() -> Any:
            for _ in range(frames):
                try:
                    yield frame_source.read()
                except SourceEnded:
                    return

        report = check_tags(read_frames(), config)
    table = Table(title=f"tags over {report.frames} frames")
    for col in ("tag", "id", "seen", "size mm (config)", "measured", "blur px"):
        table.add_column(col, justify="left" if col == "tag" else "right")
    origin_note = (
        f"{report.origin_side_px:.1f} px side" if report.origin_side_px is not None else "-"
    )
    robot_note = f"{1000 * report.robot_size:.2f} mm" if report.robot_size is not None else "-"
    for role, tag_id, size, note in (
        ("origin", t.origin_id, t.origin_size, origin_note),
        ("robot", t.robot_id, t.robot_size, robot_note),
    ):
        blur = report.blur.get(role)
        table.add_row(
            role,
            str(tag_id),
            f"{report.seen[role]}/{report.frames}",
            f"{1000 * size:g}",
            note,
            "-" if blur is None else f"{blur:.2f}",
        )
    common.console.print(table)
    if report.blur:
        common.console.print(
            f"blur: Gaussian sigma of the tag edges, median over the frames; frames over "
            f"tags.max_blur = {t.max_blur:.2f} px are refused"
        )
    if report.camera_position is not None and report.table_yaw is not None:
        x, y, z = report.camera_position
        common.console.print(
            f"table frame: origin tag id {t.origin_id}; camera {1000 * z:.1f} mm above the "
            f"table at x {1000 * x:+.1f} mm, y {1000 * y:+.1f} mm; table x axis at "
            f"{math.degrees(report.table_yaw):+.2f} deg to the image x axis"
        )
    if report.tilt is not None:
        common.console.print(tilt_advice(report.tilt, config.camera.tilt))
    if report.pose is not None:
        x, y, th = report.pose
        common.console.print(
            f"robot at x {1000 * x:+.1f} mm, y {1000 * y:+.1f} mm, "
            f"theta {math.degrees(th):+.2f} deg"
        )
    if report.problems:
        raise TrackingError("; ".join(report.problems))
    common.console.print("both tags seen")


def register(app: typer.Typer) -> None:
    app.add_typer(calibrate_app, name="calibrate")
