"""`hsagait sim legs [TABLE.csv]` and `hsagait sim fit [TABLE.csv]`: the simulator's own tools
(the leg bench, and fitting the simulated leg to a table)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import typer

from hsagait.cli import common, parsing

if TYPE_CHECKING:
    from hsagait.sim.legbench import BenchReport

sim_app = parsing.Typer(
    help="The simulator's own tools: bench the simulated leg against a measured sweep table, "
    "fit it to one.",
    no_args_is_help=True,
)

MM = 1000.0
FIT_OUT = Path("hsagait-fit.yaml")
TABLE_HELP = (
    "Sweep table (.csv, 7 numbers a row: 4 servo angles in degrees, x y z in metres; "
    "default: the shipped measured leg, hsagait/data/hsa-leg-sweep.csv)."
)


@sim_app.command("legs")
def legs(
    ctx: typer.Context,
    table: Path | None = typer.Argument(None, help=TABLE_HELP),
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
    lines = error_lines(report)
    lines.insert(
        4,
        f"{report.points} point{'s' if report.points != 1 else ''} of {source.name}, "
        + (f"leg A of robot {config.sim.seed}" if seed is not None else "the nominal leg"),
    )
    for line in lines:
        say(line, markup=False, soft_wrap=True)
    if plot is not None:
        common.note_created(created)
        backup = plot_bench(measured, simulated, plot)
        say(f"plot: {plot}{common.kept_note(backup)}", markup=False, soft_wrap=True)


def error_lines(report: BenchReport) -> list[str]:
    """The bench's error lines: all, bend, axial, out of plane, then the extremes."""
    lines = [
        f"all: RMS {report.all.rms * MM:.2f} mm, max {report.all.max * MM:.2f} mm",
        f"bend (x): RMS {report.bend.rms * MM:.2f} mm, max {report.bend.max * MM:.2f} mm"
        f"   (measured span {report.bend_span * MM:.1f} mm)",
        f"axial (z): RMS {report.axial.rms * MM:.2f} mm, max {report.axial.max * MM:.2f} mm"
        f"   (measured span {report.axial_span * MM:.1f} mm)",
        f"out of plane (y): RMS {report.out_of_plane.rms * MM:.2f} mm, "
        f"max {report.out_of_plane.max * MM:.2f} mm",
    ]
    if report.extremes:
        lines.append(f"{'extremes':30s}{'measured':>10s}{'simulated':>11s}{'error':>8s}")
        for e in report.extremes:
            lines.append(
                f"  {e.label:28s}{e.measured * MM:+10.1f}{e.simulated * MM:+11.1f}"
                f"{100 * e.relative_error:7.0f} %"
            )
    lines += [f"  {label}: no such row in the table" for label in report.missing]
    return lines


@sim_app.command("fit")
def fit(
    ctx: typer.Context,
    table: Path | None = typer.Argument(None, help=TABLE_HELP),
    out: Path = typer.Option(
        FIT_OUT,
        "--out",
        help="Config file to write the fitted sim.leg section to (pass it with --config; "
        "an existing file is updated in place, its previous version kept in .history/).",
    ),
    free: str | None = typer.Option(
        None,
        "--free",
        help="Comma-separated sim.leg parameters to fit (default: stroke, lever, "
        "bending_stiffness, contraction_front, contraction_back, strength_front; also "
        "strength_back, hsa_stiffness).",
    ),
) -> None:
    """Fit the simulated leg (sim.leg) to a sweep table; write the fitted leg as a config."""
    from hsagait.fileio import check_output_path
    from hsagait.sim.legbench import read_table, shipped_table
    from hsagait.sim.legfit import (
        DEFAULT_FREE,
        LegFitError,
        check_points,
        fit_leg,
        parameters,
        read_out_file,
        save_fit,
    )

    config = common.resolve_config(ctx)
    names = DEFAULT_FREE if free is None else [n.strip() for n in free.split(",") if n.strip()]
    chosen = parameters(names)
    source = table if table is not None else shipped_table()
    measured = read_table(source)
    check_points(measured, chosen)
    common.note_created(check_output_path(out, f"{{out}} {out}", LegFitError, fields=("out",)))
    existing = read_out_file(out)
    common.err_console.print(
        f"fitting {', '.join(p.name for p in chosen)} to {len(measured)} points of "
        f"{source.name} ...",
        markup=False,
        soft_wrap=True,
    )
    result = fit_leg(config, measured, names)
    say = common.console.print
    lines = [
        f"fitted {len(chosen)} parameters of sim.leg to {len(measured)} points of "
        f"{source.name} ({result.evaluations} bench runs, {result.cpu_seconds:.1f} s CPU)",
        "before (the config's leg):",
        *(f"  {line}" for line in error_lines(result.before)),
        "after (the fitted leg):",
        *(f"  {line}" for line in error_lines(result.after)),
        f"{'parameter':28s}{'start':>10s}{'fitted':>10s}{'±1σ':>9s}",
    ]
    for p in result.parameters:
        k = p.parameter.scale
        label = f"{p.parameter.name}" + (f" ({p.parameter.unit})" if p.parameter.unit else "")
        bound = f"   at its {p.at_bound} bound" if p.at_bound else ""
        lines.append(
            f"  {label:26s}{p.start * k:10.4g}{p.value * k:10.4g}{p.sigma * k:9.2g}{bound}"
        )
    for line in lines:
        say(line, markup=False, soft_wrap=True)
    backup = save_fit(out, existing, result)
    say(
        f"wrote the fitted sim.leg to {out} (use it with --config {out})"
        + common.kept_note(backup),
        markup=False,
        soft_wrap=True,
    )


def register(app: typer.Typer) -> None:
    app.add_typer(sim_app, name="sim")
