"""Running Algorithm 1 on a rig: evaluation with one measurement per boundary, the workspace
guard, the search log, resume, the final velocity measurement and the gait file.

The pure search (:mod:`hsagait.search`) sees only ``evaluate(pairs) -> result``; this module
provides that callable for a rig and observes the search to log every evaluation. Nothing
here prints or prompts: the CLI passes a ``prompt`` callback for the hardware workspace pause.
"""

from __future__ import annotations

import contextlib
import math
import os
import tempfile
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from hsagait.errors import HsagaitError, SearchError, TagNotVisible
from hsagait.evaluate import Measurement, evaluate, measure_pose
from hsagait.gait import Gait, Pair, Velocity, gait_from_pairs, save_with_backup
from hsagait.reward import Reward
from hsagait.rig import NEUTRAL, Pose, Rig
from hsagait.search import RoundEvent, SearchEvent, SearchResult, evaluations_per_round, search
from hsagait.searchlog import (
    LoggedEvaluation,
    LogHeader,
    LogWriter,
    SearchLog,
    pairs_to_json,
    robot_identity,
)

Pairs = dict[str, Pair]
MAX_CUTS = 5  # an evaluation cut this many times in a row stops the search


def _pose_json(pose: Pose) -> list[float]:
    return [pose.x, pose.y, pose.theta, pose.t]


def _now_iso() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="milliseconds")


@dataclass(frozen=True)
class EvalResult:
    """One scored evaluation on the rig."""

    reward: float
    measurement: Measurement
    velocity_bl: tuple[float, float, float]  # BL, BL, rad per cycle
    wall: tuple[float, float]  # monotonic wall time at start and end
    replayed: bool = False


@dataclass(frozen=True)
class WorkspacePause:
    """Why the search paused: the robot near a wall, or its tag not visible."""

    reason: str
    pose: Pose | None
    distance: float | None
    margin: float


Prompt = Callable[[WorkspacePause], None]
Recorder = Callable[[Mapping[str, Any]], None]


class RigEvaluator:
    """``evaluate(pairs)`` on a rig: the end pose of one evaluation starts the next.

    Before each evaluation, and after it, the robot's distance to the cage wall is checked.
    Within ``workspace.margin`` the search pauses: the simulator's ``rig.recenter()`` moves
    the robot back, on hardware ``prompt`` asks the user and returns when they are done (the
    tags are then waited for). An evaluation that ends within the margin, or whose end pose
    cannot be measured, is cut: logged as a workspace record, not scored, and repeated.
    """

    def __init__(
        self,
        rig: Rig,
        reward: Reward,
        *,
        cycles: int,
        step_delay: float,
        settle_time: float = 0.0,
        prompt: Prompt | None = None,
        record: Recorder | None = None,
    ) -> None:
        self.rig = rig
        self.config = rig.config
        self.reward = reward
        self.cycles = cycles
        self.step_delay = step_delay
        self.settle_time = settle_time
        self.prompt = prompt
        self.record = record
        self.recording = True
        self.last: Pose | None = None
        self.motion_time = 0.0  # pure motion of scored evaluations (s)
        self.evaluations = 0
        self.pauses = 0

    def _log(self, data: Mapping[str, Any]) -> None:
        if self.record is not None and self.recording:
            self.record(data)

    def distance(self, pose: Pose) -> float:
        return self.config.workspace.distance_to_wall(pose.x, pose.y)

    def near_wall(self, pose: Pose) -> bool:
        return self.distance(pose) < self.config.workspace.margin

    def recover(self, reason: str, pose: Pose | None, cut: Measurement | None = None) -> None:
        """Pause the search and bring the robot back (simulator) or ask for it (hardware)."""
        pause = WorkspacePause(
            reason=reason,
            pose=pose,
            distance=None if pose is None else self.distance(pose),
            margin=self.config.workspace.margin,
        )
        self.rig.robot.apply(NEUTRAL)
        if self.rig.recenter is not None:
            self.rig.recenter()
            action = "recenter"
        elif self.prompt is not None:
            self.prompt(pause)
            action = "user"
        else:
            where = "" if pose is None else f" at ({pose.x:+.3f}, {pose.y:+.3f}) m"
            raise SearchError(
                f"search paused: {reason}{where} and nobody can move the robot back "
                "(no recenter on this rig, no prompt); resume from the log once it is back"
            )
        self.pauses += 1
        self.last = None
        entry: dict[str, Any] = {
            "type": "workspace",
            "action": action,
            "reason": reason,
            "pose": None if pose is None else _pose_json(pose),
            "distance": pause.distance,
            "margin": pause.margin,
            "time": _now_iso(),
        }
        if cut is not None:
            entry["cut"] = {
                "start": _pose_json(cut.start),
                "end": _pose_json(cut.end),
                "velocity": list(cut.per_cycle),
            }
        self._log(entry)

    def _wait_for_pose(self) -> Pose:
        """A pose, waiting up to ``tags.lost_tag_timeout`` for the tag to be seen."""
        clock = self.rig.clock
        deadline = clock.now() + self.config.tags.lost_tag_timeout
        while True:
            try:
                return measure_pose(self.rig, self.settle_time)
            except TagNotVisible:
                if clock.now() >= deadline:
                    raise
                clock.sleep_until(clock.now() + 0.2)

    def start_pose(self) -> Pose:
        """The pose the next evaluation starts from (measured only when none is known)."""
        for _ in range(MAX_CUTS + 1):
            if self.last is None:
                try:
                    self.last = self._wait_for_pose()
                except TagNotVisible:
                    self.recover("robot tag not visible", None)
                    continue
            if not self.near_wall(self.last):
                return self.last
            self.recover("robot near the cage wall", self.last)
        raise SearchError(
            f"robot still not usable after {MAX_CUTS} workspace pauses; check the cage and camera"
        )

    def run(self, pairs: Mapping[str, Pair], cycles: int) -> Measurement:
        """Play ``pairs`` for ``cycles`` cycles from the current pose, repeating cut runs."""
        gait = gait_from_pairs(self.config, pairs)
        for _ in range(MAX_CUTS):
            start = self.start_pose()
            try:
                m = evaluate(
                    self.rig,
                    gait,
                    cycles,
                    self.step_delay,
                    start=start,
                    settle_time=self.settle_time,
                )
            except TagNotVisible:
                self.last = None
                self.recover("robot tag lost during an evaluation (evaluation repeated)", None)
                continue
            self.last = m.end
            if self.near_wall(m.end):
                self.recover("evaluation ended near the cage wall (evaluation repeated)", m.end, m)
                continue
            return m
        raise SearchError(
            f"one evaluation was cut by the workspace {MAX_CUTS} times in a row; "
            "the gait walks too far per evaluation: use fewer --cycles or a larger cage"
        )

    def __call__(self, pairs: Mapping[str, Pair]) -> EvalResult:
        w0 = time.monotonic()
        m = self.run(pairs, self.cycles)
        velocity = m.in_body_lengths(self.config.body_length)
        self.motion_time += self.cycles * m.steps_per_cycle * self.step_delay
        self.evaluations += 1
        return EvalResult(
            reward=self.reward.value(*velocity),
            measurement=m,
            velocity_bl=velocity,
            wall=(w0, time.monotonic()),
        )


class ResumeEvaluator:
    """Answers the first evaluations from a log, then hands over to the rig.

    With ``replay`` (the simulator), each logged evaluation is also played again, unlogged,
    on a freshly built rig so the simulated robot's state (pose, wear, noise) is exactly the
    state it had when the evaluation was first logged; the replayed rewards are compared.
    """

    def __init__(
        self, logged: Sequence[LoggedEvaluation], live: RigEvaluator, *, replay: bool
    ) -> None:
        self.logged = list(logged)
        self.live = live
        self.replay = replay
        self.calls = 0
        self.replayed = 0
        self.mismatches = 0

    def __call__(self, pairs: Mapping[str, Pair]) -> EvalResult | LoggedEvaluation:
        i = self.calls
        self.calls += 1
        if i >= len(self.logged):
            self.live.recording = True
            return self.live(pairs)
        ev = self.logged[i]
        if ev.pairs != dict(pairs):
            raise SearchError(
                f"log evaluation {i} tried {pairs_to_json(ev.pairs)} but Algorithm 1 asks for "
                f"{pairs_to_json(pairs)}: the log does not belong to this search"
            )
        if self.replay:
            self.live.recording = False
            live = self.live
            kept = (live.motion_time, live.evaluations, live.pauses)
            again = live(pairs)
            live.motion_time, live.evaluations, live.pauses = kept
            self.replayed += 1
            if again.reward != ev.reward:
                self.mismatches += 1
        return ev


@dataclass(frozen=True)
class SearchPlan:
    """What to search: the reward and the run parameters (all stored in the log header)."""

    reward: Reward
    cycles: int
    step_delay: float
    settle_time: float
    start: Pairs
    rounds: int
    legs: tuple[str, ...]
    primitives: tuple[str, ...]
    out: Path
    log: Path
    command: str = "search"
    source_gait: str | None = None
    measure_cycles: int = 5
    measure_repeats: int = 3

    def header(self, rig: Rig) -> LogHeader:
        ident = robot_identity(rig.config)
        return LogHeader(
            reward=self.reward,
            robot=ident["robot"],
            seed=ident["seed"],
            config_fingerprint=ident["config_fingerprint"],
            cycles=self.cycles,
            step_delay=self.step_delay,
            settle_time=self.settle_time,
            start=dict(self.start),
            rounds=self.rounds,
            legs=self.legs,
            primitives=self.primitives,
            out=str(Path(self.out).absolute()),
            command=self.command,
            source_gait=(
                None if self.source_gait is None else str(Path(self.source_gait).absolute())
            ),
            created=_now_iso(),
            extra={
                "measure_cycles": self.measure_cycles,
                "measure_repeats": self.measure_repeats,
                "started_in": str(Path.cwd()),
            },
        )

    @classmethod
    def from_log(cls, log: SearchLog, out: Path | None = None) -> SearchPlan:
        h = log.header
        return cls(
            reward=h.reward,
            cycles=h.cycles,
            step_delay=h.step_delay,
            settle_time=h.settle_time,
            start=dict(h.start),
            rounds=h.rounds,
            legs=h.legs,
            primitives=h.primitives,
            out=Path(out) if out is not None else h.path(h.out),
            log=log.path,
            command=h.command,
            source_gait=None if h.source_gait is None else str(h.path(h.source_gait)),
            measure_cycles=int(h.extra.get("measure_cycles", 5)),
            measure_repeats=int(h.extra.get("measure_repeats", 3)),
        )

    @property
    def total(self) -> int:
        return self.rounds * evaluations_per_round(self.primitives, self.legs)


@dataclass
class SearchOutcome:
    """What a finished search produced."""

    result: SearchResult
    gait: Gait
    out: Path
    backup: Path | None
    log: Path
    wall_time: float  # s from the first to the last evaluation of this session
    motion_time: float  # s of pure motion of the evaluations run in this session
    live_evaluations: int
    replayed: int
    replay_mismatches: int
    pauses: int
    round_rewards: list[tuple[float | None, float]] = field(default_factory=list)


def check_output_folder(out: Path, where: str | None = None) -> None:
    """Refuse an output path whose folder is missing or not writable (before the robot moves).

    ``where`` names the path in messages (default ``--out PATH``; a resumed search passes
    where the path came from, e.g. the log).
    """
    out = Path(out)
    folder = out.parent if str(out.parent) else Path(".")
    label = where or f"--out {out}"
    if out.exists() and out.is_dir():
        raise SearchError(f"{label}: is a folder; give a file name such as {out}/forward.yaml")
    if not folder.is_dir():
        hint = "create it first" if where is None else "create it, or give --out FILE"
        raise SearchError(f"{label}: folder {folder} does not exist; {hint}")
    try:
        fd, probe = tempfile.mkstemp(prefix=".hsagait-probe-", dir=folder)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise SearchError(
            f"{label}: folder {folder} is not writable ({exc.strerror or exc}); "
            "choose another --out"
        ) from None


def check_log_path(log: Path) -> None:
    """Refuse a new log that exists already or whose folder cannot be made or written."""
    log = Path(log)
    if log.exists():
        raise SearchError(
            f"--log {log}: already exists; resume it with --resume or pick a new name"
        )
    try:
        log.parent.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".hsagait-probe-", dir=log.parent)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise SearchError(
            f"--log {log}: folder {log.parent} is not writable ({exc.strerror or exc})"
        ) from None


def measure_velocity(
    evaluator: RigEvaluator, pairs: Mapping[str, Pair], cycles: int, repeats: int
) -> Velocity:
    """Mean and spread of the per-cycle velocity over ``repeats`` runs of ``cycles`` cycles."""
    runs = [evaluator.run(pairs, cycles).per_cycle for _ in range(repeats)]
    mean = tuple(sum(r[k] for r in runs) / repeats for k in range(3))
    if repeats > 1:
        std = tuple(
            math.sqrt(sum((r[k] - mean[k]) ** 2 for r in runs) / (repeats - 1)) for k in range(3)
        )
    else:
        std = (0.0, 0.0, 0.0)
    return Velocity(
        mean=(mean[0], mean[1], mean[2]),
        std=(std[0], std[1], std[2]),
        cycles=cycles,
        repeats=repeats,
        step_delay=evaluator.step_delay,
    )


SearchObserver = Callable[[SearchEvent], None]


def run_search(
    rig: Rig,
    plan: SearchPlan,
    *,
    resume: SearchLog | None = None,
    replay: bool = False,
    observer: SearchObserver | None = None,
    on_round: Callable[[RoundEvent], None] | None = None,
    prompt: Prompt | None = None,
    name: str | None = None,
) -> SearchOutcome:
    """Run (or resume) a search on ``rig``, log everything, write the gait file.

    On any exit other than success the robot is sent to neutral and an ``interrupted``
    record closes the log; the exception propagates for the caller to report.
    """
    check_output_folder(plan.out)
    if resume is None:
        writer = LogWriter.create(plan.log, plan.header(rig))
    else:
        if resume.finished:
            raise SearchError(f"{resume.path}: this search already finished; nothing to resume")
        writer = LogWriter.append_to(resume)
        writer.write({"type": "resumed", "time": _now_iso(), "after": len(resume.evaluations)})
    live = RigEvaluator(
        rig,
        plan.reward,
        cycles=plan.cycles,
        step_delay=plan.step_delay,
        settle_time=plan.settle_time,
        prompt=prompt,
        record=writer.write,
    )
    logged = resume.evaluations if resume is not None else []
    evaluate_fn = ResumeEvaluator(logged, live, replay=replay)
    t_first: list[float] = []
    t_last: list[float] = []
    round_rewards: list[tuple[float | None, float]] = []

    def log_event(event: SearchEvent) -> None:
        result = event.result
        if isinstance(result, EvalResult) and not result.replayed:
            m = result.measurement
            if not t_first:
                t_first.append(result.wall[0])
            t_last[:] = [result.wall[1]]
            writer.write(
                {
                    "type": "evaluation",
                    "n": event.number,
                    "round": event.round,
                    "index": event.index,
                    "leg": event.leg,
                    "candidate": list(event.candidate),
                    "gait": pairs_to_json(event.pairs),
                    "start": _pose_json(m.start),
                    "end": _pose_json(m.end),
                    "velocity": list(m.per_cycle),
                    "velocity_bl": list(result.velocity_bl),
                    "reward": result.reward,
                    "best_reward": event.best_reward,
                    "best_gait": pairs_to_json(event.best_pairs),
                    "improved": event.improved,
                    "wall": round(result.wall[1] - result.wall[0], 6),
                    "time": _now_iso(),
                }
            )
        if observer is not None:
            observer(event)

    def log_round(event: RoundEvent) -> None:
        r = event.result
        round_rewards.append((r.start_reward, r.reward))
        writer.write(
            {
                "type": "round",
                "round": event.round,
                "start": pairs_to_json(r.start),
                "start_reward": r.start_reward,
                "gait": pairs_to_json(r.pairs),
                "reward": r.reward,
            }
        )
        if on_round is not None:
            on_round(event)

    try:
        result = search(
            evaluate_fn,
            plan.primitives,
            plan.start,
            plan.legs,
            rounds=plan.rounds,
            observer=log_event,
            on_round=log_round,
        )
        wall = (t_last[0] - t_first[0]) if t_first else 0.0
        velocity = measure_velocity(live, result.pairs, plan.measure_cycles, plan.measure_repeats)
        rig.robot.apply(NEUTRAL)
        writer.write({"type": "measure", "velocity": velocity.to_dict(), "time": _now_iso()})
        ident = robot_identity(rig.config)
        gait = gait_from_pairs(
            rig.config,
            result.pairs,
            name=name or plan.out.stem,
            step_delay=plan.step_delay,
            reward=plan.reward.to_dict(),
            velocity=velocity,
            provenance={
                "robot": ident["robot"],
                "seed": ident["seed"],
                "date": _now_iso(),
                "command": plan.command,
                "source_gait": plan.source_gait,
                "evaluations": result.evaluations,
                "rounds": plan.rounds,
                "cycles_per_evaluation": plan.cycles,
                "search_reward": result.reward,
                "round_rewards": [
                    {"before": before, "after": after} for before, after in round_rewards
                ],
                "log": str(plan.log),
            },
        )
        backup = save_with_backup(gait, plan.out)
        writer.write(
            {
                "type": "done",
                "out": str(plan.out),
                "backup": None if backup is None else str(backup),
                "gait": pairs_to_json(result.pairs),
                "reward": result.reward,
                "time": _now_iso(),
            }
        )
    except BaseException as exc:
        _safe_neutral(rig)
        reason = (
            "interrupted by the user"
            if isinstance(exc, KeyboardInterrupt)
            else f"{type(exc).__name__}: {exc}"
        )
        with contextlib.suppress(HsagaitError):
            writer.write(
                {
                    "type": "interrupted",
                    "after": len(logged) + live.evaluations,
                    "reason": reason,
                    "time": _now_iso(),
                }
            )
        raise
    finally:
        writer.close()
    return SearchOutcome(
        result=result,
        gait=gait,
        out=plan.out,
        backup=backup,
        log=plan.log,
        wall_time=wall,
        motion_time=live.motion_time,
        live_evaluations=live.evaluations,
        replayed=evaluate_fn.replayed,
        replay_mismatches=evaluate_fn.mismatches,
        pauses=live.pauses,
        round_rewards=round_rewards,
    )


def _safe_neutral(rig: Rig) -> None:
    """Best effort: servos to neutral even while handling another failure."""
    with contextlib.suppress(Exception):  # the original error is what the user must see
        rig.robot.apply(NEUTRAL)


def default_log_path(folder: Path, reward: Reward, command: str = "search") -> Path:
    """logs/<command>-<preset>-<UTC timestamp>.jsonl (a new name)."""
    stamp = datetime.now(timezone.utc).strftime("%Y%m%d-%H%M%S")
    path = Path(folder) / f"{command}-{reward.name}-{stamp}.jsonl"
    k = 1
    while path.exists():
        path = Path(folder) / f"{command}-{reward.name}-{stamp}-{k}.jsonl"
        k += 1
    return path
