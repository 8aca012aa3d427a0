"""`hsagait play` and `hsagait gaits`."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import typer
from rich.measure import Measurement
from rich.table import Table

from hsagait.adapt import Recorder, drift_of, in_use, notes_for
from hsagait.cli import common
from hsagait.cli.layout import folding
from hsagait.cli.record import RECORD_OPTION, record_session, recorded
from hsagait.errors import GaitError, check_whole, command_line
from hsagait.fileio import check_writable
from hsagait.gait import check_step_delay, load_gait
from hsagait.library import Located, listing, locate, take, user_folder
from hsagait.measure import play_gait

Row = tuple[str, tuple[float, float, float] | None, float]


def velocity_table(
    title: str,
    rows: list[Row],
    body_length: float,
    extra: Sequence[tuple[str, list[str]]] = (),
) -> Table:
    """Rows of (name, per-cycle (x m, y m, theta rad) or None, cycle time s); ``extra`` are
    more columns (a title, a cell per row)."""
    table = Table(title=title)
    table.add_column("gait", no_wrap=True)
    for col in ("x BL/cyc", "y BL/cyc", "θ rad/cyc", "x mm/s", "y mm/s"):
        table.add_column(col, justify="right", no_wrap=True)
    for title, _ in extra:
        table.add_column(title)
    for k, (name, velocity, cycle_time) in enumerate(rows):
        if velocity is None:
            cells = ["-"] * 5
        else:
            x, y, th = velocity
            cells = [
                f"{x / body_length:+.4f}",
                f"{y / body_length:+.4f}",
                f"{th:+.4f}",
                f"{1000 * x / cycle_time:+.2f}",
                f"{1000 * y / cycle_time:+.2f}",
            ]
        table.add_row(name, *cells, *(c[k] for _, c in extra))
    return folding(table)


def play(
    ctx: typer.Context,
    gait_file: Path = typer.Argument(
        ...,
        help="Gait YAML file to play, or a gait's name (a gait the gaits folder lacks is the "
        "shipped library's, copied there first).",
    ),
    cycles: int = typer.Option(10, "--cycles", "-n", help="Gait cycles to play."),
    step_delay: float | None = typer.Option(
        None, "--step-delay", help="Seconds per step (default: the gait's, else the config's)."
    ),
    robot: str | None = common.ROBOT_OPTION,
    seed: int | None = common.SEED_OPTION,
    realtime: bool | None = common.REALTIME_OPTION,
    view: str | None = common.VIEW_OPTION,
    ignore_online: bool = common.IGNORE_ONLINE_OPTION,
    record: Path | None = RECORD_OPTION,
) -> None:
    """Play a gait on the robot and print its measured velocity (added to the gait's online
    estimate). Near a cage wall the simulator pauses and carries the robot back to the
    centre; a real robot stops there."""
    config = common.resolve_config(ctx, robot=robot, seed=seed, realtime=realtime)
    found = locate(gait_file, config)
    gait = load_gait(found.path, config, online=not ignore_online)
    common.print_notes(notes_for([(found.path.stem, found.path, gait)], config).drift_lines())
    delay = step_delay if step_delay is not None else (gait.step_delay or config.step_delay)
    check_whole("cycles", cycles, GaitError)
    check_step_delay(
        delay, "{step_delay}" if step_delay is not None else f"{found.path}: step_delay"
    )
    unwritable = None if ignore_online else _unwritable(found)
    store = not ignore_online and unwritable is None
    if unwritable is not None:
        common.err_console.print(
            f"warning: {unwritable}: playing {gait.name} all the same; this run's online data "
            "will not be stored (--ignore-online plays without storing it, and without this "
            "warning)",
            markup=False,
            soft_wrap=True,
        )
    with (
        common.view_session(view, config, "play") as shown,
        record_session(record, config) as recording,
        common.open_rig(ctx, config) as base,
    ):
        # The run goes into the gait's online estimate: a shipped gait's into its copy.
        gait_file, lines = take(found, config, write=store)
        common.print_notes(lines)
        rig = recorded(common.viewed(base, shown), recording)
        motion = cycles * len(gait.steps) * delay
        common.err_console.print(
            f"playing {gait.name}: {cycles} cycles, {motion:g} s of motion on {rig.label} "
            "(Ctrl-C stops at neutral)",
            markup=False,
            soft_wrap=True,
        )
        played = play_gait(
            rig,
            gait,
            cycles,
            delay,
            settle_time=config.search.settle_time,
            on_pause=common.workspace_paused("play"),
        )
    failed = 0
    if unwritable is not None:
        common.err_console.print(
            f"online data of this run not stored: {unwritable}", markup=False, soft_wrap=True
        )
    if store:
        recorder = Recorder(config)
        for run, fresh in zip(played.runs, played.fresh, strict=True):
            recorder.add(gait_file, gait, run.per_cycle, run.cycles, fresh=fresh)
        failed = common.report_online(recorder.save(), config)
    cycle_time = len(gait.steps) * delay
    title = f"{gait.name}: {cycles} cycles at {delay:g} s/step on {rig.label}"
    if played.cut or played.stopped is not None:
        title = (
            f"{gait.name}: {played.measured} of {played.cycles} cycles played clear of the "
            f"walls, at {delay:g} s/step on {rig.label}"
        )
    common.console.print(
        velocity_table(title, [(gait.name, played.per_cycle, cycle_time)], config.body_length)
    )
    if played.cut:
        common.err_console.print(
            f"{played.cut} cycle(s) played into the cage wall's margin were not measured"
            + (" (nor added to the online estimate)" if store else ""),
            markup=False,
            soft_wrap=True,
        )
    if played.stopped is not None:
        common.err_console.print(
            f"error: play stopped after {played.cycles} of {cycles} cycles: {played.stopped}; "
            f"{rig.label} cannot carry the robot back by itself: move it to the cage centre "
            "and play again for the rest",
            markup=False,
            soft_wrap=True,
        )
        failed += 1
    if failed:
        raise typer.Exit(1)


def _unwritable(found: Located) -> str | None:
    """Why the online estimate of ``found`` could not be written (its file, or for a shipped
    gait its copy, in a folder that cannot be written), or None."""
    target = found.user
    try:
        check_writable(target, f"{target}", GaitError)
    except GaitError as exc:
        return common.message(exc)
    return None


def gaits(
    ctx: typer.Context,
    folder: Path | None = typer.Argument(
        None,
        help="Folder of gait files (default: config files.gaits_dir, gaits, and the shipped "
        "gaits it lacks).",
        show_default=False,
    ),
    ignore_online: bool = common.IGNORE_ONLINE_OPTION,
) -> None:
    """List the gait files of a folder with the velocities commands use (the online estimate
    once it has enough cycles, else the measured one); drifted gaits are marked. The gaits
    folder (config files.gaits_dir) is listed with the shipped library's gaits it lacks."""
    config = common.resolve_config(ctx)
    folder = user_folder(config) if folder is None else folder
    files, line = listing(folder, config)
    common.print_notes([] if line is None else [line])
    rows: list[Row] = []
    forms: list[str] = []
    sources: list[str] = []
    drifts: list[str] = []
    problems = []
    drifted = []
    for path in files:
        try:
            gait = load_gait(path, config, online=not ignore_online)
        except GaitError as exc:  # list the others; name the broken file below the table
            rows.append((path.stem, None, 1.0))
            forms.append("INVALID")
            sources.append("-")
            drifts.append("")
            problems.append(common.message(exc))
            continue
        v = gait.velocity
        use = in_use(gait, config.adapt)
        delay = (v.step_delay if v else None) or gait.step_delay or config.step_delay
        forms.append("searched" if gait.searched else f"raw {len(gait.steps)}")
        rows.append((path.stem, use.mean if use else None, len(gait.steps) * delay))
        source = "-" if use is None else use.describe()
        steady = None if gait.online is None else gait.online.steady
        if gait.online is not None and not (use and use.online):
            have = steady.cycles if steady else 0
            source += f" (online {have} < {config.adapt.min_cycles} cycles)"
        drift = drift_of(gait, config)
        if drift is not None and drift.flagged:
            drifts.append(f"DRIFTED {drift.short()}")
            drifted.append(path.stem)
        else:
            drifts.append("-" if drift is None else "no")
        sources.append(source)
    if not rows:
        common.console.print(f"no gait files (*.yaml) in {folder}")
        return
    title = f"gaits in {folder}"
    extra = (("form", forms), ("velocity", sources), ("drift", drifts))
    table = velocity_table(title, rows, config.body_length, extra=extra)
    wide = common.console.options.update_width(10_000)
    if Measurement.get(common.console, wide, table).maximum > common.console.width:
        # Too wide for this terminal: Rich would squeeze the text columns to "…" (the drift
        # verdict among them), so the velocities and the status go in two tables instead.
        table = velocity_table(title, rows, config.body_length)
        common.console.print(table)
        table = Table()
        for heading in ("gait", *(name for name, _ in extra)):
            table.add_column(heading, no_wrap=heading == "gait")
        for k, row in enumerate(rows):
            table.add_row(row[0], *(cells[k] for _, cells in extra))
        folding(table)
    common.console.print(table)
    if drifted:
        common.console.print(
            f"drifted from the measured velocity: {', '.join(drifted)} (re-learn with "
            f"{command_line('maintain', folder)})",
            markup=False,
            soft_wrap=True,
        )
    for problem in problems:
        common.err_console.print(f"error: {problem}", markup=False, soft_wrap=True)
    if problems:
        raise typer.Exit(1)


def register(app: typer.Typer) -> None:
    app.command()(play)
    app.command()(gaits)
