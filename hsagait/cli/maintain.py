"""`hsagait maintain`: re-learn the gaits whose online velocity drifted (hsagait/maintain.py)."""

from __future__ import annotations

import contextlib
import time
from pathlib import Path

import typer
from rich.table import Table

from hsagait.cli import common
from hsagait.cli.search_options import (
    BUDGET_OPTION,
    CYCLES_OPTION,
    LOGS_DIR_OPTION,
    METHOD_OPTION,
    METHOD_SEED_OPTION,
    SETTLE_OPTION,
)
from hsagait.cli.search_view import SearchProgress, progress_parts
from hsagait.errors import RigError
from hsagait.maintain import (
    MEASURE_CYCLES,
    MEASURE_REPEATS,
    Job,
    Maintained,
    describe_jobs,
    plan_maintenance,
    run_maintenance,
)
from hsagait.search import RunSettings, lock_outputs
from hsagait.search.run import SearchObserver
from hsagait.workspace import WorkspacePause


def _change(done: Maintained) -> str:
    change = done.change
    if change is None:
        return "-"
    if change.relative is None:
        return "-"
    return f"{100 * change.relative:+.0f} %"


def maintain_cmd(
    ctx: typer.Context,
    folder: Path | None = typer.Argument(
        None,
        help="Folder of gait files (default: config files.gaits_dir, gaits).",
        show_default=False,
    ),
    rounds: int | None = typer.Option(
        None, "--rounds", help="Robot time per drifted gait, in rounds of Algorithm 1 (default: 1)."
    ),
    budget: str | None = BUDGET_OPTION,
    cycles: int | None = CYCLES_OPTION,
    measure_cycles: int | None = typer.Option(
        None,
        "--measure-cycles",
        help=f"Cycles per run when re-measuring a gait (default: {MEASURE_CYCLES}).",
    ),
    measure_repeats: int | None = typer.Option(
        None,
        "--measure-repeats",
        help=f"Runs when re-measuring a gait (default: {MEASURE_REPEATS}).",
    ),
    method: str | None = METHOD_OPTION,
    method_seed: int | None = METHOD_SEED_OPTION,
    settle: float | None = SETTLE_OPTION,
    logs_dir: Path | None = LOGS_DIR_OPTION,
    check: bool = typer.Option(
        False, "--check", help="Only say which gaits drifted and what would be done."
    ),
    age: float | None = typer.Option(
        None, "--age", help="Simulator only: wear the robot by this many hours of walking first."
    ),
    robot: str | None = common.ROBOT_OPTION,
    seed: int | None = common.SEED_OPTION,
    realtime: bool | None = common.REALTIME_OPTION,
) -> None:
    """Re-learn the gaits that drifted from their measured velocity: refine each (one round
    by default) and re-measure it; the previous versions go to .history/."""
    config = common.resolve_config(ctx, robot=robot, seed=seed, realtime=realtime)
    settings = RunSettings(
        cycles=cycles,
        settle_time=settle,
        rounds=rounds,
        measure_cycles=measure_cycles,
        measure_repeats=measure_repeats,
        method=method,
        method_seed=method_seed,
        budget=budget,
    )
    folder = config.files.gaits_dir if folder is None else folder
    maintenance = plan_maintenance(folder, config, settings, logs_dir=logs_dir)
    for problem in maintenance.problems:
        common.err_console.print(f"error: {common.message(problem)}", markup=False, soft_wrap=True)
    others = []
    if maintenance.steady:
        others.append(f"within their measured band: {', '.join(maintenance.steady)}")
    if maintenance.unjudged:
        others.append(
            f"too few online cycles (< {config.adapt.min_cycles}) or no measured velocity: "
            + ", ".join(maintenance.unjudged)
        )
    if not maintenance.jobs:
        rest = f" ({'; '.join(others)})" if others else ""
        common.console.print(f"no gait in {folder} has drifted{rest}", markup=False, soft_wrap=True)
        if maintenance.problems:
            raise typer.Exit(1)
        return
    common.console.print(
        f"{len(maintenance.jobs)} drifted gait(s) in {folder}:", markup=False, soft_wrap=True
    )
    for line in describe_jobs(maintenance.jobs):
        common.console.print(f"  {line}", markup=False, soft_wrap=True)
    for line in others:
        common.console.print(f"  left as they are: {line}", markup=False, soft_wrap=True)
    if check:
        if maintenance.problems:
            raise typer.Exit(1)
        return

    started = time.monotonic()
    progress: dict[str, SearchProgress] = {}
    with contextlib.ExitStack() as stack:

        def on_job(job: Job) -> None:
            common.console.print(describe_jobs([job])[0], style="bold", markup=False)

        def observer(job: Job) -> SearchObserver | None:
            if job.plan is None:
                return None
            shown = SearchProgress(job.name, job.plan.total, progress_parts(job.plan))
            progress["now"] = stack.enter_context(shown)
            return shown.observe

        def on_done(done: Maintained) -> None:
            shown = progress.pop("now", None)
            if shown is not None:
                shown.__exit__(None, None, None)
            kept = common.kept_note(done.backup)
            what = "re-learned"
            if done.kept and done.outcome is not None and done.outcome.kept is not None:
                what = (
                    "the refined gait scored worse than the old one "
                    f"({done.outcome.kept.compared.basis}; kept as "
                    f"{done.outcome.kept.candidate}); the old one re-measured"
                )
            common.console.print(
                f"{done.job.name}: {what}, {_change(done)} along its axis against the "
                f"velocity it drifted from{kept}",
                markup=False,
                soft_wrap=True,
            )

        def prompt(pause: WorkspacePause) -> None:
            shown = progress.get("now")
            if shown is not None:
                shown.prompt(pause)
            else:
                common.workspace_prompt("maintain")(pause)

        stack.enter_context(lock_outputs(maintenance.plans))
        rig = stack.enter_context(common.open_rig(ctx, config))
        if age is not None:
            if rig.sim is None:
                raise RigError(
                    "--age: only the simulated robot can be aged; drop --age on hardware"
                )
            rig.sim.age(age)
        done = run_maintenance(
            rig, maintenance, settings, prompt=prompt, on_job=on_job, observer=observer,
            on_done=on_done,
        )  # fmt: skip
    table = Table(title=f"maintained in {folder}")
    for column in ("gait", "drifted (online)", "re-measured change", "done"):
        table.add_column(column)
    for d in done:
        v = d.after.velocity
        table.add_row(
            d.job.name,
            d.job.drift.short(),
            _change(d) + ("" if v is None else f" ({v.repeats} x {v.cycles} cycles)"),
            "re-measured (refined kept out)"
            if d.kept
            else ("refined" if d.outcome is not None else "re-measured"),
        )
    common.console.print(table)
    common.console.print(f"total time {time.monotonic() - started:.1f} s")
    if maintenance.problems:
        raise typer.Exit(1)


def register(app: typer.Typer) -> None:
    app.command("maintain")(maintain_cmd)
