"""Playing gaits on the rig within the cage: repeated velocity measurement of a gait (mean
and spread per cycle, stored in the gait file) and the long runs of ``hsagait play``.

``repeats`` runs of ``cycles`` cycles each are played back to back (the end pose of one is the
start pose of the next). Before each run the :class:`~hsagait.workspace.WorkspaceGuard` makes
sure the robot is clear of the cage walls and its tag is seen, recovering if not (the
simulator carries the robot back; on hardware ``prompt`` asks the user to); a run whose end
pose is lost, or that comes within the margin of a wall (a pose is read between every two
cycles), is repeated. :func:`play_gait` plays one long run the same way, keeping the cycles
played clear of the walls. The robot is left at neutral on every exit path.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial
from pathlib import Path

from hsagait.adapt import MEASURED_RUN, back_to_back, fold, now
from hsagait.config import RobotConfig
from hsagait.errors import GaitError, HsagaitError, RigError, TagNotVisible, check_whole
from hsagait.evaluate import Measurement, velocity_from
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
from hsagait.workspace import (
    MAX_PAUSES,
    PauseObserver,
    Prompt,
    RunCut,
    WorkspaceError,
    WorkspaceGuard,
)

TAG_LOST_IN_RUN = "robot tag lost during a run (run repeated)"
WALL_IN_RUN = "robot came near the cage wall during a run (run repeated)"
WALL_IN_PLAY = (
    "robot came near the cage wall (the cycles since its last pose clear of it not counted)"
)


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
    on_pause: PauseObserver | None = None,
    cycles_field: str = "cycles",
) -> tuple[Velocity, list[Measurement]]:
    """Play ``repeats`` x ``cycles`` cycles of ``gait``; return its velocity and each run (a
    run cut at a wall, or whose end pose is lost, is repeated after a pause: ``on_pause``
    hears each). ``cycles_field``: the setting the error for runs too long for the cage
    names (``measure_cycles`` for maintain's re-measurement)."""
    check_measure_settings(cycles, repeats, step_delay)
    guard = WorkspaceGuard(rig, settle_time=settle_time, prompt=prompt, on_pause=on_pause)
    runs: list[Measurement] = []
    try:
        start: Pose | None = guard.ready()
        cuts = walls = 0
        while len(runs) < repeats:
            start = guard.ready(start)
            try:
                m = guard.walk(gait, cycles, step_delay, start)
            except TagNotVisible:
                cuts += 1
                if cuts > MAX_PAUSES:
                    raise RigError(
                        f"robot tag lost in {cuts} runs in a row; check the camera and tags"
                    ) from None
                guard.recover(TAG_LOST_IN_RUN, None)
                start = None
                continue
            except RunCut as cut:
                walls += 1
                if walls > MAX_PAUSES:
                    raise WorkspaceError(
                        f"a run of {cycles} cycles came near the cage wall {walls} times in a "
                        f"row (the last after {cut.played} cycles): measure with fewer "
                        f"{{{cycles_field}}}",
                        fields=(cycles_field,),
                    ) from None
                guard.recover(WALL_IN_RUN, cut.pause.pose)
                start = None
                continue
            cuts = walls = 0
            runs.append(m)
            start = m.end
    finally:
        rig.robot.apply(NEUTRAL)
    return velocity_from(runs, step_delay), runs


@dataclass(frozen=True)
class Played:
    """One :func:`play_gait`: the runs played clear of the walls, back to back (``fresh``:
    the first, and the first after each pause, starts from standing), the cycles played in
    all and those not counted (played into the wall's margin), and the cut that ended the
    play where nobody could carry the robot back (``stopped``)."""

    runs: list[Measurement]
    fresh: list[bool]
    cycles: int
    cut: int = 0
    stopped: RunCut | None = None

    @property
    def measured(self) -> int:
        """The cycles measured clear of the walls."""
        return sum(r.cycles for r in self.runs)

    @property
    def per_cycle(self) -> tuple[float, float, float] | None:
        """The body-frame velocity per cycle over the stretches (None: nothing measured)."""
        if len(self.runs) == 1:
            return self.runs[0].per_cycle
        n = self.measured
        if n == 0:
            return None
        x, y, th = (sum(r.per_cycle[a] * r.cycles for r in self.runs) / n for a in range(3))
        return (x, y, th)


def play_gait(
    rig: Rig,
    gait: Gait,
    cycles: int,
    step_delay: float,
    *,
    settle_time: float = 0.0,
    on_pause: PauseObserver | None = None,
) -> Played:
    """Play ``cycles`` cycles of ``gait`` within the cage, in back-to-back runs as long as the
    gait's measured ones (``velocity.cycles``, else ``MEASURED_RUN``: so that each is a
    sample like those the measured velocity comes from; a long run's body-frame displacement
    would turn with the robot). When the robot comes within the margin of a wall (poses are
    read between cycles, :meth:`~hsagait.workspace.WorkspaceGuard.walk`) the run pauses, the
    rig carries it back to the centre (the simulator) and the rest of the cycles are played
    from there; a rig that cannot carry it back stops the run there (``stopped``). The
    cycles since the last pose clear of the wall are not measured (``cut``). The robot is
    left at neutral; a robot that starts near the wall on such a rig is a WorkspaceError."""
    piece = gait.velocity.cycles if gait.velocity is not None else MEASURED_RUN
    guard = WorkspaceGuard(rig, settle_time=settle_time, on_pause=on_pause)
    runs: list[Measurement] = []
    fresh: list[bool] = []
    left, cut = cycles, 0
    stopped: RunCut | None = None
    try:
        start = guard.ready()
        standing = True  # the next run starts from standing (not after a run of the gait)
        while left > 0:
            try:
                run = guard.walk(gait, min(piece, left), step_delay, start)
            except RunCut as wall:
                if wall.kept is not None:
                    runs.append(wall.kept)
                    fresh.append(standing)
                cut += wall.played - (0 if wall.kept is None else wall.kept.cycles)
                left -= wall.played
                if left > 0 and rig.recenter is None:
                    stopped = wall
                    break
                if left > 0:
                    guard.recover(WALL_IN_PLAY, wall.pause.pose, wall.kept)
                    start, standing = guard.ready(), True
                continue
            runs.append(run)
            fresh.append(standing)
            left -= run.cycles
            start, standing = run.end, False
    finally:
        rig.robot.apply(NEUTRAL)
    return Played(runs, fresh, cycles - left, cut, stopped)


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
    on_pause: PauseObserver | None = None,
) -> list[GaitMeasurement]:
    """Measure each gait in turn (at ``step_delay``, else its own, else the config's) and,
    with ``store``, write its velocity into its file, with ``online`` (and a gait loaded with
    its online section) the runs folded into the file's online estimate too; without
    ``store`` nothing is written. A velocity that cannot be stored is kept in the result with
    its ``problem`` and the next gait is measured all the same; ``on_pause`` hears every
    workspace pause."""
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
            on_pause=on_pause,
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
        out.append(result)
        if on_measured is not None:
            on_measured(result)
    return out
