"""`hsagait search` and `hsagait refine`: map the flags to a search plan, run it, show it.

Every rule about what may be searched (defaults, resume, option conflicts) is in
:mod:`hsagait.search.plan`; what is shown is in :mod:`hsagait.cli.search_view`.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import fields
from pathlib import Path

import typer

from hsagait.cli import common
from hsagait.cli.record import RECORD_OPTION, active, observed, recorded, watched
from hsagait.cli.search_options import (
    BUDGET_OPTION,
    COEF_OPTION,
    CYCLES_OPTION,
    GAITS_DIR_OPTION,
    LOG_OPTION,
    LOGS_DIR_OPTION,
    MEASURE_CYCLES_OPTION,
    MEASURE_REPEATS_OPTION,
    METHOD_OPTION,
    METHOD_SEED_OPTION,
    REPLACE_OPTION,
    REWARD_OPTION,
    ROUNDS_OPTION,
    SETTLE_OPTION,
)
from hsagait.cli.search_view import (
    Invocation,
    OwnLog,
    SearchProgress,
    heading,
    library_summary,
    progress_parts,
    stopped,
    summary,
)
from hsagait.config import RobotConfig
from hsagait.errors import HsagaitError
from hsagait.factory import rig_identity
from hsagait.gait import load_gait
from hsagait.library import locate, take
from hsagait.search import (
    RunSettings,
    SearchLog,
    SearchOutcome,
    SearchPlan,
    lock_outputs,
    new_plans,
    refine_plan,
    resume_plan,
    run_presets,
    run_search,
)
from hsagait.view import View


def _execute(
    ctx: typer.Context,
    config: RobotConfig,
    plan: SearchPlan,
    invocation: Invocation,
    *,
    resume_log: SearchLog | None = None,
    time_label: str = "total time",
    view: View | None = None,
) -> SearchOutcome:
    """Open the rig, run, report; on interruption or error, say how to resume the log this
    run wrote (and only that one)."""
    heading(plan)
    own = OwnLog(plan)  # the log this run opens (a default name may get a suffix)
    started = time.monotonic()
    try:
        with (
            common.open_rig(ctx, config) as rig,
            SearchProgress(plan.reward.name, plan.total, progress_parts(plan)) as progress,
        ):
            outcome = run_search(
                recorded(common.viewed(rig, view), active()),
                plan,
                resume=resume_log,
                observer=observed(progress.observer(view), active()),
                prompt=progress.prompt,
                on_log=own.opened,
            )
            progress.show_velocity(view, outcome)
    except KeyboardInterrupt:
        word, code = common.interrupted()
        stopped(f"{word}: ", own.path, invocation)
        raise typer.Exit(code) from None
    except Exception as exc:
        if isinstance(exc, HsagaitError):
            text = common.message(exc)
        elif common.state(ctx).verbose:
            raise
        else:
            text = f"unexpected {type(exc).__name__}: {exc} (run with --verbose for details)"
        common.err_console.print(f"error: {text}", markup=False, soft_wrap=True)
        if own.path is not None:
            stopped("", own.path, invocation)
        raise typer.Exit(1) from None
    summary(outcome, config, plan)
    common.console.print(f"{time_label} {time.monotonic() - started:.1f} s")
    return outcome


def _settings(ctx: typer.Context) -> RunSettings:
    """The settings given on the command line: its options named as RunSettings' fields
    (None: not given)."""
    names = {f.name for f in fields(RunSettings)}
    return RunSettings(**{k: v for k, v in ctx.params.items() if k in names})


def _run_plans(
    ctx: typer.Context,
    config: RobotConfig,
    plans: Sequence[SearchPlan],
    invocation: Invocation,
    view: View | None,
) -> None:
    """One plan, or the six presets of ``--reward all`` (each on a fresh rig) and their table;
    the output gaits are locked for the whole run, before any rig is opened."""
    if len(plans) == 1:
        with lock_outputs(plans):
            _execute(ctx, config, plans[0], invocation, view=view)
        return
    started = time.monotonic()
    count = {"k": 0}

    def run_one(plan: SearchPlan) -> SearchOutcome:
        count["k"] += 1
        common.console.print(f"[bold]preset {count['k']} of {len(plans)}: {plan.reward.name}")
        label = f"time for '{plan.reward.name}'"
        return _execute(ctx, config, plan, invocation, time_label=label, view=view)

    def not_searched(rest: Sequence[SearchPlan]) -> None:
        if rest:
            names = ", ".join(p.reward.name for p in rest)
            common.err_console.print(f"not yet searched: {names} (run them with --reward NAME)")

    with lock_outputs(plans):
        outcomes = run_presets(plans, run_one, on_stop=not_searched)
    library_summary(outcomes, config)
    common.console.print(f"total time {time.monotonic() - started:.1f} s for {len(plans)} presets")


def search_cmd(
    ctx: typer.Context,
    reward: str | None = REWARD_OPTION,
    coef: str | None = COEF_OPTION,
    rounds: int | None = ROUNDS_OPTION,
    cycles: int | None = CYCLES_OPTION,
    step_delay: float | None = typer.Option(
        None, "--step-delay", help="Seconds per step (default: config)."
    ),
    settle_time: float | None = SETTLE_OPTION,
    out: Path | None = typer.Option(None, "--out", "-o", help="Gait file to write."),
    gaits_dir: Path | None = GAITS_DIR_OPTION,
    log: Path | None = LOG_OPTION,
    logs_dir: Path | None = LOGS_DIR_OPTION,
    resume: Path | None = typer.Option(
        None, "--resume", help="Continue the search of this log (no evaluation is repeated)."
    ),
    measure_cycles: int | None = MEASURE_CYCLES_OPTION,
    measure_repeats: int | None = MEASURE_REPEATS_OPTION,
    method: str | None = METHOD_OPTION,
    method_seed: int | None = METHOD_SEED_OPTION,
    budget: str | None = BUDGET_OPTION,
    hint: Path | None = typer.Option(
        None,
        "--hint",
        help="A searched gait the model tries early (default: the gaits in the output's folder "
        "searched for the same reward, and the mirror images of the others; at most 8).",
    ),
    no_hint: bool = typer.Option(
        False, "--no-hint", help="Search from scratch: try no earlier gait first."
    ),
    replace: bool = REPLACE_OPTION,
    robot: str | None = common.ROBOT_OPTION,
    seed: int | None = common.SEED_OPTION,
    realtime: bool | None = common.REALTIME_OPTION,
    view: str | None = common.VIEW_OPTION,
    record: Path | None = RECORD_OPTION,
) -> None:
    """Teach the robot a gait: the model search by default, Algorithm 1 with --method paper
    (196 evaluations of robot time per round)."""
    config = common.resolve_config(ctx, robot=robot, seed=seed, realtime=realtime)
    invocation = Invocation(common.state(ctx).config_path, robot, seed, realtime)
    settings = _settings(ctx)  # the setting options above, by name
    if resume is None:
        plans = new_plans(
            config,
            reward=reward,
            coef=coef,
            settings=settings,
            out=out,
            log=log,
            gaits_dir=gaits_dir,
            logs_dir=logs_dir,
            replace=replace,
            hint=None if hint is None else locate(hint, config).path,
            use_hint=not no_hint,
        )
        with watched(view, record, config, "search", searches=len(plans)) as shown:
            _run_plans(ctx, config, plans, invocation, shown)
        return
    resumed = resume_plan(
        config,
        resume,
        rig_identity,
        reward=reward,
        coef=coef,
        seed_given=seed is not None,
        settings=settings,
        out=out,
        log=log,
        gaits_dir=gaits_dir,
        logs_dir=logs_dir,
        replace=replace,
        hint=hint,
        use_hint=not no_hint,
    )
    logged = resumed.log
    common.console.print(
        f"resuming {resume}: {len(logged.evaluations)} of {resumed.plan.total} evaluations done"
        + (" (truncated last line ignored)" if logged.truncated else ""),
        markup=False,
        soft_wrap=True,
    )
    with (
        lock_outputs([resumed.plan]),
        watched(view, record, resumed.config, "search") as shown,
    ):
        _execute(ctx, resumed.config, resumed.plan, invocation, resume_log=logged, view=shown)


def refine_cmd(
    ctx: typer.Context,
    gait_file: Path = typer.Argument(..., help="Searched gait (primitive pairs) to refine."),
    rounds: int | None = ROUNDS_OPTION,
    reward: str | None = REWARD_OPTION,
    coef: str | None = COEF_OPTION,
    cycles: int | None = CYCLES_OPTION,
    step_delay: float | None = typer.Option(
        None, "--step-delay", help="Seconds per step (default: the gait's, else the config's)."
    ),
    settle_time: float | None = SETTLE_OPTION,
    out: Path | None = typer.Option(
        None, "--out", "-o", help="Gait file to write (default: GAIT_FILE; the old one is kept)."
    ),
    log: Path | None = LOG_OPTION,
    logs_dir: Path | None = LOGS_DIR_OPTION,
    measure_cycles: int | None = MEASURE_CYCLES_OPTION,
    measure_repeats: int | None = MEASURE_REPEATS_OPTION,
    method: str | None = METHOD_OPTION,
    method_seed: int | None = METHOD_SEED_OPTION,
    budget: str | None = BUDGET_OPTION,
    replace: bool = REPLACE_OPTION,
    robot: str | None = common.ROBOT_OPTION,
    seed: int | None = common.SEED_OPTION,
    realtime: bool | None = common.REALTIME_OPTION,
    view: str | None = common.VIEW_OPTION,
    record: Path | None = RECORD_OPTION,
) -> None:
    """Refine a searched gait: search again from it (the model by default; --method paper:
    Algorithm 1, --rounds rounds chained)."""
    config = common.resolve_config(ctx, robot=robot, seed=seed, realtime=realtime)
    invocation = Invocation(common.state(ctx).config_path, robot, seed, realtime)
    settings = _settings(ctx)  # the setting options above, by name
    settings.check()
    found = locate(gait_file, config)  # a shipped gait is refined in its copy (made below)
    plan = refine_plan(
        config,
        found.user if out is None else found.path,
        load_gait(found.path, config, online=False),  # refined: a new estimate from its measure
        reward=reward,
        coef=coef,
        settings=settings,
        out=out,
        log=log,
        logs_dir=logs_dir,
        replace=replace,
    )
    common.print_notes(take(found, config, write=out is None)[1])
    with lock_outputs([plan]), watched(view, record, config, "refine") as shown:
        _execute(ctx, config, plan, invocation, view=shown)


def register(app: typer.Typer) -> None:
    app.command("search")(search_cmd)
    app.command("refine")(refine_cmd)
