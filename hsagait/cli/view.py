"""`hsagait view LOG`: a search log or a pose log replayed into the Rerun viewer."""

from __future__ import annotations

from pathlib import Path

import typer

from hsagait.cli import common
from hsagait.errors import HsagaitError


def view_cmd(
    ctx: typer.Context,
    log: Path = typer.Argument(
        ..., help="Search log (.jsonl), trace pose log or track CSV (.csv)."
    ),
    save: str | None = typer.Option(
        None,
        "--save",
        "--view",
        metavar="FILE.rrd|URL",
        help="Write a recording (FILE.rrd), or stream to a running viewer "
        "(rerun+http://HOST:PORT/proxy), instead of spawning a viewer.",
    ),
) -> None:
    """Replay a finished (or interrupted) run into Rerun: rewards, poses, corrections."""
    from hsagait.search.log import read_log
    from hsagait.trace.log import read_log_csv
    from hsagait.view import (
        check_target,
        pose_log_entries,
        replay_pose_log,
        replay_search_log,
    )

    config = common.resolve_config(ctx)
    target = save if save is not None else common.SPAWN_VIEW
    check_target(target)
    suffix = log.suffix.lower()
    if suffix not in (".jsonl", ".csv"):
        raise HsagaitError(
            f"{log}: expected a search log (.jsonl) or a pose log (.csv), got '{log.suffix}'"
        )
    if not log.is_file():
        raise HsagaitError(f"{log}: file not found")
    # The log is read (and refused) before a recording or viewer is opened.
    if suffix == ".jsonl":
        search_log = read_log(log)
        what = "evaluations"
    else:
        entries = pose_log_entries(read_log_csv(log), str(log))
        if not entries:
            raise HsagaitError(f"{log}: no poses to replay (a pose log has t, x, y, theta rows)")
        what = "poses"
    with common.view_session(target, config, f"view {log.name}") as shown:
        assert shown is not None  # a target was given
        if suffix == ".jsonl":
            count = replay_search_log(shown, search_log)
        else:
            count = replay_pose_log(shown, entries)
    common.console.print(f"replayed {count} {what} from {log}", markup=False, soft_wrap=True)


def register(app: typer.Typer) -> None:
    app.command("view")(view_cmd)
