"""The closed-loop controllers a trace can use, by name, and the one call that runs a trace.

- ``predictive`` (the default): a pose every cycle and the next gait chosen from the error
  predicted over the next few cycles (:mod:`hsagait.trace.predictive`); follows curves.
- ``threshold``: the paper's scheduler with anticipation (:mod:`hsagait.trace.scheduler`):
  drift checked every ``check_every`` cycles, corrected when it passes (or is about to pass)
  the tolerance.
- ``paper``: the paper's rule exactly (correct only a drift past the tolerance).

A new controller plugs in here: a member of :class:`Controller` and a branch in :func:`trace`,
returning a :class:`~hsagait.trace.session.TraceResult` from a ``TraceSession``.
"""

from __future__ import annotations

from pathlib import Path

from hsagait.errors import Choice, TraceError
from hsagait.rig import Rig
from hsagait.trace.library import GaitLibrary
from hsagait.trace.paths import Polyline
from hsagait.trace.predictive import check_motion, trace_predictive
from hsagait.trace.scheduler import trace_closed_loop
from hsagait.trace.session import Observer, RowObserver, TraceResult


class Controller(Choice):
    """The closed-loop controllers, by the name the ``controller`` setting takes."""

    PREDICTIVE = "predictive"
    THRESHOLD = "threshold"
    PAPER = "paper"


PREDICTIVE, THRESHOLD, PAPER = Controller.PREDICTIVE, Controller.THRESHOLD, Controller.PAPER
CONTROLLERS = Controller.names()


def check_controller(name: str) -> Controller:
    """The controller called ``name``; a one-line error naming the allowed ones otherwise."""
    return Controller.parse(name, "controller", TraceError)


def check_path_for(controller: str, path: Polyline, library: GaitLibrary, label: str) -> None:
    """What the controller refuses before the robot moves (a curve too tight to follow)."""
    if check_controller(controller) == PREDICTIVE:
        check_motion(path, library, label)


def trace(
    rig: Rig,
    path: Polyline,
    library: GaitLibrary,
    *,
    controller: str = PREDICTIVE,
    tolerance: tuple[float, float, float] | None = None,
    check_every: int | None = None,
    log_path: Path | None = None,
    observer: Observer | None = None,
    on_row: RowObserver | None = None,
) -> TraceResult:
    """Trace ``path`` (table frame) closed loop with ``controller``; the robot ends at neutral.

    Raises :class:`~hsagait.trace.session.TraceStopped` (log saved) on a safety stop.
    """
    chosen = check_controller(controller)
    if chosen == PREDICTIVE:
        return trace_predictive(
            rig, path, library, tolerance=tolerance, log_path=log_path, observer=observer,
            on_row=on_row,
        )  # fmt: skip
    return trace_closed_loop(
        rig,
        path,
        library,
        tolerance=tolerance,
        check_every=check_every,
        log_path=log_path,
        observer=observer,
        anticipate=chosen == THRESHOLD,
        on_row=on_row,
    )
