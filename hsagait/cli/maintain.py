"""`hsagait maintain`: re-learn the gaits whose online velocity drifted (hsagait/maintain.py)."""

from __future__ import annotations

import contextlib
import time
from collections.abc import Sequence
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
from hsagait.config import RobotConfig, SimFault
from hsagait.config.sim import parse_fault
from hsagait.diagnose import map_gait
from hsagait.errors import HsagaitError
from hsagait.gait import Pair, gait_files, load_gait
from hsagait.maintain import (
    MEASURE_CYCLES,
    MEASURE_REPEATS,
    Damage,
    Job,
    Maintained,
    Maintenance,
    describe_jobs,
    describe_left,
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
    damage: str | None = typer.Option(
        None,
        "--damage",
        help="Recover from damage, e.g. 'weak C 0.4' or 'dead A1' (as a sudden-change warning "
        "names it): re-learn every searched gait in 64 evaluations (unless --budget), trying "
        "first what the simulator walks with that fault.",
    ),
    robot: str | None = common.ROBOT_OPTION,
    seed: int | None = common.SEED_OPTION,
    realtime: bool | None = common.REALTIME_OPTION,
) -> None:
    """Re-learn the gaits that drifted from their measured velocity: refine each (one round
    by default) and re-measure it; the previous versions go to .history/. With --damage,
    re-learn every searched gait of a damaged robot quickly."""
    config = common.resolve_config(ctx, robot=robot, seed=seed, realtime=realtime)
    fault = None if damage is None else parse_fault(damage)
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
    known = None if fault is None or check else _map(folder, config, fault)
    maintenance = plan_maintenance(folder, config, settings, logs_dir=logs_dir, damage=known)
    _print_plan(maintenance, folder, config.adapt.min_cycles)
    if maintenance.jobs and not check:
        started = time.monotonic()
        with contextlib.ExitStack() as stack:
            shown = _Progress(stack)
            stack.enter_context(lock_outputs(maintenance.plans))
            rig = stack.enter_context(common.open_rig(ctx, config))
            common.age_rig(rig, age)
            done = run_maintenance(
                rig, maintenance, settings, prompt=shown.prompt, on_job=shown.on_job,
                observer=shown.observer, on_done=shown.on_done,
            )  # fmt: skip
        common.console.print(_summary(done, folder))
        common.console.print(f"total time {time.monotonic() - started:.1f} s")


def _map(folder: Path, config: RobotConfig, fault: SimFault) -> Damage:
    """The simulator's map of the damaged robot: per searched gait of ``folder``, what the
    simulator walks with ``fault`` (hsagait/diagnose.py), to try first."""
    hints: dict[Path, tuple[dict[str, Pair], ...]] = {}
    common.err_console.print(
        f"mapping the damage ({fault.describe()}) in the simulator: a search per gait",
        markup=False,
        soft_wrap=True,
    )
    for path in gait_files(Path(folder)):
        try:
            gait = load_gait(path, config)
        except HsagaitError:
            continue  # plan_maintenance names it
        if gait.searched and gait.reward is not None:
            hints[path] = (map_gait(config, gait, fault),)
    return Damage(fault.spec(), hints, f"simulator map ({fault.spec()})")


def _print_plan(maintenance: Maintenance, folder: Path, min_cycles: int) -> None:
    """The files that could not be read, the drifted gaits and what will be done with each,
    and the gaits left as they are."""
    for problem in maintenance.problems:  # skipped: the rest of the folder is maintained
        common.err_console.print(
            f"warning: skipped, not a gait file maintain can read: {common.message(problem)}",
            markup=False,
            soft_wrap=True,
        )
    others = describe_left(maintenance, min_cycles)
    if not maintenance.jobs:
        rest = f" ({'; '.join(others)})" if others else ""
        common.console.print(f"no gait in {folder} has drifted{rest}", markup=False, soft_wrap=True)
        return
    common.console.print(
        f"{len(maintenance.jobs)} drifted gait(s) in {folder}:", markup=False, soft_wrap=True
    )
    for line in describe_jobs(maintenance.jobs):
        common.console.print(f"  {line}", markup=False, soft_wrap=True)
    for line in others:
        common.console.print(f"  left as they are: {line}", markup=False, soft_wrap=True)


class _Progress:
    """What the jobs show as they run: a heading per job, a search's progress line (entered
    on ``stack``, closed when the job is done), the outcome, and the workspace pauses."""

    def __init__(self, stack: contextlib.ExitStack) -> None:
        self.stack = stack
        self.now: SearchProgress | None = None

    def on_job(self, job: Job) -> None:
        common.console.print(describe_jobs([job])[0], style="bold", markup=False)

    def observer(self, job: Job) -> SearchObserver | None:
        if job.plan is None:
            return None
        shown = SearchProgress(job.name, job.plan.total, progress_parts(job.plan))
        self.now = self.stack.enter_context(shown)
        return shown.observe

    def on_done(self, done: Maintained) -> None:
        shown, self.now = self.now, None
        if shown is not None:
            shown.__exit__(None, None, None)
        common.console.print(_done_line(done), markup=False, soft_wrap=True)

    def prompt(self, pause: WorkspacePause) -> None:
        if self.now is not None:
            self.now.prompt(pause)
        else:
            common.workspace_prompt("maintain")(pause)


def _done_line(done: Maintained) -> str:
    """What became of one drifted gait, and how its re-measured velocity changed."""
    what = "re-learned"
    if done.kept and done.outcome is not None and done.outcome.kept is not None:
        what = (
            "the refined gait scored worse than the old one "
            f"({done.outcome.kept.compared.basis}; kept as "
            f"{done.outcome.kept.candidate}); the old one re-measured"
        )
    return (
        f"{done.job.name}: {what}, {_change(done)} along its axis against the "
        f"velocity it drifted from{common.kept_note(done.backup)}"
    )


def _summary(done: Sequence[Maintained], folder: Path) -> Table:
    """The table of what maintenance did, a row per drifted gait."""
    table = Table(title=f"maintained in {folder}")
    for column in ("gait", "drifted (online)", "re-measured change", "done"):
        table.add_column(column)
    for d in done:
        v = d.after.velocity
        table.add_row(
            d.job.name,
            f"damaged: {d.job.damage}" if d.job.drift is None else d.job.drift.short(),
            _change(d) + ("" if v is None else f" ({v.repeats} x {v.cycles} cycles)"),
            "re-measured (refined kept out)"
            if d.kept
            else ("refined" if d.outcome is not None else "re-measured"),
        )
    return table


def register(app: typer.Typer) -> None:
    app.command("maintain")(maintain_cmd)
