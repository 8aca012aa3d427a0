"""`--record FILE.mcap`: the option and the recording session of the commands that move the
robot (hsagait.export.record does the work).

trace, goto and play hand their recording on; a search runs inside :func:`watched`, and its
run (one per session) finds the session's recording with :func:`active`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

import typer

from hsagait.cli import common
from hsagait.config import RobotConfig
from hsagait.errors import HsagaitError
from hsagait.rig import Rig
from hsagait.search.algorithm import SearchEvent
from hsagait.trace.log import LogRow

if TYPE_CHECKING:
    from hsagait.export.record import Recording
    from hsagait.view import View

RECORD_OPTION = typer.Option(
    None,
    "--record",
    metavar="FILE.mcap",
    help="Write the run to MCAP while it goes (poses, servo commands, rewards, pauses; "
    "crash-safe: a killed run leaves what it did; the 'export' extra).",
)


_ACTIVE: list[Recording] = []  # the recording of the session under way (one at most)


def active() -> Recording | None:
    """The recording of the session under way (:func:`record_session`), if any."""
    return _ACTIVE[-1] if _ACTIVE else None


@contextmanager
def watched(
    view: str | None, record: Path | None, config: RobotConfig, what: str, *, searches: int = 1
) -> Iterator[View | None]:
    """The live view and the recording of a search (``--reward all``: no recording)."""
    if record is not None and searches > 1:
        raise HsagaitError(
            "{record} records one search; with {reward} all record each preset on its own",
            fields=("record", "reward"),
        )
    with common.view_session(view, config, what) as shown, record_session(record, config):
        yield shown


def check_record(path: Path | None) -> None:
    """Refuse a ``--record`` no run could write, before the run's other outputs are made."""
    if path is not None:
        from hsagait.export.record import check_record_name

        check_record_name(path)


@contextmanager
def record_session(path: Path | None, config: RobotConfig) -> Iterator[Recording | None]:
    """The recording asked for (``--record``), closed with how the run ended on every exit."""
    if path is None:
        yield None
        return
    from hsagait.export.record import Recording

    recording = Recording(path, config, keep=config.files.history_versions)
    _ACTIVE.append(recording)
    if recording.created is not None:
        common.console.print(f"created folder {recording.created}", markup=False, soft_wrap=True)
    status = "run finished"
    try:
        yield recording
    except KeyboardInterrupt:
        status = "run interrupted"
        raise
    except typer.Exit as stop:
        status = "run finished" if stop.exit_code == 0 else f"run stopped (exit {stop.exit_code})"
        raise
    except BaseException as exc:
        status = f"run stopped: {exc}"
        raise
    finally:
        _ACTIVE.remove(recording)
        recording.close(status)
        kept = f" (previous kept as {recording.backup})" if recording.backup else ""
        common.err_console.print(
            f"record: {sum(recording.counts.values())} messages in {path}{kept}",
            markup=False,
            soft_wrap=True,
        )


def recorded(rig: Rig, recording: Recording | None) -> Rig:
    """``rig``, recorded if there is a recording."""
    return rig if recording is None else recording.wrap(rig)


def observed(
    observer: Callable[[SearchEvent], None], recording: Recording | None
) -> Callable[[SearchEvent], None]:
    """``observer``, and the recording told of each evaluation."""
    return observer if recording is None else recording.observer(observer)


def trace_rows(view: View | None, recording: Recording | None) -> Callable[[LogRow], None] | None:
    """What a trace tells each pose-log row to: the live view and the recording, if any."""
    hearers = [h.trace_row for h in (view, recording) if h is not None]
    if not hearers:
        return None

    def hear(row: LogRow) -> None:
        for hearer in hearers:
            hearer(row)

    return hear
