"""Shared CLI plumbing: global state, config resolution, rig building, the console, and how
library errors name the command-line flags."""

from __future__ import annotations

import functools
import os
import re
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import typer
from rich.console import Console
from typer._click.core import Context
from typer._click.globals import get_current_context

from hsagait.adapt import Saved, drift_line, saved_line
from hsagait.config import RobotConfig, find_user_config, load_config
from hsagait.damage import sudden_line
from hsagait.diagnose import suspect
from hsagait.errors import HsagaitError, RigError, command_line
from hsagait.factory import make_rig, rig_identity
from hsagait.rig import Rig
from hsagait.workspace import PauseObserver, Prompt, WorkspacePause

if TYPE_CHECKING:
    from hsagait.view import View

SPAWN_VIEW = "spawn"  # what a bare --view means (hsagait.view.SPAWN)
VIEW_URL_SCHEMES = ("rerun://", "rerun+http://", "rerun+https://")  # hsagait.view.URL_SCHEMES

console = Console(width=int(os.environ.get("HSAGAIT_WIDTH", "0")) or None, highlight=False)
err_console = Console(stderr=True, highlight=False)

# A library field whose flag is named after neither its option's parameter nor its long flag
# (see flag_names): ``store`` is named in messages that point at the switch that turns storing
# off. (The search's ``settle_time`` is ``--settle``'s parameter name, so it is found.)
_OTHER_FLAGS = {"store": "--no-store"}


class _Parameter(Protocol):
    """What flag_names reads of a click parameter."""

    name: str | None
    opts: list[str]


class _Command(Protocol):
    """What flag_names reads of a click command (a group has ``commands`` too)."""

    params: list[Any]


def _commands(command: _Command) -> Iterator[_Command]:
    """``command`` and every command below it, depth first in registration order."""
    yield command
    for sub in getattr(command, "commands", {}).values():
        yield from _commands(sub)


def flag_names(commands: Iterable[_Command]) -> dict[str, str]:
    """The flag that sets each library field a message may name as ``{field}``
    (hsagait.errors), read off the commands' options: a field is an option's parameter name
    (``method_seed``) or a long flag's name (``annotate`` for ``--annotate``), shown as the
    option's first long flag (an alias: as itself). The first command that has the field decides."""
    names: dict[str, str] = {}
    every: set[str] = set()
    for command in commands:
        for param in command.params:
            option: _Parameter = param
            every.update(option.opts, getattr(option, "secondary_opts", ()))
            flags = [o for o in option.opts if o.startswith("--")]
            if not flags or option.name is None:
                continue
            names.setdefault(option.name, flags[0])
            for flag in flags:  # an alias too (view's --save is also --view)
                names.setdefault(flag[2:].replace("-", "_"), flag)
    return names | {field: flag for field, flag in _OTHER_FLAGS.items() if flag in every}


def _paths(command: _Command, path: str = "hsagait") -> Iterator[tuple[str, _Command]]:
    """(command line, command) for ``command`` and every command below it, depth first."""
    yield path, command
    for name, sub in getattr(command, "commands", {}).items():
        yield from _paths(sub, f"{path} {name}")


def _elsewhere(root: _Command) -> dict[str, str]:
    """Each field as the command line of the first command that has it (``hsagait search
    --resume``): how a message names a setting the running command does not take."""
    names: dict[str, str] = {}
    for path, command in _paths(root):
        for field, flag in flag_names([command]).items():
            names.setdefault(field, f"`{path} {flag}`")
    return names


_ROOT: list[Callable[[], _Command]] = []  # how to build the whole command tree (app.py sets it)


def set_root(build: Callable[[], _Command]) -> None:
    """Tell :func:`message` how to build the whole ``hsagait`` command tree (hsagait.cli.app
    does, so that this module need not import the app: no import circle)."""
    _ROOT[:] = [build]
    _app_command.cache_clear()


@functools.cache
def _app_command() -> _Command:
    """The whole ``hsagait`` command tree (for a message shown outside a command)."""
    if not _ROOT:
        raise RuntimeError("hsagait.cli.app has not set the command tree (common.set_root)")
    return _ROOT[0]()


def message(exc: HsagaitError, ctx: Context | None = None) -> str:
    """A library error as the user of the command line reads it (fields shown as flags): the
    flags of the command ``ctx`` runs (default: the one running now), the subcommand it
    invoked and the groups above it; a field none of them takes is shown with the command
    that takes it (``hsagait search --resume``), never as a flag the running command
    lacks. A field inside a suggested command (```hsagait doctor {port} PORT```) is a flag
    of that command. Outside a command, the flags of every command (a field names the same
    flag in each: tests/test_cli_flags.py)."""
    ctx = ctx or get_current_context(silent=True)  # Typer's click, not click's own
    if ctx is None:
        root = _app_command()
        return _render(exc, flag_names(_commands(root)), root)
    running: list[_Command] = [ctx.command]
    name = ctx.invoked_subcommand
    sub = getattr(ctx.command, "commands", {}).get(name) if name is not None else None
    if sub is not None:
        running.append(sub)
    parent = ctx.parent
    while parent is not None:
        running.append(parent.command)
        parent = parent.parent
    root = ctx.find_root().command
    return _render(exc, _elsewhere(root) | flag_names(running), root)


_COMMAND_LINE = re.compile(r"\x60hsagait [^\x60]*\x60")  # \x60: a backtick


def _render(exc: HsagaitError, names: dict[str, str], root: _Command) -> str:
    """``exc``'s message with each field as a flag: in a suggested command line, a flag of
    the command it names; elsewhere ``names``'."""

    def line(match: re.Match[str]) -> str:
        command = root
        for word in match.group(0).strip("`").split()[1:]:
            command = getattr(command, "commands", {}).get(word, command)
        return _fields(match.group(0), exc.fields, names | flag_names([command]))

    text = _COMMAND_LINE.sub(line, exc.template)
    return _fields(text, exc.fields, names)


def _fields(text: str, fields: Sequence[str], names: dict[str, str]) -> str:
    """``text`` with each ``{field}`` of ``fields`` as ``names[field]`` (default: the field)."""
    for field in fields:
        text = text.replace("{" + field + "}", names.get(field, field))
    return text


# How a run that was stopped from outside ends, the same for every command: Ctrl-C exits 130
# "interrupted", SIGTERM (a closed terminal, `kill`) exits 143 "interrupted by SIGTERM"
# (hsagait.cli.app's signal handler and exit_interrupted).
EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143


@dataclass
class _Stop:
    """The stop signals since the command began (set by hsagait.cli.app's handler)."""

    signal: str = ""  # "SIGTERM" when the first one was
    count: int = 0


_STOPPED_BY = _Stop()


class Interrupted(KeyboardInterrupt):
    """Ctrl-C or SIGTERM, re-raised by a command after its clean-up with the line that says
    how it stopped (instead of "stopped, robot left safe"); still a KeyboardInterrupt."""

    def __init__(self, line: str) -> None:
        super().__init__(line)


def note_signal(terminated: bool) -> int:
    """Count a stop signal (SIGTERM if ``terminated``); the first one decides the exit code.
    Returns how many have come since the command began."""
    _STOPPED_BY.count += 1
    if _STOPPED_BY.count == 1 and terminated:
        _STOPPED_BY.signal = "SIGTERM"
    return _STOPPED_BY.count


def note_terminated() -> None:
    """Record that the interrupt being raised came from SIGTERM."""
    _STOPPED_BY.signal = "SIGTERM"


def interrupted() -> tuple[str, int]:
    """The word for the interrupt under way and its exit code: ('interrupted', 130) for
    Ctrl-C, ('interrupted by SIGTERM', 143) for SIGTERM."""
    if _STOPPED_BY.signal:
        return f"interrupted by {_STOPPED_BY.signal}", EXIT_TERMINATED
    return "interrupted", EXIT_INTERRUPTED


def reset_interrupt() -> None:
    """Forget earlier stop signals (each command starts afresh)."""
    _STOPPED_BY.signal = ""
    _STOPPED_BY.count = 0


def note_created(folder: Path | None) -> None:
    """Say that a missing output folder was created (``folder`` None: nothing was)."""
    if folder is not None:
        err_console.print(f"created folder {folder}", markup=False, soft_wrap=True)


def kept_note(backup: Path | None) -> str:
    """' (previous version kept as PATH)', or '' when there was no previous version."""
    return f" (previous version kept as {backup})" if backup is not None else ""


@dataclass
class AppState:
    config_path: Path | None = None
    verbose: bool = False
    quiet_notice: bool = False  # the "using the simulator" note was printed already
    robot_chosen: bool = False  # --robot was given: no note needed


def state(ctx: typer.Context) -> AppState:
    root = ctx.find_root()
    if not isinstance(root.obj, AppState):
        root.obj = AppState()
    return root.obj


def resolve_config(
    ctx: typer.Context,
    *,
    robot: str | None = None,
    seed: int | None = None,
    realtime: bool | None = None,
) -> RobotConfig:
    """The config for this command: packaged default, user file, then command-line options."""
    st = state(ctx)
    config = load_config(st.config_path)
    st.robot_chosen = st.robot_chosen or robot is not None
    if robot is not None:
        config = config.with_robot(robot)
    changes: dict[str, object] = {}
    if seed is not None:
        changes["seed"] = seed
    if realtime is not None:
        changes["realtime"] = realtime
    if changes:
        config = config.with_sim(**changes)
    return config


def open_rig(ctx: typer.Context, config: RobotConfig) -> Rig:
    """Build the rig, saying which robot it is when nothing chose one (the packaged default)."""
    note_default_robot(ctx, config)
    return make_rig(config)


def age_rig(rig: Rig, hours: float | None) -> None:
    """``--age``: wear the simulated robot by ``hours`` of walking first (None: not asked)."""
    if hours is None:
        return
    if rig.sim is None:
        raise RigError("--age: only the simulated robot can be aged; drop --age on hardware")
    rig.sim.age(hours)


def note_default_robot(ctx: typer.Context, config: RobotConfig) -> None:
    """Once per command: when no --robot, --config or ./hsagait.yaml chose the robot, say which
    one the packaged default drives."""
    st = state(ctx)
    if st.robot_chosen or st.quiet_notice or find_user_config(st.config_path) is not None:
        return
    st.quiet_notice = True
    err_console.print(
        f"note: no robot configured (no --config, no ./hsagait.yaml): using "
        f"{rig_identity(config).description}",
        soft_wrap=True,
    )


def workspace_prompt(what: str) -> Prompt:
    """The hardware workspace pause of ``what`` ('search', 'measure'): say why, wait for the
    user to carry the robot back."""

    def prompt(pause: WorkspacePause) -> None:
        where = ""
        if pause.pose is not None and pause.distance is not None:
            where = (
                f"{pause.where()}, {pause.distance:.3f} m from the wall (margin {pause.margin:g} m)"
            )
        err_console.print(f"{what} paused: {pause.reason}{where}.", markup=False)
        ask_to_move_back()

    return prompt


def workspace_paused(what: str) -> PauseObserver:
    """The line ``what`` ('play', 'measure') says when the rig carried the robot back by itself
    (on hardware :func:`workspace_prompt` has said why already)."""

    def paused(pause: WorkspacePause, action: str) -> None:
        if action != "recenter":
            return
        where = pause.where()
        if pause.distance is not None:
            where += f", {max(pause.distance, 0):.3f} m from the wall (margin {pause.margin:g} m)"
        err_console.print(
            f"{what} paused: {pause.reason}{where}; the simulator carried it back to the centre",
            markup=False,
            soft_wrap=True,
        )

    return paused


VIEW_HELP = (
    "Watch live in Rerun: --view spawns a viewer, --view FILE.rrd saves a recording, "
    "--view rerun+http://HOST:PORT/proxy streams to a running viewer (needs the 'view' extra)."
)
VIEW_OPTION = typer.Option(None, "--view", metavar="[FILE.rrd]", help=VIEW_HELP)


@contextmanager
def view_session(view: str | None, config: RobotConfig, what: str) -> Iterator[View | None]:
    """The live view the user asked for (``--view``), closed (and flushed) on every exit."""
    if view is None:
        yield None
        return
    from hsagait.view import View

    session = View(view, config, application=f"hsagait {what}")
    try:
        yield session
    finally:
        session.close()
        where = "the viewer" if view == SPAWN_VIEW else view
        dropped = (
            f", {session.dropped} dropped (the view fell behind or the viewer refused them: "
            "records are dropped rather than slow the robot; the run and its files are whole)"
            if session.dropped
            else ""
        )
        lost = f"; the viewer was lost ({session.lost})" if session.lost else ""
        err_console.print(
            f"view: {session.sent} records sent to {where}{dropped}{lost}",
            markup=False,
            soft_wrap=True,
        )


def viewed(rig: Rig, view: View | None) -> Rig:
    """``rig``, shown in ``view`` if there is one."""
    if view is None:
        return rig
    from hsagait.view import wrap_rig

    return wrap_rig(rig, view)


def ask_to_move_back() -> None:
    """On hardware, wait for the user to carry the robot back; Ctrl-D/Ctrl-C stops the run."""
    try:
        typer.prompt(
            "Move the robot back to the cage centre (tags visible), then press Enter",
            default="",
            show_default=False,
            err=True,
        )
    except typer.Abort:
        raise KeyboardInterrupt from None


IGNORE_ONLINE_OPTION = typer.Option(
    False,
    "--ignore-online",
    help="Use the measured gait velocities only: neither read nor update the gait files' "
    "online estimates (docs/adaptation.md).",
)


def print_notes(lines: list[str]) -> None:
    """Lines about the velocities a command uses (online estimates, drifted gaits), on stderr."""
    for line in lines:
        err_console.print(line, markup=False, soft_wrap=True)


def report_online(saved: Sequence[Saved], config: RobotConfig | None = None) -> int:
    """Say what a command added to the online estimates, the gaits that have drifted with it
    (those that had before were named when it began), the gaits that changed suddenly (with
    ``config``: where the simulator's fault map says the change points) and the files that
    could not be updated; return how many could not."""
    line = saved_line(saved)
    if line is not None:
        err_console.print(line, markup=False, soft_wrap=True)
    failed = 0
    for s in saved:
        if s.problem is not None:
            failed += 1
            err_console.print(
                f"error: online velocity of {s.name} not updated: {message(s.problem)}",
                markup=False,
                soft_wrap=True,
            )
        elif s.newly_drifted and s.drift is not None:
            err_console.print(drift_line(s.name, s.path, s.drift), markup=False, soft_wrap=True)
    changes = [s.change for s in saved if s.change is not None]
    hit = [c for c in changes if c.sudden]
    if hit:
        where = fault = None
        if config is not None:
            try:
                found = suspect(config, changes, None)
            except HsagaitError:
                found = None  # a gait file gone meanwhile: say what is known
            if found is not None:
                where = (
                    f"the data points to {found.text()}"
                    if found.clear
                    else "the data cannot tell which leg or servo (more gaits would narrow it)"
                )
                fault = found.fault.spec() if found.clear else None
        folder = hit[0].path.parent
        relearn = (
            f"re-learn the gaits with {command_line('maintain', folder, '--damage', fault)}"
            if fault
            else f"re-learn the gaits it hit with {command_line('maintain', folder)}"
        )
        line = sudden_line(hit, where, relearn)
        if line is not None:
            err_console.print(line, markup=False, soft_wrap=True)
    return failed


ROBOT_OPTION = typer.Option(None, "--robot", help="Rig to use: sim or hsabot (default: config).")
SEED_OPTION = typer.Option(None, "--seed", help="Simulator seed (robot-to-robot variation).")
REALTIME_OPTION = typer.Option(
    None, "--realtime/--fast", help="Pace the simulator to wall time (default: config)."
)
