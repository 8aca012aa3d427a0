"""`hsagait sim legs [TABLE.csv]`: the simulator's own tools (the leg bench)."""

from __future__ import annotations

from pathlib import Path

import typer

from hsagait.cli import common

sim_app = typer.Typer(
    help="The simulator's own tools: bench the simulated leg against a measured sweep table.",
    no_args_is_help=True,
)

MM = 1000.0


@sim_app.command("legs")
def legs(
    ctx: typer.Context,
    table: Path | None = typer.Argument(
        None,
        help="Sweep table (.csv, 7 numbers a row: 4 servo angles in degrees, x y z in metres; "
        "default: the shipped measured leg, hsagait/data/hsa-leg-sweep.csv).",
    ),
    plot: Path | None = typer.Option(
        None, "--plot", help="Also draw the measured and simulated sweeps side by side (PNG)."
    ),
    seed: int | None = typer.Option(
        None,
        "--seed",
        help="Bench leg A of this simulated robot, with its robot-to-robot variation "
        "(default: the nominal leg, no variation).",
    ),
) -> None:
    """Bench the simulated leg at every row of a sweep table; print its errors against it."""
    from hsagait.sim.legbench import bench_table, read_table, shipped_table
    from hsagait.sim.legplot import check_plot_path, plot_bench

    config = common.resolve_config(ctx, seed=seed)
    created = check_plot_path(plot) if plot is not None else None
    source = table if table is not None else shipped_table()
    measured = read_table(source)
    simulated, report = bench_table(config, measured, varied=seed is not None)
    say = common.console.print
    lines = [
        f"all: RMS {report.all.rms * MM:.2f} mm, max {report.all.max * MM:.2f} mm",
        f"bend (x): RMS {report.bend.rms * MM:.2f} mm, max {report.bend.max * MM:.2f} mm"
        f"   (measured span {report.bend_span * MM:.1f} mm)",
        f"axial (z): RMS {report.axial.rms * MM:.2f} mm, max {report.axial.max * MM:.2f} mm"
        f"   (measured span {report.axial_span * MM:.1f} mm)",
        f"out of plane (y): RMS {report.out_of_plane.rms * MM:.2f} mm, "
        f"max {report.out_of_plane.max * MM:.2f} mm",
        f"{report.points} point{'s' if report.points != 1 else ''} of {source.name}, "
        + (f"leg A of robot {config.sim.seed}" if seed is not None else "the nominal leg"),
    ]
    if report.extremes:
        lines.append(f"{'extremes':30s}{'measured':>10s}{'simulated':>11s}{'error':>8s}")
        for e in report.extremes:
            lines.append(
                f"  {e.label:28s}{e.measured * MM:+10.1f}{e.simulated * MM:+11.1f}"
                f"{100 * e.relative_error:7.0f} %"
            )
    lines += [f"  {label}: no such row in the table" for label in report.missing]
    for line in lines:
        say(line, markup=False, soft_wrap=True)
    if plot is not None:
        common.note_created(created)
        backup = plot_bench(measured, simulated, plot)
        say(f"plot: {plot}{common.kept_note(backup)}", markup=False, soft_wrap=True)


def register(app: typer.Typer) -> None:
    app.add_typer(sim_app, name="sim")
