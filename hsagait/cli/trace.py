"""`hsagait trace letter|shape|path` (closed or open loop) and `hsagait goto X Y`."""

from __future__ import annotations

import functools
import inspect
import math
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import typer

from hsagait.cli import common, parsing
from hsagait.cli.record import (
    RECORD_OPTION,
    check_record,
    record_session,
    recorded,
    trace_rows,
)
from hsagait.config import RobotConfig
from hsagait.errors import TraceError, command_line
from hsagait.fileio import check_output_path
from hsagait.library import user_folder
from hsagait.rig import Rig
from hsagait.trace import TraceInterrupted, TraceResult, TraceStopped, load_library
from hsagait.trace.controllers import CONTROLLERS, PAPER, PREDICTIVE, check_path_for, trace
from hsagait.trace.library import GAIT_NAMES, GaitLibrary, MissingGait
from hsagait.trace.navigate import Navigator, check_target
from hsagait.trace.openloop import check_plan, open_loop_gaits, require_velocities, trace_open_loop
from hsagait.trace.paths import (
    DEFAULT_LETTER_HEIGHT,
    Polyline,
    check_in_workspace,
    check_letter_size,
    check_placement,
    known_letters,
    letter,
    load_path,
    path_length,
    place,
)
from hsagait.trace.plots import check_plot_path, plot_trace
from hsagait.trace.scheduler import check_trace_settings
from hsagait.trace.session import Observer
from hsagait.trace.shapes import DEFAULT_RADIUS, SHAPES
from hsagait.trace.shapes import shape as built_in_shape

if TYPE_CHECKING:
    from hsagait.export.record import Recording
    from hsagait.view import View

trace_app = parsing.Typer(
    help="Trace a letter, a smooth shape or a polyline with the six-gait library (closed loop "
    "by default).",
    no_args_is_help=True,
)

OPEN_LOOP_OPTION = typer.Option(
    False, "--open-loop", help="Play a sequence planned from stored velocities, no feedback."
)
GAITS_OPTION = typer.Option(
    None,
    "--gaits",
    help="Folder of the six library gaits (default: config files.gaits_dir, gaits, and the "
    "shipped library for those it lacks).",
)
LOG_OPTION = typer.Option(
    None, "--log", help="Pose log CSV (default: trace-<name>.csv in config files.logs_dir, logs)."
)
PLOT_OPTION = typer.Option(
    None,
    "--plot",
    help="Target vs actual PNG (default: trace-<name>.png in config files.logs_dir, logs).",
)
TOLERANCE_OPTION = typer.Option(
    None,
    "--tolerance",
    help="Drift tolerance: X Y THETA in m, m, rad (default: config trace.tolerance); the "
    "predictive controller scales its costs by it.",
)
CHECK_OPTION = typer.Option(
    None,
    "--check-every",
    help="Gait cycles between drift checks (threshold and paper controllers, open loop; "
    "default: config, 4).",
)
PLAN_OPTION = typer.Option(
    None,
    "--plan",
    help="Open loop only (default primary). primary: primary gaits for the cycles their "
    "stored speed needs, drift ignored (the paper's); model: the closed-loop scheduler run "
    "on the stored mean velocities, drift included, then played blind; aimed: primary gaits "
    "only, each stroke aimed so that the gait's arc (its drift included) ends at the "
    "stroke's end.",
)
CONTROLLER_OPTION = typer.Option(
    PREDICTIVE,
    "--controller",
    help=f"Closed loop: {', '.join(CONTROLLERS)}. predictive: a gait chosen every cycle from "
    "the predicted error (follows curves); threshold: drift checked every --check-every "
    "cycles and corrected near the tolerance; paper: the paper's rule exactly.",
)
PAPER_RULE_OPTION = typer.Option(
    False, "--paper-rule", help="The paper's closed-loop rule exactly (= --controller paper)."
)
AGE_OPTION = typer.Option(
    None, "--age", help="Simulator only: wear the robot by this many hours of walking first."
)


def _place_option(default: str) -> Any:  # typer's options are typed Any to serve as defaults
    return typer.Option(
        default,
        "--place",
        help="center: centred in the cage; robot: first point at the robot; "
        "table: coordinates as given.",
    )


@dataclass(frozen=True)
class _Options:
    """The options every trace command shares."""

    open_loop: bool
    plan: str | None
    gaits: Path | None
    log: Path | None
    plot: Path | None
    tolerance: tuple[float, float, float] | None
    check_every: int | None
    controller: str
    age: float | None
    robot: str | None
    seed: int | None
    realtime: bool | None
    view: str | None
    ignore_online: bool = False
    record: Path | None = None


def _library(
    gaits: Path | None,
    config: RobotConfig,
    needed: tuple[str, ...],
    ignore_online: bool,
) -> GaitLibrary:
    """The library gaits the trace needs; a missing one names the command that makes it.
    (What it says of them, :func:`_say`, waits until every check has passed.)"""
    gaits = user_folder(config) if gaits is None else gaits
    try:
        return load_library(gaits, config, needed, online=not ignore_online)
    except MissingGait as exc:
        raise TraceError(
            f"gait '{exc.name}' is missing from the library: {gaits / (exc.name + '.yaml')} "
            f"not found; make it with {command_line('search', '--reward', exc.name)} (or all "
            "six with `hsagait search --reward all`)"
        ) from None


def _say(library: GaitLibrary, config: RobotConfig) -> None:
    """Which gaits come from the shipped library, which velocities from online estimates,
    which gaits have drifted: said once every check has passed (one line for bad input)."""
    common.print_notes(library.notes(config).lines())


def _run(
    ctx: typer.Context,
    *,
    label: str,
    shape: Polyline,
    placement: str,
    o: _Options,
    letter_size: tuple[str, float] | None = None,
    sized: bool = True,
) -> None:
    check_trace_settings(o.tolerance, o.check_every)
    check_placement(placement)
    check_plan(o.plan, o.open_loop)
    plan = o.plan or "primary"
    config = common.resolve_config(ctx, robot=o.robot, seed=o.seed, realtime=o.realtime)
    needed = open_loop_gaits(plan) if o.open_loop else GAIT_NAMES
    library = _library(o.gaits, config, needed, o.ignore_online)
    if o.open_loop:
        require_velocities(library, needed)
    else:
        check_path_for(o.controller, shape, library, label)
    if letter_size is not None:
        check_letter_size(
            *letter_size,
            config.workspace,
            o.tolerance if o.tolerance is not None else config.trace.tolerance,
        )
    if placement != "robot":
        path = place(shape, placement, config.workspace)
        check_in_workspace(path, config.workspace, label, sized=sized)
    stem = f"trace-{label}{'-open' if o.open_loop else ''}"
    check_record(o.record)
    log_path, plot_path = _outputs(o.log, o.plot, stem, config)
    _say(library, config)
    with _rig(ctx, config, o.view, f"trace {label}", o.age, o.record) as (rig, shown, recording):
        if placement == "robot":
            here = rig.poses.pose()
            path = place(shape, "robot", config.workspace, (here.x, here.y))
            check_in_workspace(path, config.workspace, label, sized=sized)
        for hearer in (shown, recording):
            if hearer is not None:
                hearer.target_path(path)
        on_row = trace_rows(shown, recording)
        mode = "open loop" if o.open_loop else f"closed loop ({o.controller})"
        common.err_console.print(
            f"tracing {label}: {len(path)} points, {path_length(path):.3f} m, {mode} on {rig.label}"
        )
        with _reporting_stops(label, plot_path, config):
            if o.open_loop:
                result = trace_open_loop(
                    rig, path, library, plan=plan, tolerance=o.tolerance,
                    check_every=o.check_every, log_path=log_path, observer=_observer(ctx),
                    on_row=on_row,
                )  # fmt: skip
            else:
                result = trace(
                    rig, path, library, controller=o.controller, tolerance=o.tolerance,
                    check_every=o.check_every, log_path=log_path, observer=_observer(ctx),
                    on_row=on_row,
                )  # fmt: skip
    _report(result, label, plot_path, config)
    if common.report_online(result.online, config):
        raise typer.Exit(1)


def _outputs(
    log: Path | None, plot: Path | None, stem: str, config: RobotConfig
) -> tuple[Path, Path]:
    """The pose log and the plot (default: STEM.csv, STEM.png beside the other run outputs,
    in config files.logs_dir), checked before the robot moves: both can be written (missing
    folders are made, and said)."""
    log_path = log if log is not None else config.files.logs_dir / f"{stem}.csv"
    plot_path = plot if plot is not None else config.files.logs_dir / f"{stem}.png"
    made = check_output_path(log_path, f"{{log}} {log_path}", TraceError, fields=("log",))
    try:
        made_for_plot = check_plot_path(plot_path)
    except TraceError:
        if made is not None:  # refused: leave no folder behind either
            _remove_empty(log_path.parent, made)
        raise
    common.note_created(made)
    common.note_created(made_for_plot)
    return log_path, plot_path


def _remove_empty(folder: Path, top: Path) -> None:
    """Remove ``folder`` and the folders above it up to ``top`` while they are empty."""
    while True:
        try:
            folder.rmdir()
        except OSError:
            return
        if folder == top or folder.parent == folder:
            return
        folder = folder.parent


@contextmanager
def _rig(
    ctx: typer.Context,
    config: RobotConfig,
    view: str | None,
    what: str,
    age: float | None,
    record: Path | None = None,
) -> Iterator[tuple[Rig, View | None, Recording | None]]:
    """The rig (aged first if asked), shown in the live view and recorded if asked."""
    with (
        common.view_session(view, config, what) as shown,
        record_session(record, config) as recording,
        common.open_rig(ctx, config) as base,
    ):
        common.age_rig(base, age)
        yield recorded(common.viewed(base, shown), recording), shown, recording


@contextmanager
def _reporting_stops(label: str, plot_path: Path, config: RobotConfig) -> Iterator[None]:
    """A run stopped for safety or interrupted says what it kept, then goes on stopping."""
    try:
        yield
    except TraceStopped as stop:
        # The stop reason goes out once, as the app's `error:` line (exit 1).
        _report(stop.result, label, plot_path, config)
        raise
    except TraceInterrupted as interrupt:
        # One line saying what was kept; the app then reports the interrupt (exit 130).
        _report_interrupt(interrupt.result, label, plot_path, config)
        raise


def _observer(ctx: typer.Context) -> Observer | None:
    """Where a trace tells what it does: stderr with --verbose, nowhere otherwise."""
    return common.err_console.print if common.state(ctx).verbose else None


def _plot(result: TraceResult, label: str, plot_path: Path, config: RobotConfig) -> Path | None:
    """Plot a run that logged anything; return where the previous plot was kept."""
    s = result.summary
    errors = (
        f"RMS {1000 * s.rms_cross_track:.1f} mm, max {1000 * s.max_cross_track:.1f} mm"
        if s.samples
        else "no pose on the path"
    )
    partial = " (partial)" if s.stopped else ""
    what = label if s.mode == label else f"{label}, {s.mode}"  # goto's mode is 'goto'
    title = f"{what}{partial}: {errors}, {s.corrections} corrections"
    return plot_trace(
        [(s.mode, result.log)],
        plot_path,
        config.workspace,
        title,
        keep=config.files.history_versions,
    )


def _kept(backup: Path | None) -> str:
    return f" (previous kept as {backup})" if backup is not None else ""


def _report(result: TraceResult, label: str, plot_path: Path, config: RobotConfig) -> None:
    plot_backup = _plot(result, label, plot_path, config) if result.log.rows else None
    for line in result.summary.lines(with_stop=False):
        common.console.print(line)
    _print_files(result, plot_path if result.log.rows else None, plot_backup)
    if result.summary.stopped:
        common.report_online(
            result.online, config
        )  # the stop is the error; the estimates were kept


def _print_files(result: TraceResult, plot_path: Path | None, plot_backup: Path | None) -> None:
    """Where the pose log and the plot went (and their previous versions)."""
    if result.log_path is not None:
        common.console.print(
            f"pose log: {result.log_path}{_kept(result.log_backup)}", markup=False, soft_wrap=True
        )
    if plot_path is not None:
        common.console.print(f"plot: {plot_path}{_kept(plot_backup)}", markup=False, soft_wrap=True)


def _report_interrupt(
    result: TraceResult, label: str, plot_path: Path, config: RobotConfig
) -> None:
    if result.log_path is None:
        common.err_console.print("nothing logged yet; no files written", soft_wrap=True)
        common.report_online(result.online, config)
        return
    try:
        plot_backup = _plot(result, label, plot_path, config)
        plotted = f", plot {plot_path}{_kept(plot_backup)}"
    except TraceError as exc:
        plotted = f"; no plot ({exc})"
    common.err_console.print(
        f"partial pose log: {result.log_path}{_kept(result.log_backup)}{plotted}",
        markup=False,
        soft_wrap=True,
    )
    common.report_online(result.online, config)


def _options(
    open_loop: bool = OPEN_LOOP_OPTION,
    plan: str | None = PLAN_OPTION,
    gaits: Path | None = GAITS_OPTION,
    log: Path | None = LOG_OPTION,
    plot: Path | None = PLOT_OPTION,
    tolerance: tuple[float, float, float] | None = TOLERANCE_OPTION,
    check_every: int | None = CHECK_OPTION,
    controller: str = CONTROLLER_OPTION,
    paper_rule: bool = PAPER_RULE_OPTION,
    age: float | None = AGE_OPTION,
    robot: str | None = common.ROBOT_OPTION,
    seed: int | None = common.SEED_OPTION,
    realtime: bool | None = common.REALTIME_OPTION,
    view: str | None = common.VIEW_OPTION,
    ignore_online: bool = common.IGNORE_ONLINE_OPTION,
    record: Path | None = RECORD_OPTION,
) -> _Options:
    """The options every trace command shares (its parameters are those options)."""
    if paper_rule and controller not in (PREDICTIVE, PAPER):
        raise TraceError(
            f"--paper-rule is --controller paper; it cannot go with --controller {controller}"
        )
    return _Options(
        open_loop, plan, gaits, log, plot, tolerance, check_every,
        PAPER if paper_rule else controller, age, robot, seed, realtime, view, ignore_online,
        record,
    )  # fmt: skip


def _with_options(command: Callable[..., None]) -> Callable[..., None]:
    """``command(..., o=_Options)`` as a Typer command: its own parameters (but ``o``), then
    the options of :func:`_options`, which become the ``o`` it is called with."""
    own = inspect.signature(command)
    shared = inspect.signature(_options)

    @functools.wraps(command)
    def run(**given: Any) -> None:
        o = _options(**{name: given.pop(name) for name in shared.parameters})
        command(**given, o=o)

    parameters = [p for p in own.parameters.values() if p.name != "o"]
    # Typer reads the command's parameters from its signature and annotations.
    run.__signature__ = own.replace(  # type: ignore[attr-defined]
        parameters=[*parameters, *shared.parameters.values()]
    )
    annotations = {k: v for k, v in command.__annotations__.items() if k != "o"}
    run.__annotations__ = annotations | {
        k: v for k, v in _options.__annotations__.items() if k != "return"
    }
    return run


@trace_app.command("letter")
@_with_options
def letter_cmd(
    ctx: typer.Context,
    name: str = typer.Argument(
        ..., help=f"Letter to trace: {', '.join(known_letters())} (case does not matter)."
    ),
    size: float = typer.Option(
        DEFAULT_LETTER_HEIGHT, "--size", help="Letter height in metres (the N is 0.75 as wide)."
    ),
    placement: str = _place_option("center"),
    *,
    o: _Options,
) -> None:
    """Trace a letter (default: centred in the cage)."""
    _run(
        ctx,
        label=name.strip().upper(),
        shape=letter(name, size),
        placement=placement,
        o=o,
        letter_size=(name, size),
    )


@trace_app.command("shape")
@_with_options
def shape_cmd(
    ctx: typer.Context,
    name: str = typer.Argument(..., help=f"Built-in smooth shape: {', '.join(SHAPES)}."),
    size: float | None = typer.Option(
        None,
        "--size",
        help="Radius of the shape's arcs in metres (default: "
        + ", ".join(f"{n} {r:g}" for n, r in DEFAULT_RADIUS.items())
        + ").",
    ),
    placement: str = _place_option("center"),
    *,
    o: _Options,
) -> None:
    """Trace a smooth curve (circle, figure8, S), mixing gaits along the way."""
    _run(ctx, label=name, shape=built_in_shape(name, size), placement=placement, o=o)


@trace_app.command("path")
@_with_options
def path_cmd(
    ctx: typer.Context,
    file: Path = typer.Argument(..., help="Polyline: CSV (x,y per line, m) or YAML (points:)."),
    placement: str = _place_option("table"),
    *,
    o: _Options,
) -> None:
    """Trace a polyline from a file (default: table-frame coordinates as given)."""
    _run(ctx, label=file.stem, shape=load_path(file), placement=placement, o=o, sized=False)


def goto_cmd(
    ctx: typer.Context,
    x: float = typer.Argument(..., help="Target x in the table frame (m)."),
    y: float = typer.Argument(..., help="Target y in the table frame (m)."),
    theta: float | None = typer.Option(
        None, "--theta", help="Target heading (rad, counter-clockwise from table x)."
    ),
    gaits: Path | None = GAITS_OPTION,
    log: Path | None = typer.Option(
        None, "--log", help="Pose log CSV (default: goto.csv in config files.logs_dir, logs)."
    ),
    plot: Path | None = typer.Option(
        None, "--plot", help="Path PNG (default: goto.png in config files.logs_dir, logs)."
    ),
    tolerance: tuple[float, float, float] | None = TOLERANCE_OPTION,
    age: float | None = AGE_OPTION,
    robot: str | None = common.ROBOT_OPTION,
    seed: int | None = common.SEED_OPTION,
    realtime: bool | None = common.REALTIME_OPTION,
    view: str | None = common.VIEW_OPTION,
    ignore_online: bool = common.IGNORE_ONLINE_OPTION,
    record: Path | None = RECORD_OPTION,
) -> None:
    """Go to a pose on the table, closed loop; print the final error.

    Example: hsagait goto 0.45 -0.1 --theta -1.57 (negative numbers are values, not options)
    """
    check_trace_settings(tolerance, None)
    if theta is not None and not math.isfinite(theta):
        raise TraceError(f"--theta: value {theta:g} must be a finite angle in radians")
    config = common.resolve_config(ctx, robot=robot, seed=seed, realtime=realtime)
    check_target(x, y, config.workspace)
    library = _library(gaits, config, GAIT_NAMES, ignore_online)
    check_record(record)
    log_path, plot_path = _outputs(log, plot, "goto", config)
    _say(library, config)
    with _rig(ctx, config, view, "goto", age, record) as (rig, shown, recording):
        navigator = Navigator(
            rig,
            library,
            tolerance=tolerance,
            log_path=log_path,
            observer=_observer(ctx),
            on_row=trace_rows(shown, recording),
        )
        with _reporting_stops("goto", plot_path, config), navigator as nav:
            here = nav.here
            for hearer in (shown, recording):
                if hearer is not None:
                    hearer.target_path(((here.x, here.y), (x, y)))
            arrival = nav.goto(x, y, theta)
    result = navigator.result()
    plot_backup = _plot(result, "goto", plot_path, config)
    heading = (
        "" if arrival.heading_error is None else f", heading error {arrival.heading_error:.3f} rad"
    )
    common.console.print(
        f"arrived at ({arrival.pose.x:.3f}, {arrival.pose.y:.3f}) m, heading "
        f"{arrival.pose.theta:+.3f} rad: position error {1000 * arrival.position_error:.1f} mm"
        f"{heading}, {arrival.duration:.1f} s"
    )
    _print_files(result, plot_path, plot_backup)
    if common.report_online(result.online, config):
        raise typer.Exit(1)


def register(app: typer.Typer) -> None:
    app.add_typer(trace_app, name="trace")
    app.command("goto")(goto_cmd)
