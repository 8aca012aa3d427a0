"""`hsagait measure GAIT...`: repeated velocity measurement, stored back into the gait files."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.table import Table

from hsagait.adapt import notes_for
from hsagait.cli import common
from hsagait.cli.layout import folding
from hsagait.gait import Gait, Velocity, load_gait
from hsagait.library import locate, take
from hsagait.measure import (
    GaitMeasurement,
    check_measure_settings,
    check_store_paths,
    measure_gaits,
)
from hsagait.trace.plots import check_plot_path, plot_velocities


def _label(path: Path, gait: Gait) -> str:
    """A gait as `hsagait gaits` lists it: the file stem, plus the gait's own name if it differs."""
    return path.stem if gait.name == path.stem else f"{path.stem} ({gait.name})"


def _cell(mean: float, spread: float | None) -> str:
    """``mean ± spread``; the mean alone when the spread is unknown (one run)."""
    return f"{mean:+.4f}" if spread is None else f"{mean:+.4f} ± {spread:.4f}"


def _table(rows: list[tuple[str, Velocity, float]], body_length: float, title: str) -> Table:
    table = Table(title=title)
    for col in ("gait", "x BL/cycle", "y BL/cycle", "θ rad/cycle", "x mm/s", "y mm/s", "θ deg/s"):
        table.add_column(col, justify="left" if col == "gait" else "right")
    for name, v, cycle_time in rows:
        (x, y, th), bl = v.mean, body_length
        sx, sy, sth = (v.std[0] / bl, v.std[1] / bl, v.std[2]) if v.std else (None, None, None)
        table.add_row(
            name,
            _cell(x / bl, sx),
            _cell(y / bl, sy),
            _cell(th, sth),
            f"{1000 * x / cycle_time:+.2f}",
            f"{1000 * y / cycle_time:+.2f}",
            f"{57.29578 * th / cycle_time:+.2f}",
        )
    return folding(table)


def measure(
    ctx: typer.Context,
    gait_files: list[Path] = typer.Argument(
        ..., help="Gait files to measure (updated in place; a shipped gait in its copy)."
    ),
    cycles: int = typer.Option(10, "--cycles", "-n", help="Gait cycles per measurement."),
    repeats: int = typer.Option(
        5, "--repeats", "-r", help="Measurements per gait (2 or more give a spread)."
    ),
    step_delay: float | None = typer.Option(
        None, "--step-delay", help="Seconds per step (default: the gait's, else the config's)."
    ),
    plot: Path | None = typer.Option(
        None, "--plot", help="Bar chart PNG of the velocities (like the paper's figure)."
    ),
    store: bool = typer.Option(
        True,
        "--store/--no-store",
        help="Write the velocity and the runs' online estimate into each gait file (--no-store: "
        "write nothing).",
    ),
    robot: str | None = common.ROBOT_OPTION,
    seed: int | None = common.SEED_OPTION,
    realtime: bool | None = common.REALTIME_OPTION,
    view: str | None = common.VIEW_OPTION,
    ignore_online: bool = common.IGNORE_ONLINE_OPTION,
) -> None:
    """Measure each gait's mean velocity and spread per cycle (body frame); stored with the
    runs folded into each gait's online estimate (unless --no-store)."""
    check_measure_settings(cycles, repeats, step_delay)
    if plot is not None:
        common.note_created(check_plot_path(plot))
    config = common.resolve_config(ctx, robot=robot, seed=seed, realtime=realtime)
    found = [locate(p, config) for p in gait_files]
    loaded = [(f, load_gait(f.path, config, online=not ignore_online)) for f in found]
    if store:
        check_store_paths(
            [f.path for f in found if not f.shipped], [f.user for f in found if f.shipped]
        )
    common.print_notes(
        notes_for([(f.path.stem, f.path, g) for f, g in loaded], config).drift_lines()
    )

    def starting(path: Path, gait: Gait, delay: float) -> None:
        common.err_console.print(
            f"measuring {_label(path, gait)}: {repeats} x {cycles} cycles at {delay:g} s/step",
            markup=False,
        )

    with (
        common.view_session(view, config, "measure") as shown,
        common.open_rig(ctx, config) as base,
    ):
        rig = common.viewed(base, shown)
        gaits: list[tuple[Path, Gait]] = []
        for f, gait in loaded:  # what is stored of a shipped gait goes into its copy
            path, lines = take(f, config, write=store)
            common.print_notes(lines)
            gaits.append((path, gait))

        def measured(m: GaitMeasurement) -> None:
            if shown is not None:
                shown.velocity(m.path.stem, m.velocity, rig.clock.now())

        results = measure_gaits(
            rig,
            gaits,
            cycles=cycles,
            repeats=repeats,
            step_delay=step_delay,
            store=store,
            online=not ignore_online,
            prompt=common.workspace_prompt("measure"),
            on_start=starting,
            on_measured=measured,
            on_pause=common.workspace_paused("measure"),
        )
    rows = [(_label(m.path, m.gait), m.velocity, len(m.gait.steps) * m.step_delay) for m in results]
    spread = "mean ± standard deviation" if repeats > 1 else "mean of one run: spread unknown"
    common.console.print(
        _table(
            rows,
            config.body_length,
            f"velocity per cycle, {repeats} x {cycles} cycles each, on {rig.label} ({spread})",
        )
    )
    if repeats == 1:
        common.console.print(
            "one run has no spread (none is stored); measure with --repeats 2 or more for one",
            markup=False,
        )
    for m in results:
        if m.stored:
            previous = common.kept_note(m.backup)
            steady = m.online.steady if m.online is not None else None
            online = f", online estimate now {steady.cycles} steady cycles" if steady else ""
            common.console.print(
                f"stored in {m.path}{previous}{online}", markup=False, soft_wrap=True
            )
    if plot is not None:
        backup = plot_velocities(
            [(name, v) for name, v, _ in rows],
            config.body_length,
            plot,
            keep=config.files.history_versions,
        )
        kept_plot = f" (previous kept as {backup})" if backup else ""
        common.console.print(f"plot: {plot}{kept_plot}", markup=False, soft_wrap=True)
    failed = 0
    for m in results:
        if m.problem is not None:
            failed += 1
            common.err_console.print(
                f"error: {m.path}: velocity measured but not stored: {common.message(m.problem)}",
                markup=False,
                soft_wrap=True,
            )
    if failed:
        common.err_console.print(
            f"{failed} of {len(results)} velocities not stored (printed above)",
            markup=False,
        )
    if failed:
        raise typer.Exit(1)


def register(app: typer.Typer) -> None:
    app.command()(measure)
