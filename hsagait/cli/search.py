"""`hsagait search` and `hsagait refine`: Algorithm 1 on the robot, logged and resumable."""

from __future__ import annotations

import math
import shlex
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import typer
from rich import box
from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)
from rich.table import Table

from hsagait.cli import common
from hsagait.cli.play import velocity_table
from hsagait.config import RobotConfig
from hsagait.errors import GaitError, HsagaitError, SearchError, check_whole
from hsagait.gait import check_step_delay, load_gait, neutral_pairs
from hsagait.reward import PRESETS, Reward, preset, resolve_reward, reward_from_dict
from hsagait.search import SearchEvent
from hsagait.searchlog import SearchLog, check_compatible, read_log, robot_identity
from hsagait.searchrun import (
    SearchOutcome,
    SearchPlan,
    WorkspacePause,
    check_log_path,
    check_output_folder,
    default_log_path,
    run_search,
)

EXIT_INTERRUPTED = 130


@dataclass(frozen=True)
class _Invocation:
    """The global options needed to repeat a command exactly (for the resume line)."""

    config: Path | None
    robot: str | None
    seed: int | None
    realtime: bool | None

    def resume_command(self, log: Path) -> str:
        parts = ["hsagait"]
        if self.config is not None:
            parts += ["--config", str(self.config)]
        parts += ["search", "--resume", str(log)]
        if self.robot is not None:
            parts += ["--robot", self.robot]
        if self.seed is not None:
            parts += ["--seed", str(self.seed)]
        if self.realtime is not None:
            parts.append("--realtime" if self.realtime else "--fast")
        return shlex.join(parts)


BAR_MIN_WIDTH = 104  # narrower terminals get no bar, so the numbers fit (80 columns)


class _Progress:
    """Rich progress display fed by the search observer; also the user prompt on hardware.

    Columns: preset, [bar,] evaluation i/N, round (searches of 2+ rounds), leg, candidate,
    best reward, elapsed, ETA. Without the bar the line fits 80 columns with the longest
    primitive names.
    """

    def __init__(
        self, title: str, total: int, rounds: int = 1, console: Console | None = None
    ) -> None:
        console = console or common.console
        bar = [BarColumn(bar_width=20)] if console.width >= BAR_MIN_WIDTH else []
        self.rounds = rounds
        self.progress = Progress(
            TextColumn("[bold]{task.description}"),
            *bar,
            MofNCompleteColumn(),
            TextColumn("{task.fields[detail]}", markup=False),
            TimeElapsedColumn(),
            TextColumn("ETA"),
            TimeRemainingColumn(),
            console=console,
        )
        self.task = self.progress.add_task(title, total=total, detail="", completed=0)

    def __enter__(self) -> _Progress:
        self.progress.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.progress.stop()

    def observe(self, event: SearchEvent) -> None:
        a, b = event.candidate
        where = f"r{event.round + 1} {event.leg}" if self.rounds > 1 else f"leg {event.leg}"
        self.progress.update(
            self.task,
            completed=event.number + 1,
            detail=f"{where} {a}>{b} best {event.best_reward:+.4f}",
        )

    def prompt(self, pause: WorkspacePause) -> None:
        self.progress.stop()
        where = (
            ""
            if pause.pose is None
            else f" at ({pause.pose.x:+.3f}, {pause.pose.y:+.3f}) m, "
            f"{pause.distance:.3f} m from the wall (margin {pause.margin:g} m)"
        )
        common.err_console.print(f"search paused: {pause.reason}{where}.")
        common.ask_to_move_back()
        self.progress.start()


def _default_cycles(config: RobotConfig, reward: Reward) -> int:
    return config.search.cycles_rotation if reward.rotation else config.search.cycles_translation


def _step_delay(value: float | None) -> None:
    if value is not None:
        check_step_delay(value, "--step-delay")


def _settle(value: float | None) -> None:
    if value is not None and not (math.isfinite(value) and value >= 0):
        raise SearchError(f"--settle: value {value:g} must be a finite number of seconds >= 0")


def _whole(name: str, value: int | None) -> None:
    if value is not None:
        check_whole(name, value, SearchError)


def _summary(outcome: SearchOutcome, config: RobotConfig, plan: SearchPlan) -> None:
    console = common.console
    console.print(f"[bold]{plan.reward.name}: chosen primitive pair per leg")
    table = Table()
    table.add_column("leg")
    table.add_column("step 1")
    table.add_column("step 2")
    for leg, (a, b) in outcome.result.pairs.items():
        table.add_row(leg, a, b)
    console.print(table)
    console.print("[bold]reward per round[/] (before = the start gait's own evaluation)")
    rounds = Table()
    for col in ("round", "before", "after"):
        rounds.add_column(col, justify="right")
    for k, (before, after) in enumerate(outcome.round_rewards, start=1):
        rounds.add_row(str(k), "-" if before is None else f"{before:+.4f}", f"{after:+.4f}")
    console.print(rounds)
    v = outcome.gait.velocity
    if v is not None:
        delay = v.step_delay or plan.step_delay
        console.print(
            velocity_table(
                f"re-measured velocity ({v.repeats} × {v.cycles} cycles at {delay:g} s/step)",
                [(outcome.gait.name, v.mean, len(outcome.gait.steps) * delay, "mean")],
                config.body_length,
            )
        )
        r = plan.reward.of_velocity(v.mean, config.body_length)
        console.print(
            f"reward of the re-measured velocity: {r:+.4f} "
            f"(best during the search {outcome.result.reward:+.4f})"
        )
    motion = outcome.motion_time
    ratio = f"{outcome.wall_time / motion:.3f}" if motion > 0 else "-"
    console.print(
        f"evaluations: {outcome.live_evaluations} run now"
        + (f", {outcome.replayed} replayed from the log" if outcome.replayed else "")
        + f"; wall time {outcome.wall_time:.1f} s against pure motion {motion:.1f} s "
        f"(ratio {ratio}); workspace pauses: {outcome.pauses}"
    )
    if outcome.replay_mismatches:
        common.err_console.print(
            f"warning: {outcome.replay_mismatches} of {outcome.replayed} replayed evaluations "
            "did not reproduce their logged reward; the resumed part ran from a different "
            "simulator state"
        )
    console.print(f"gait written to {outcome.out}", markup=False, soft_wrap=True)
    if outcome.backup is not None:
        console.print(f"previous version kept as {outcome.backup}", markup=False, soft_wrap=True)
    console.print(f"search log: {outcome.log}", markup=False, soft_wrap=True)


def _abbreviations(names: tuple[str, ...]) -> dict[str, str]:
    """Short unique names for primitives (initials: tilt_front -> tf); full names on a clash."""
    short = {n: "".join(part[:1] for part in n.split("_") if part) or n for n in names}
    return short if len(set(short.values())) == len(short) else {n: n for n in names}


def _library_summary(outcomes: list[tuple[SearchPlan, SearchOutcome]], config: RobotConfig) -> None:
    """The table closing ``--reward all``: pairs, re-measured velocity and reward per preset.

    Laid out to fit 80 columns: abbreviated primitives, velocities to 3 decimals, file names
    without the folder (said once in the title; the full figures are in the gait files).
    """
    short = _abbreviations(config.primitive_names)
    folders = {str(outcome.out.parent) for _, outcome in outcomes}
    where = f" in {folders.pop()}/" if len(folders) == 1 else ""
    table = Table(
        title=f"gait library{where}",
        box=box.SIMPLE_HEAD,
        padding=0,
        show_edge=False,
    )
    table.add_column("preset", no_wrap=True)
    table.add_column(f"pairs {' '.join(config.legs)}", no_wrap=True)
    for col in ("x BL", "y BL", "θ rad"):
        table.add_column(col, justify="right", no_wrap=True)
    table.add_column("reward", justify="right", no_wrap=True)
    table.add_column("file", overflow="fold")
    for plan, outcome in outcomes:
        legs = outcome.gait.legs or {}
        pairs = " ".join(f"{short[a]}>{short[b]}" for a, b in legs.values()) or "-"
        v = outcome.gait.velocity
        if v is None:
            cells = ["-"] * 4
        else:
            x, y, th = v.mean
            bl = config.body_length
            r = plan.reward.of_velocity(v.mean, bl)
            cells = [f"{x / bl:+.3f}", f"{y / bl:+.3f}", f"{th:+.3f}", f"{r:+.4f}"]
        name = outcome.out.name if where else str(outcome.out)
        table.add_row(plan.reward.name, pairs, *cells, name)
    common.console.print(table)
    legend = (
        ""
        if short == {n: n for n in short}
        else "; " + " ".join(f"{s}={n}" for n, s in short.items())
    )
    common.console.print(
        f"re-measured velocity per cycle; reward of that velocity; pairs step 1>step 2{legend}",
        markup=False,
    )


def _execute(
    ctx: typer.Context,
    config: RobotConfig,
    plan: SearchPlan,
    invocation: _Invocation,
    *,
    resume_log: SearchLog | None = None,
    time_label: str = "total time",
) -> SearchOutcome:
    """Open the rig, run, report; on interruption or error, say how to resume."""
    common.console.print(
        f"{plan.command} {plan.reward.describe()}: {plan.total} "
        f"evaluations, {plan.cycles} cycle(s) each at {plan.step_delay:g} s/step; "
        f"log {plan.log}",
        markup=False,
        soft_wrap=True,
    )
    started = time.monotonic()
    try:
        with (
            common.open_rig(ctx, config) as rig,
            _Progress(plan.reward.name, plan.total, plan.rounds) as progress,
        ):
            outcome = run_search(
                rig,
                plan,
                resume=resume_log,
                replay=rig.kind == "sim",
                observer=progress.observe,
                prompt=progress.prompt,
            )
    except KeyboardInterrupt:
        common.err_console.print(
            f"interrupted; robot sent to neutral; log kept: {plan.log}", soft_wrap=True
        )
        common.err_console.print(
            f"resume with: {invocation.resume_command(plan.log)}", soft_wrap=True
        )
        raise typer.Exit(EXIT_INTERRUPTED) from None
    except Exception as exc:
        if isinstance(exc, HsagaitError):
            message = str(exc)
        elif common.state(ctx).verbose:
            raise
        else:
            message = f"unexpected {type(exc).__name__}: {exc} (run with --verbose for details)"
        common.err_console.print(f"error: {message}", markup=False, soft_wrap=True)
        if plan.log.exists():
            common.err_console.print(
                f"robot sent to neutral; log kept: {plan.log}; "
                f"resume with: {invocation.resume_command(plan.log)}",
                markup=False,
                soft_wrap=True,
            )
        raise typer.Exit(1) from None
    _summary(outcome, config, plan)
    common.console.print(f"{time_label} {time.monotonic() - started:.1f} s")
    return outcome


def _given(ctx: typer.Context, name: str) -> bool:
    """True when the user gave option ``name`` (not its default)."""
    source = ctx.get_parameter_source(name)  # an enum; typer's click is internal, so by name
    return source is not None and source.name not in ("DEFAULT", "DEFAULT_MAP")


def _check_resume_options(ctx: typer.Context, logged: SearchLog, asked: dict[str, Any]) -> None:
    """Refuse an option that would change the logged search (one equal to the log is fine)."""
    h = logged.header
    kept = "a resumed search keeps its logged settings"
    logged_values: dict[str, tuple[str, Any]] = {
        "cycles": ("--cycles", h.cycles),
        "step_delay": ("--step-delay", h.step_delay),
        "settle": ("--settle", h.settle_time),
        "rounds": ("--rounds", h.rounds),
        "measure_cycles": ("--measure-cycles", int(h.extra.get("measure_cycles", 5))),
        "measure_repeats": ("--measure-repeats", int(h.extra.get("measure_repeats", 3))),
    }
    for name, (option, value) in logged_values.items():
        if _given(ctx, name) and asked[name] != value:
            raise SearchError(
                f"{option} {asked[name]:g}: the log {logged.path} was started with "
                f"{option} {value:g}; {kept} (drop {option})"
            )
    log = asked["log"]
    if log is not None and Path(log).absolute() != Path(logged.path).absolute():
        raise SearchError(
            f"--log {log}: a resumed search appends to the log it resumes ({logged.path}); "
            "drop --log"
        )
    for name, option in (("gaits_dir", "--gaits-dir"), ("logs_dir", "--logs-dir")):
        if _given(ctx, name):
            raise SearchError(
                f"{option}: a resumed search writes the output file named in its log "
                f"({h.path(h.out)}); {kept}; drop {option}, or give --out FILE"
            )


REWARD_OPTION = typer.Option(
    None,
    "--reward",
    "-r",
    help=f"Reward preset: {', '.join(PRESETS)}, or 'all' (the six in turn).",
)
COEF_OPTION = typer.Option(
    None,
    "--coef",
    help="Custom coefficients 'a=1,e=-0.1' (overriding --reward's) or a YAML file of a..f.",
)
ROUNDS_OPTION = typer.Option(1, "--rounds", help="Rounds of Algorithm 1 (2+ chains refinement).")
CYCLES_OPTION = typer.Option(
    None,
    "--cycles",
    help="Gait cycles per evaluation (default: config search.cycles_rotation for turn "
    "presets, search.cycles_translation otherwise).",
)
STEP_DELAY_OPTION = typer.Option(None, "--step-delay", help="Seconds per step (default: config).")
SETTLE_OPTION = typer.Option(
    None, "--settle", help="Seconds to wait before each pose measurement (default: config)."
)
OUT_OPTION = typer.Option(None, "--out", "-o", help="Gait file to write.")
LOG_OPTION = typer.Option(None, "--log", help="Search log to write (default: logs/...jsonl).")
LOGS_DIR_OPTION = typer.Option(Path("logs"), "--logs-dir", help="Folder for default log names.")
MEASURE_CYCLES_OPTION = typer.Option(
    5, "--measure-cycles", help="Cycles per run when re-measuring the final gait."
)
MEASURE_REPEATS_OPTION = typer.Option(
    3, "--measure-repeats", help="Runs when re-measuring the final gait."
)


def _check_run_options(
    rounds: int,
    cycles: int | None,
    measure_cycles: int,
    measure_repeats: int,
    step_delay: float | None,
    settle: float | None,
) -> None:
    """The options search and refine share, checked before anything moves."""
    _whole("--rounds", rounds)
    _whole("--cycles", cycles)
    _whole("--measure-cycles", measure_cycles)
    _whole("--measure-repeats", measure_repeats)
    _step_delay(step_delay)
    _settle(settle)


def search_cmd(
    ctx: typer.Context,
    reward: str | None = REWARD_OPTION,
    coef: str | None = COEF_OPTION,
    rounds: int = ROUNDS_OPTION,
    cycles: int | None = CYCLES_OPTION,
    step_delay: float | None = STEP_DELAY_OPTION,
    settle: float | None = SETTLE_OPTION,
    out: Path | None = OUT_OPTION,
    gaits_dir: Path = typer.Option(Path("gaits"), "--gaits-dir", help="Folder for gait files."),
    log: Path | None = LOG_OPTION,
    logs_dir: Path = LOGS_DIR_OPTION,
    resume: Path | None = typer.Option(
        None, "--resume", help="Continue the search of this log (no evaluation is repeated)."
    ),
    measure_cycles: int = MEASURE_CYCLES_OPTION,
    measure_repeats: int = MEASURE_REPEATS_OPTION,
    robot: str | None = common.ROBOT_OPTION,
    seed: int | None = common.SEED_OPTION,
    realtime: bool | None = common.REALTIME_OPTION,
) -> None:
    """Teach the robot a gait with Algorithm 1 (196 evaluations per round)."""
    config = common.resolve_config(ctx, robot=robot, seed=seed, realtime=realtime)
    invocation = _Invocation(common.state(ctx).config_path, robot, seed, realtime)
    _check_run_options(rounds, cycles, measure_cycles, measure_repeats, step_delay, settle)

    if resume is not None:
        if reward == "all":
            raise SearchError(
                "--reward all cannot be combined with --resume (a log holds one preset)"
            )
        logged = read_log(resume)
        h = logged.header
        if seed is None and h.robot == "sim" and config.robot == "sim" and h.seed is not None:
            config = config.with_sim(seed=h.seed)  # the log records the simulator's seed
        asked = resolve_reward(reward, coef) if (reward or coef) else None
        check_compatible(logged, asked, robot_identity(config))
        if logged.finished:
            raise SearchError(f"{resume}: this search already finished; nothing to resume")
        _check_resume_options(
            ctx,
            logged,
            {
                "cycles": cycles,
                "step_delay": step_delay,
                "settle": settle,
                "rounds": rounds,
                "measure_cycles": measure_cycles,
                "measure_repeats": measure_repeats,
                "log": log,
            },
        )
        plan = SearchPlan.from_log(logged, out)
        check_output_folder(
            plan.out, None if out is not None else f"output file {plan.out} (named in the log)"
        )
        common.console.print(
            f"resuming {resume}: {len(logged.evaluations)} of {plan.total} evaluations done"
            + (" (truncated last line ignored)" if logged.truncated else ""),
            markup=False,
            soft_wrap=True,
        )
        _execute(ctx, config, plan, invocation, resume_log=logged)
        return

    if reward == "all":
        if coef is not None:
            raise SearchError("--reward all runs the six presets; it takes no --coef")
        if out is not None or log is not None:
            raise SearchError(
                "--reward all writes one file per preset: "
                "use --gaits-dir and --logs-dir, not --out/--log"
            )
        rewards = [preset(name) for name in PRESETS]
    else:
        rewards = [resolve_reward(reward, coef)]

    plans = []
    for r in rewards:
        target = out if out is not None else gaits_dir / f"{r.name}.yaml"
        check_output_folder(target)
        plans.append(
            SearchPlan(
                reward=r,
                cycles=cycles if cycles is not None else _default_cycles(config, r),
                step_delay=step_delay if step_delay is not None else config.step_delay,
                settle_time=settle if settle is not None else config.search.settle_time,
                start=neutral_pairs(config),
                rounds=rounds,
                legs=config.legs,
                primitives=config.primitive_names,
                out=target,
                log=log if log is not None else default_log_path(logs_dir, r),
                measure_cycles=measure_cycles,
                measure_repeats=measure_repeats,
            )
        )
    for plan in plans:
        check_log_path(plan.log)
    started = time.monotonic()
    outcomes: list[tuple[SearchPlan, SearchOutcome]] = []
    for k, plan in enumerate(plans):
        if len(plans) > 1:
            common.console.print(f"[bold]preset {k + 1} of {len(plans)}: {plan.reward.name}")
        try:
            label = f"time for '{plan.reward.name}'" if len(plans) > 1 else "total time"
            outcomes.append((plan, _execute(ctx, config, plan, invocation, time_label=label)))
        except typer.Exit:
            rest = [p.reward.name for p in plans[k + 1 :]]
            if rest:
                common.err_console.print(
                    f"not yet searched: {', '.join(rest)} (run them with --reward NAME)"
                )
            raise
    if len(plans) > 1:
        _library_summary(outcomes, config)
        common.console.print(
            f"total time {time.monotonic() - started:.1f} s for {len(plans)} presets"
        )


def refine_cmd(
    ctx: typer.Context,
    gait_file: Path = typer.Argument(..., help="Searched gait (primitive pairs) to refine."),
    rounds: int = ROUNDS_OPTION,
    reward: str | None = REWARD_OPTION,
    coef: str | None = COEF_OPTION,
    cycles: int | None = CYCLES_OPTION,
    step_delay: float | None = typer.Option(
        None, "--step-delay", help="Seconds per step (default: the gait's, else the config's)."
    ),
    settle: float | None = SETTLE_OPTION,
    out: Path | None = typer.Option(
        None, "--out", "-o", help="Gait file to write (default: GAIT_FILE; the old one is kept)."
    ),
    log: Path | None = LOG_OPTION,
    logs_dir: Path = LOGS_DIR_OPTION,
    measure_cycles: int = MEASURE_CYCLES_OPTION,
    measure_repeats: int = MEASURE_REPEATS_OPTION,
    robot: str | None = common.ROBOT_OPTION,
    seed: int | None = common.SEED_OPTION,
    realtime: bool | None = common.REALTIME_OPTION,
) -> None:
    """Refine a searched gait: Algorithm 1 started from it, --rounds times."""
    config = common.resolve_config(ctx, robot=robot, seed=seed, realtime=realtime)
    invocation = _Invocation(common.state(ctx).config_path, robot, seed, realtime)
    _check_run_options(rounds, cycles, measure_cycles, measure_repeats, step_delay, settle)
    gait = load_gait(gait_file, config)
    if not gait.searched or gait.legs is None:
        raise GaitError(
            f"{gait_file}: has {len(gait.steps)} raw steps, not primitive pairs; refine works "
            "on searched gaits (a 'legs' field); run `hsagait search` to make one"
        )
    if reward == "all":
        raise SearchError("refine: --reward all is for `hsagait search`; refine takes one preset")
    if reward is not None or coef is not None:
        r = resolve_reward(reward, coef)
        stored = None if gait.reward is None else reward_from_dict(gait.reward, str(gait_file))
        if out is None and stored is not None and not r.same_as(stored):
            raise SearchError(
                f"{gait_file}: searched for reward {stored.describe()}, not {r.describe()}; "
                "refining in place would overwrite it: give --out FILE to write the refined "
                "gait elsewhere"
            )
    elif gait.reward is not None:
        r = reward_from_dict(gait.reward, str(gait_file))
    else:
        raise SearchError(f"{gait_file}: the gait names no reward; give --reward or --coef")
    target = out if out is not None else gait_file
    check_output_folder(target)
    plan = SearchPlan(
        reward=r,
        cycles=cycles if cycles is not None else _default_cycles(config, r),
        step_delay=step_delay if step_delay is not None else (gait.step_delay or config.step_delay),
        settle_time=settle if settle is not None else config.search.settle_time,
        start=dict(gait.legs),
        rounds=rounds,
        legs=config.legs,
        primitives=config.primitive_names,
        out=target,
        log=log if log is not None else default_log_path(logs_dir, r, "refine"),
        command="refine",
        source_gait=str(gait_file),
        measure_cycles=measure_cycles,
        measure_repeats=measure_repeats,
    )
    check_log_path(plan.log)
    _execute(ctx, config, plan, invocation)


def register(app: typer.Typer) -> None:
    app.command("search")(search_cmd)
    app.command("refine")(refine_cmd)
