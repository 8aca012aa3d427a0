"""Root of the ``hsagait`` command: global options, error handling, command registration."""

from __future__ import annotations

import logging
import os
import signal
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import typer
from typer.core import TyperGroup
from typer.exceptions import Abort, TyperException

from hsagait import __version__
from hsagait.cli import common, layout, parsing
from hsagait.config import find_user_config, read_config_file
from hsagait.errors import HsagaitError


def bare_view_flag(args: list[str]) -> list[str]:
    """``--view`` alone means "spawn a viewer": click options cannot take an optional value,
    so a ``--view`` not followed by a recording name (``*.rrd``) or a viewer's address
    (``rerun+http://…``) becomes ``--view=spawn``."""
    out: list[str] = []
    for k, arg in enumerate(args):
        if arg == "--":
            return out + args[k:]
        following = args[k + 1] if k + 1 < len(args) else ""
        if arg == "--view" and not (
            following.lower().endswith(".rrd")
            or following == common.SPAWN_VIEW
            or following.lower().startswith(common.VIEW_URL_SCHEMES)
        ):
            out.append(f"--view={common.SPAWN_VIEW}")
        else:
            out.append(arg)
    return out


class _Group(TyperGroup):
    """Every :class:`HsagaitError` becomes one line on stderr and exit 1; Ctrl-C exits 130 and
    SIGTERM 143 (:func:`report_interrupted`, the one place that maps them)."""

    def invoke(self, ctx: Any) -> Any:
        try:
            return super().invoke(ctx)
        except HsagaitError as exc:
            common.err_console.print(
                f"error: {common.message(exc, ctx)}", markup=False, soft_wrap=True
            )
            raise typer.Exit(1) from None
        except KeyboardInterrupt as exc:
            # Commands park the robot in their own `finally`; this only reports it.
            raise typer.Exit(report_interrupted(exc)) from None

    def main(
        self,
        args: Sequence[str] | None = None,
        *rest: Any,
        standalone_mode: bool = True,
        **kwargs: Any,
    ) -> Any:
        """Usage errors too become one line: ``error: …`` (exit 2), not a boxed panel.

        The global options may also follow the command (``hsagait track --config F``): they
        are moved in front of it before parsing."""
        common.reset_interrupt()
        try:
            argv = hoist_global_options(list(sys.argv[1:] if args is None else args))
        except ValueError as exc:
            common.err_console.print(f"error: {exc}", markup=False, soft_wrap=True)
            sys.exit(2)
        rest = (bare_view_flag(argv), *rest)
        kwargs["standalone_mode"] = False
        if not standalone_mode:
            return super().main(*rest, **kwargs)
        try:
            rv = super().main(*rest, **kwargs)
        except TyperException as exc:  # typer's click: usage errors, bad values, no args
            ctx = getattr(exc, "ctx", None)
            if type(exc).__name__ == "NoArgsIsHelpError" and ctx is not None:
                typer.echo(ctx.get_help())
                sys.exit(2)
            hint = f" (see '{ctx.command_path} --help')" if ctx is not None else ""
            message = exc.format_message() if hasattr(exc, "format_message") else str(exc)
            common.err_console.print(f"error: {message}{hint}", markup=False, soft_wrap=True)
            sys.exit(getattr(exc, "exit_code", 2))
        except Abort:  # click's own word for a KeyboardInterrupt outside a command
            sys.exit(report_interrupted(None))
        sys.exit(rv if isinstance(rv, int) else 0)


def report_interrupted(exc: BaseException | None) -> int:
    """Say how a command stopped by Ctrl-C or SIGTERM ended, after its clean-up, in one line:
    the command's own (``common.Interrupted(line)``) or "robot left safe"; return the exit
    code (130, or 143 for SIGTERM)."""
    word, code = common.interrupted()
    said = str(exc) if isinstance(exc, common.Interrupted) else "stopped, robot left safe"
    common.err_console.print(f"{word}: {said}", markup=False, soft_wrap=True)
    return code


# Global options that may be given after the command too, and whether each takes a value.
GLOBAL_OPTIONS = {"--config": True, "-c": True, "--verbose": False, "-v": False}


def hoist_global_options(argv: list[str]) -> list[str]:
    """``argv`` with the global options found after the command moved before it (a value
    given as ``--config=F`` too); ValueError for one given both before and after."""
    before: list[str] = []
    after: list[str] = []
    hoisted: list[str] = []
    seen_before: set[str] = set()
    command_seen = False
    i = 0
    while i < len(argv):
        token = argv[i]
        if token == "--":
            after.extend(argv[i:])
            break
        name, eq, _ = token.partition("=")
        canonical = {"-c": "--config", "-v": "--verbose"}.get(name, name)
        if name in GLOBAL_OPTIONS and (not eq or GLOBAL_OPTIONS[name]):
            takes_value = GLOBAL_OPTIONS[name] and not eq
            group = argv[i : i + 2] if takes_value else [token]
            if not command_seen:
                seen_before.add(canonical)
                before.extend(group)
            elif canonical in seen_before and GLOBAL_OPTIONS[name]:
                raise ValueError(f"{canonical} given twice (before and after the command)")
            else:
                hoisted.extend(group)
            i += len(group)
            continue
        if not command_seen and not token.startswith("-"):
            command_seen = True
        (after if command_seen else before).append(token)
        i += 1
    return before + hoisted + after


app = parsing.Typer(
    cls=_Group,
    name="hsagait",
    help="Teach a soft quadruped (the HSABot) to walk: gait search, tracking and tracing.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"hsagait {__version__}")
        raise typer.Exit()


@app.callback()
def root(
    ctx: typer.Context,
    config: Path | None = typer.Option(
        None,
        "--config",
        "-c",
        help="Robot config YAML (default: ./hsagait.yaml if present); may also follow the command.",
    ),
    verbose: bool = typer.Option(False, "--verbose", "-v", help="More detail on stderr."),
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Print the version and exit."
    ),
) -> None:
    st = common.state(ctx)
    st.config_path = config
    # A config that cannot be read is refused by every command, also by one that never reads
    # it (`calibrate board`): a --config naming no file, or a broken ./hsagait.yaml, is not
    # silently ignored. (Only the file's YAML is read here: the fields are checked by the
    # commands that load the config.)
    user = find_user_config(config)
    if user is not None:
        read_config_file(user)
    st.verbose = verbose
    logging.basicConfig(level=logging.INFO if verbose else logging.WARNING, format="%(message)s")


def _register() -> None:
    from hsagait.cli import play

    play.register(app)

    from hsagait.cli import search

    search.register(app)

    from hsagait.cli import maintain

    maintain.register(app)

    from hsagait.cli import measure, trace

    trace.register(app)
    measure.register(app)

    from hsagait.cli import devices, servo

    servo.register(app)
    devices.register(app)

    from hsagait.cli import calibrate, export, plot, track, view

    track.register(app)
    calibrate.register(app)
    view.register(app)
    plot.register(app)
    export.register(app)

    from hsagait.cli import virtual

    virtual.register(app)

    from hsagait.cli import sim

    sim.register(app)

    # A group (trace, calibrate, ...) reports its subcommand's errors itself, so that their
    # messages name the flags of the subcommand that ran (common.message).
    for group in app.registered_groups:
        group.cls = _Group
    layout.unwrap_help(app)  # help paragraphs wrap at the terminal's width, not mid-sentence


_register()
common.set_root(lambda: typer.main.get_command(app))


def _terminate(signum: int, frame: object) -> None:
    """SIGINT and SIGTERM (a closed terminal, `kill`): the first unwinds the command like
    Ctrl-C, so every `finally` that parks the servos, joins a camera thread and closes the
    search log runs (the firmware watchdog covers `kill -9`). A second one while it cleans up
    is not raised (an exception there would cut the clean-up short, and leave threads in
    native code at exit); a third ends the process at once."""
    count = common.note_signal(signum == signal.SIGTERM)
    if count == 1:
        raise KeyboardInterrupt
    if count == 2:
        os.write(2, b"still stopping (parking, closing files); once more to quit at once\n")
        return
    _, code = common.interrupted()
    os._exit(code)


def install_signal_handlers() -> None:
    """SIGINT and SIGTERM go to :func:`_terminate`; SIGINT also when the command was started
    from a job that ignores it (a shell's `cmd &` without job control passes SIG_IGN on): a
    search or a trace must stop, park the servos and keep its log whoever asks."""
    signal.signal(signal.SIGTERM, _terminate)
    signal.signal(signal.SIGINT, _terminate)


def main() -> None:
    install_signal_handlers()
    try:
        app()
    finally:
        # The command is over and has said how: a signal now (a second Ctrl-C) must not
        # kill the exiting interpreter, which puts the default handlers back for its end.
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        signal.signal(signal.SIGINT, signal.SIG_IGN)
