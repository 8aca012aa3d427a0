"""`hsagait play` and `hsagait gaits`."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.table import Table

from hsagait.cli import common
from hsagait.errors import GaitError
from hsagait.evaluate import evaluate
from hsagait.gait import gait_files, load_gait
from hsagait.rig import NEUTRAL


def velocity_table(
    title: str, rows: list[tuple[str, tuple[float, float, float], float, str]], body_length: float
) -> Table:
    """Rows of (name, per-cycle (x m, y m, theta rad), cycle time s, note)."""
    table = Table(title=title)
    for col in (
        "gait",
        "x BL/cycle",
        "y BL/cycle",
        "θ rad/cycle",
        "x mm/s",
        "y mm/s",
        "θ deg/s",
        "",
    ):
        table.add_column(col, justify="left" if col in ("gait", "") else "right")
    for name, (x, y, th), cycle_time, note in rows:
        table.add_row(
            name,
            f"{x / body_length:+.4f}",
            f"{y / body_length:+.4f}",
            f"{th:+.4f}",
            f"{1000 * x / cycle_time:+.2f}" if cycle_time else "-",
            f"{1000 * y / cycle_time:+.2f}" if cycle_time else "-",
            f"{57.29578 * th / cycle_time:+.2f}" if cycle_time else "-",
            note,
        )
    return table


def play(
    ctx: typer.Context,
    gait_file: Path = typer.Argument(..., help="Gait YAML file to play."),
    cycles: int = typer.Option(10, "--cycles", "-n", help="Gait cycles to play."),
    step_delay: float | None = typer.Option(
        None, "--step-delay", help="Seconds per step (default: the gait's, else the config's)."
    ),
    robot: str | None = common.ROBOT_OPTION,
    seed: int | None = common.SEED_OPTION,
    realtime: bool | None = common.REALTIME_OPTION,
) -> None:
    """Play a gait on the robot and print its measured velocity."""
    config = common.resolve_config(ctx, robot=robot, seed=seed, realtime=realtime)
    gait = load_gait(gait_file, config)
    delay = step_delay if step_delay is not None else (gait.step_delay or config.step_delay)
    if cycles < 1:
        raise GaitError(f"--cycles: value {cycles} must be a whole number >= 1")
    if not delay > 0:
        raise GaitError(f"--step-delay: value {delay:g} must be greater than 0 seconds")
    with common.open_rig(ctx, config) as rig:
        try:
            m = evaluate(rig, gait, cycles, delay, settle_time=config.search.settle_time)
        finally:
            rig.robot.apply(NEUTRAL)
    cycle_time = len(gait.steps) * delay
    common.console.print(
        velocity_table(
            f"{gait.name}: {cycles} cycles at {delay:g} s/step on {rig.kind}",
            [(gait.name, m.per_cycle, cycle_time, "measured")],
            config.body_length,
        )
    )


def gaits(
    ctx: typer.Context,
    folder: Path = typer.Argument(Path("gaits"), help="Folder of gait files."),
) -> None:
    """List the gait files of a folder with their stored velocities."""
    config = common.resolve_config(ctx)
    table = None
    rows = []
    for path in gait_files(folder):
        gait = load_gait(path, config)
        delay = (
            (gait.velocity.step_delay if gait.velocity else None)
            or gait.step_delay
            or config.step_delay
        )
        form = "searched" if gait.searched else f"{len(gait.steps)} raw steps"
        if gait.velocity is None:
            rows.append((path.name, None, len(gait.steps) * delay, form))
        else:
            rows.append((path.name, gait.velocity.mean, len(gait.steps) * delay, form))
    measured = [(n, v, t, note) for n, v, t, note in rows if v is not None]
    table = velocity_table(f"gaits in {folder}", measured, config.body_length)
    for name, v, _, note in rows:
        if v is None:
            table.add_row(name, "-", "-", "-", "-", "-", "-", f"{note}, not measured")
    if not rows:
        common.console.print(f"no gait files (*.yaml) in {folder}")
        return
    common.console.print(table)


def register(app: typer.Typer) -> None:
    app.command()(play)
    app.command()(gaits)
