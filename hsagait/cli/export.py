"""`hsagait export LOG`: a search log or pose log as MCAP (Foxglove) or a rosbag2 folder."""

from __future__ import annotations

from pathlib import Path

import typer

from hsagait.cli import common


def export_cmd(
    ctx: typer.Context,
    log: Path = typer.Argument(
        ..., help="Search log (.jsonl), trace or goto pose log, or track CSV (.csv)."
    ),
    to: Path | None = typer.Option(
        None,
        "--to",
        "-o",
        help="Where to write: FILE.mcap (default: the log's name with .mcap), or the bag "
        "folder with --format rosbag2 (default: LOG-rosbag2).",
    ),
    format: str = typer.Option("mcap", "--format", help="mcap (Foxglove) or rosbag2 (ROS 2)."),
) -> None:
    """Write a run's log as MCAP or a ROS 2 bag: poses, rewards, corrections, pauses."""
    from hsagait.export import ExportError, Format, export_log, layout_path

    fmt = Format.parse(format, "format", ExportError)
    keep = common.resolve_config(ctx).files.history_versions
    done = export_log(log, to, fmt, keep=keep)
    if done.created is not None:
        common.console.print(f"created folder {done.created}", markup=False, soft_wrap=True)
    if done.truncated:
        common.err_console.print(
            f"{log}: its last line is cut short (an interrupted run): exported what it has",
            markup=False,
            soft_wrap=True,
        )
    total = sum(done.counts.values())
    topics = ", ".join(f"{topic} {n}" for topic, n in sorted(done.counts.items()))
    kept = f" (previous kept as {done.backup})" if done.backup is not None else ""
    common.console.print(
        f"{fmt}: {done.path}{kept}: {total} messages from a {done.kind} log ({topics})",
        markup=False,
        soft_wrap=True,
    )
    if fmt is Format.MCAP and done.kind in ("search", "trace"):
        common.console.print(
            f"Foxglove layout: {layout_path(done.kind)}", markup=False, soft_wrap=True
        )


def register(app: typer.Typer) -> None:
    app.command("export")(export_cmd)
