"""Repeated velocity measurement of a gait: mean and spread per cycle, stored in the gait file.

``repeats`` runs of ``cycles`` cycles each are played back to back (the end pose of one is the
start pose of the next). Before each run the :class:`~hsagait.workspace.WorkspaceGuard` makes
sure the robot is clear of the cage walls and its tag is seen, recovering if not (the
simulator carries the robot back; on hardware ``prompt`` asks the user to); a run whose end
pose is lost is repeated. The robot is left at neutral on every exit path.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial
from pathlib import Path

from hsagait.adapt import Saved, back_to_back, fold, now, update_online
from hsagait.config import RobotConfig
from hsagait.errors import GaitError, HsagaitError, RigError, TagNotVisible, check_whole
from hsagait.evaluate import Measurement, evaluate, velocity_from
from hsagait.fileio import WRITE_WAIT, OutputLock, check_output_path, check_writable
from hsagait.gait import (
    Gait,
    OnlineVelocity,
    Velocity,
    check_step_delay,
    load_gait,
    save_with_backup,
)
from hsagait.interfaces import NEUTRAL, Pose
from hsagait.rig import Rig
from hsagait.workspace import MAX_PAUSES, Prompt, WorkspaceGuard

TAG_LOST_IN_RUN = "robot tag lost during a run (run repeated)"


def check_measure_settings(cycles: int, repeats: int, step_delay: float | None = None) -> None:
    """Refuse settings ``measure_gait`` would refuse, before anything moves."""
    check_whole("cycles", cycles, GaitError)
    check_whole("repeats", repeats, GaitError)
    if step_delay is not None:
        check_step_delay(step_delay)


def measure_gait(
    rig: Rig,
    gait: Gait,
    *,
    cycles: int,
    repeats: int,
    step_delay: float,
    settle_time: float = 0.0,
    prompt: Prompt | None = None,
) -> tuple[Velocity, list[Measurement]]:
    """Play ``repeats`` x ``cycles`` cycles of ``gait``; return its velocity and each run."""
    check_measure_settings(cycles, repeats, step_delay)
    guard = WorkspaceGuard(rig, settle_time=settle_time, prompt=prompt)
    runs: list[Measurement] = []
    try:
        start: Pose | None = guard.ready()
        cuts = 0
        while len(runs) < repeats:
            start = guard.ready(start)
            try:
                m = evaluate(rig, gait, cycles, step_delay, start=start, settle_time=settle_time)
            except TagNotVisible:
                cuts += 1
                if cuts > MAX_PAUSES:
                    raise RigError(
                        f"robot tag lost in {cuts} runs in a row; check the camera and tags"
                    ) from None
                guard.recover(TAG_LOST_IN_RUN, None)
                start = None
                continue
            cuts = 0
            runs.append(m)
            start = m.end
    finally:
        rig.robot.apply(NEUTRAL)
    return velocity_from(runs, step_delay), runs


def store_velocity(
    path: Path,
    gait: Gait,
    velocity: Velocity,
    config: RobotConfig,
    estimate: Callable[[Gait], OnlineVelocity | None] | None = None,
    *,
    lock: bool = True,
) -> tuple[Gait, Path | None]:
    """Write ``velocity`` into the gait file at ``path`` (atomically), the previous version
    kept in ``<folder>/.history/`` as the search does (``files.history_versions`` copies);
    return the new gait and that copy.

    A read-modify-write under the file's output lock (as the online estimates are written,
    waiting up to ``WRITE_WAIT`` s for another command's write; ``lock=False`` when the caller
    already holds it): the file is read again, so that what
    another command wrote meanwhile is kept (its online estimate is the one ``estimate``
    continues), and nothing is stored (a GaitError) if the file no longer holds ``gait``'s
    steps (re-learned meanwhile) or another run is writing it. ``estimate(current)`` gives
    the online estimate to store (None: the file's stays)."""
    held = OutputLock.acquire(path, f"{path}", GaitError, wait=WRITE_WAIT) if lock else None
    with held or contextlib.nullcontext():
        current = gait
        if path.exists():
            current = load_gait(path, config, online=gait.ignored_online is None)
            if not current.same_motion(gait):
                raise GaitError(
                    f"{path}: holds other steps than the gait that was measured (re-learned "
                    "meanwhile?); its velocity was not stored"
                )
        updated = current.with_(velocity=velocity)
        online = estimate(current) if estimate is not None else None
        if online is not None:
            updated = updated.with_(online=online, ignored_online=None)
        backup = save_with_backup(updated, path, config.files.history_versions)
    return updated, backup


def online_after_runs(
    gait: Gait, runs: Sequence[Measurement], half_life: float
) -> OnlineVelocity | None:
    """``gait``'s online estimate with back-to-back ``runs`` of it folded in (the first run
    started after another gait or standing); None for a gait loaded without its online
    section (``ignored_online``: it is written back as it was)."""
    if gait.ignored_online is not None:
        return None
    at = now()
    samples = back_to_back(runs, at)
    return fold(gait.online, samples, half_life, at)


def check_store_paths(paths: Sequence[Path], copies: Sequence[Path] = ()) -> None:
    """Refuse, before anything moves, gait files whose velocity could not be stored (and
    ``copies`` of shipped gaits that could not be made)."""
    for path in [*paths, *copies]:
        try:
            if path in copies:
                check_writable(path, str(path), GaitError)
            else:
                check_output_path(path, str(path), GaitError, create=False)
        except GaitError as exc:
            raise GaitError(
                f"{exc.template}; nothing was measured (to measure without storing, use {{store}})",
                fields=(*exc.fields, "store"),
            ) from None


@dataclass(frozen=True)
class GaitMeasurement:
    """One gait of :func:`measure_gaits`: its velocity, and where it was (or was not) stored."""

    path: Path
    gait: Gait
    velocity: Velocity
    step_delay: float
    stored: bool = False
    backup: Path | None = None  # the previous version of the file, kept in .history/
    problem: HsagaitError | None = None  # why the velocity could not be stored
    online: OnlineVelocity | None = None  # the online estimate stored with it
    saved: Saved | None = None  # without ``store``: the runs folded into the online estimate


def measure_gaits(
    rig: Rig,
    gaits: Sequence[tuple[Path, Gait]],
    *,
    cycles: int,
    repeats: int,
    step_delay: float | None = None,
    store: bool = True,
    online: bool = True,
    prompt: Prompt | None = None,
    on_start: Callable[[Path, Gait, float], None] | None = None,
    on_measured: Callable[[GaitMeasurement], None] | None = None,
) -> list[GaitMeasurement]:
    """Measure each gait in turn (at ``step_delay``, else its own, else the config's) and,
    with ``store``, write its velocity into its file. With ``online`` (and a gait loaded
    with its online section) the runs are also folded into the file's online estimate:
    with the velocity, or on their own without ``store``. A velocity that cannot be stored
    is kept in the result with its ``problem`` and the next gait is measured all the same."""
    config = rig.config
    out: list[GaitMeasurement] = []
    for path, gait in gaits:
        delay = step_delay if step_delay is not None else (gait.step_delay or config.step_delay)
        if on_start is not None:
            on_start(path, gait, delay)
        velocity, runs = measure_gait(
            rig,
            gait,
            cycles=cycles,
            repeats=repeats,
            step_delay=delay,
            settle_time=config.search.settle_time,
            prompt=prompt,
        )
        result = GaitMeasurement(path, gait, velocity, delay)
        record = online and gait.ignored_online is None
        if store:
            fold_runs = partial(online_after_runs, runs=runs, half_life=config.adapt.half_life)
            try:
                stored, backup = store_velocity(
                    path, gait, velocity, config, fold_runs if record else None
                )
                estimate = stored.online if record else None
                result = GaitMeasurement(path, gait, velocity, delay, True, backup, None, estimate)
            except HsagaitError as exc:
                result = GaitMeasurement(path, gait, velocity, delay, problem=exc)
        elif record:
            at = now()
            samples = back_to_back(runs, at)
            saved = update_online(path, gait, samples, config, at)
            result = GaitMeasurement(path, gait, velocity, delay, online=saved.after, saved=saved)
        out.append(result)
        if on_measured is not None:
            on_measured(result)
    return out
