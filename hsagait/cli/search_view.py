"""What `hsagait search` and `hsagait refine` show: the progress line, the summary of one search
and the table closing ``--reward all``."""

from __future__ import annotations

import os
import shlex
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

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
from hsagait.errors import command_line
from hsagait.library import shipped_folder
from hsagait.search import SearchEvent, SearchOutcome, SearchPlan
from hsagait.search.methods import MODEL, PAPER, RACE
from hsagait.view import View
from hsagait.workspace import WorkspacePause

BAR_MIN_WIDTH = 104  # narrower terminals get no bar, so the numbers fit (80 columns)


@dataclass(frozen=True)
class Invocation:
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


def heading(plan: SearchPlan) -> None:
    """What is about to run (and the output folders made for it)."""
    for folder in plan.created:
        common.note_created(folder)
    most = "at most " if plan.method == MODEL else ""  # the model stops once settled
    restarts = f" ({plan.attempts} attempts, then a race of their results)" * (plan.attempts > 1)
    common.console.print(
        f"{plan.command} {plan.reward.describe()}: {most}{plan.total} "
        f"evaluations{restarts}, {plan.cycles} cycle(s) each at {plan.step_delay:g} s/step; "
        f"log {plan.log}",
        markup=False,
        soft_wrap=True,
    )
    if plan.hint_sources:
        common.console.print(
            f"the model tries {hint_text(plan.hint_sources)} early (one evaluation "
            "each; --no-hint searches from scratch)",
            markup=False,
            soft_wrap=True,
        )


def hint_text(sources: Sequence[str]) -> str:
    """The hints' sources as a user reads them: files from the working folder, the shipped
    library's by name (``the shipped library's forward.yaml, ...``), the rest as logged."""
    shipped = str(shipped_folder()) + os.sep
    here = str(Path.cwd()) + os.sep  # the sources are absolute; shown from here
    if all(s.startswith(shipped) for s in sources):
        return f"the shipped library's {', '.join(s[len(shipped) :] for s in sources)}"
    shown = [
        f"shipped {s[len(shipped) :]}"
        if s.startswith(shipped)
        else s[len(here) :]
        if s.startswith(here)
        else s
        for s in sources
    ]
    return f"{'the gait' if len(shown) == 1 else 'the gaits'} of {', '.join(shown)}"


class OwnLog:
    """The log a run opened itself (the only one its resume hint may name)."""

    def __init__(self, plan: SearchPlan) -> None:
        self.plan = plan
        self.path: Path | None = None

    def opened(self, log: Path) -> None:
        self.path = log
        if log != self.plan.log:
            common.console.print(f"log {self.plan.log} was taken: writing {log}", markup=False)


def stopped(word: str, log: Path | None, invocation: Invocation) -> None:
    """After an interrupt (``word`` 'interrupted: ', …) or an error (''): the robot is safe,
    and how to resume the log this run wrote, if it wrote one."""
    if log is None:
        common.err_console.print(f"{word}robot sent to neutral; no log was written")
        return
    common.err_console.print(
        f"{word}robot sent to neutral; log kept: {log}"
        + ("\n" if word else "; ")
        + f"resume with: {invocation.resume_command(log)}",
        markup=False,
        soft_wrap=True,
    )


def progress_parts(plan: SearchPlan) -> int:
    """What the progress line counts: Algorithm 1's rounds, or the model's attempts."""
    return plan.rounds if plan.method == PAPER else plan.attempts


class SearchProgress:
    """Rich progress display fed by the search observer; also the user prompt on hardware.

    Columns: preset, [bar,] evaluation i/N, round (searches of 2+ rounds), leg, candidate
    (the model: its phase and the reward measured), best reward, elapsed, ETA. Without the
    bar the line fits 80 columns with the longest primitive names. The model's restarts
    (``rounds``: its attempts) print a line above it as each attempt and the race begin.
    """

    def __init__(
        self, title: str, total: int, rounds: int = 1, console: Console | None = None
    ) -> None:
        console = console or common.console
        bar = [BarColumn(bar_width=20)] if console.width >= BAR_MIN_WIDTH else []
        self.rounds = rounds
        self.part = -1  # the model's attempt (or race) last announced
        self.preset = title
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

    def __enter__(self) -> SearchProgress:
        self.progress.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.progress.stop()

    def observe(self, event: SearchEvent) -> None:
        if event.phase == "tree":  # Algorithm 1: the round, the leg and the candidate pair
            a, b = event.candidate
            where = f"r{event.round + 1} {event.leg}" if self.rounds > 1 else f"leg {event.leg}"
            detail = f"{where} {a}>{b} best {event.best_reward:+.4f}"
        else:  # another method: its phase, the reward just measured and the best mean
            if self.rounds > 1 and event.round != self.part:  # the model's restarts
                self.part = event.round
                what = (
                    "race of the attempts' results"
                    if event.phase == RACE
                    else f"attempt {event.round + 1} of {self.rounds}"
                )
                self.progress.console.print(f"{self.preset}: {what}", markup=False)
            detail = f"{event.phase} {event.result.reward:+.4f} best {event.best_reward:+.4f}"
            if event.best_spread is not None:
                detail += f" ±{event.best_spread:.4f} ({event.best_count}x)"
        self.progress.update(self.task, completed=event.number + 1, detail=detail)

    def observer(self, view: View | None) -> Callable[[SearchEvent], None]:
        """What the search reports each evaluation to: this line, and the live view if any."""
        if view is None:
            return self.observe
        preset = self.preset

        def observe(event: SearchEvent) -> None:
            self.observe(event)
            view.evaluation(preset, event)

        return observe

    @staticmethod
    def show_velocity(view: View | None, outcome: SearchOutcome) -> None:
        """The final gait's re-measured velocity, in the live view."""
        if view is not None and outcome.gait.velocity is not None:
            view.velocity(outcome.gait.name, outcome.gait.velocity)

    def prompt(self, pause: WorkspacePause) -> None:
        """The hardware workspace pause, with the progress line out of the way."""
        self.progress.stop()
        common.workspace_prompt("search")(pause)
        self.progress.start()


def round_labels(outcome: SearchOutcome, plan: SearchPlan) -> list[str]:
    """What each round of the result is: Algorithm 1's rounds (or the model's one search)
    "1", "2", ...; the model's restarts "attempt 1", ..., then "race" (or "result" when every
    attempt found the same gait and there was no race)."""
    rounds = outcome.result.rounds
    if plan.method == PAPER or len(rounds) == 1:
        return [str(k) for k in range(1, len(rounds) + 1)]
    last = "race" if rounds[-1].evaluations else "result"
    return [f"attempt {k}" for k in range(1, len(rounds))] + [last]


def summary(outcome: SearchOutcome, config: RobotConfig, plan: SearchPlan) -> None:
    console = common.console
    console.print(f"[bold]{plan.reward.name}: chosen primitive pair per leg")
    table = Table()
    table.add_column("leg")
    table.add_column("step 1")
    table.add_column("step 2")
    for leg, (a, b) in outcome.result.pairs.items():
        table.add_row(leg, a, b)
    console.print(table)
    labels = round_labels(outcome, plan)
    if labels[0] == "1":
        console.print("[bold]reward per round[/] (before = the start gait's own evaluation)")
    else:
        console.print(
            "[bold]reward per attempt, then their race[/] (before = the start gait's own "
            "evaluation)"
        )
    rounds = Table()
    rounds.add_column("round")
    for col in ("evaluations", "before", "after"):
        rounds.add_column(col, justify="right")
    for label, found in zip(labels, outcome.result.rounds, strict=True):
        before = "-" if found.start_reward is None else f"{found.start_reward:+.4f}"
        rounds.add_row(label, str(found.evaluations), before, f"{found.reward:+.4f}")
    console.print(rounds)
    v = outcome.gait.velocity
    if v is not None:
        delay = v.step_delay or plan.step_delay
        console.print(
            velocity_table(
                f"re-measured velocity ({v.repeats} × {v.cycles} cycles at {delay:g} s/step)",
                [(outcome.gait.name, v.mean, len(outcome.gait.steps) * delay)],
                config.body_length,
            )
        )
        r = plan.reward.of_velocity(v.mean, config.body_length)
        console.print(
            f"reward of the re-measured velocity: {r:+.4f} "
            f"(best during the search {outcome.result.reward:+.4f})"
        )
    done = outcome.live_evaluations + outcome.from_log
    if plan.method == MODEL and done < plan.total:
        left = plan.total - done
        why = (
            "a pass over every leg step measured no new gait and changed nothing"
            if plan.attempts == 1
            else "the last attempt settled (a pass over every leg step measured no new gait), "
            "or attempts that found the same gait needed no race between them"
        )
        console.print(
            f"{'settled' if plan.attempts == 1 else 'stopped'} after {done} of {plan.total} "
            f"evaluations: {why}, so the rest of the budget "
            f"({left} evaluations, {left * plan.seconds_per_evaluation:.0f} s of robot time) "
            "was not needed",
            soft_wrap=True,
        )
    motion = outcome.motion_time
    ratio = f"{outcome.wall_time / motion:.3f}" if motion > 0 else "-"
    console.print(
        f"evaluations: {outcome.live_evaluations} run now"
        + (f", {outcome.from_log} replayed from the log" if outcome.from_log else "")
        + f"; wall time {outcome.wall_time:.1f} s against pure motion {motion:.1f} s "
        f"(ratio {ratio}: wall time per second of gait playing; below 1 the simulator runs "
        f"faster than real time, above 1 is overhead); workspace pauses: {outcome.pauses} "
        "(times the robot was brought back from near a wall or a lost tag)",
        soft_wrap=True,
    )
    if outcome.replay_mismatches:
        common.err_console.print(
            f"warning: {outcome.replay_mismatches} of {outcome.from_log} replayed evaluations "
            "did not reproduce their logged reward; the resumed part ran from a different "
            "simulator state"
        )
    kept, compared = outcome.kept, outcome.compared
    if kept is not None:
        beside = kept.compared
        console.print(
            f"not replaced: the gait already in {outcome.out} scores "
            f"{beside.existing_reward:+.4f} ({beside.basis}, same reward), the new one "
            f"{beside.new_reward:+.4f}; the better one stays active. New gait written to "
            f"{kept.candidate} (search again with --replace to make the new one active)",
            markup=False,
            soft_wrap=True,
        )
        if outcome.kept_online is not None:
            common.report_online([outcome.kept_online])
    else:
        against = (
            ""
            if compared is None
            else f" (it scores {compared.new_reward:+.4f}, the gait it replaces "
            f"{compared.existing_reward:+.4f}, {compared.basis})"
        )
        console.print(f"gait written to {outcome.out}{against}", markup=False, soft_wrap=True)
    if outcome.backup is not None:
        console.print(f"previous version kept as {outcome.backup}", markup=False, soft_wrap=True)
    console.print(f"search log: {outcome.log}", markup=False, soft_wrap=True)
    from hsagait.search.log import read_log
    from hsagait.search.plots import default_plot_path, plot_search

    plot = default_plot_path(outcome.log)
    plot_search(read_log(outcome.log), plot)
    console.print(
        f"search plot: {plot} ({command_line('plot', outcome.log)} draws it again)",
        markup=False,
        soft_wrap=True,
    )


def _abbreviations(names: tuple[str, ...]) -> dict[str, str]:
    """Short unique names for primitives (initials: tilt_front -> tf); full names on a clash."""
    short = {n: "".join(part[:1] for part in n.split("_") if part) or n for n in names}
    return short if len(set(short.values())) == len(short) else {n: n for n in names}


def library_summary(outcomes: list[tuple[SearchPlan, SearchOutcome]], config: RobotConfig) -> None:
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
        active = outcome.active
        legs = active.legs or {}
        pairs = " ".join(f"{short[a]}>{short[b]}" for a, b in legs.values()) or "-"
        v = active.velocity
        if outcome.kept is not None and outcome.kept.compared.velocity is not None:
            v = outcome.kept.compared.velocity  # as measured beside the new gait
        if v is None:
            cells = ["-"] * 4
        else:
            x, y, th = v.mean
            bl = config.body_length
            r = plan.reward.of_velocity(v.mean, bl)
            cells = [f"{x / bl:+.3f}", f"{y / bl:+.3f}", f"{th:+.3f}", f"{r:+.4f}"]
        name = outcome.out.name if where else str(outcome.out)
        if outcome.kept is not None:
            name += " (kept)"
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
    kept = [plan.reward.name for plan, outcome in outcomes if outcome.kept is not None]
    if kept:
        common.console.print(
            f"(kept): {', '.join(kept)}: the gait already there scored better than the new "
            "search's, measured beside it, and stays active (that measurement shown); the new "
            "ones are in .history/ (--replace writes them)",
            markup=False,
            soft_wrap=True,
        )
