"""Running a search on a rig: evaluation with one measurement per boundary, workspace pauses,
the search log, resume, the final velocity measurement and the gait file.

The pure algorithm (:mod:`hsagait.search.algorithm`) sees only ``evaluate(pairs) -> result``;
this module provides that callable for a rig and observes the search to log every
evaluation. Nothing here prints or prompts: the CLI passes a ``prompt`` callback for the
hardware workspace pause.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from hsagait.adapt import Saved, back_to_back, estimate_from, in_use, now, update_online
from hsagait.config import RobotConfig
from hsagait.errors import HsagaitError, SearchError, TagNotVisible
from hsagait.evaluate import Measurement, evaluate, velocity_from
from hsagait.fileio import history_path, output_locks, prune_history
from hsagait.gait import (
    Gait,
    Pair,
    Velocity,
    gait_from_pairs,
    save_gait,
    save_with_backup,
)
from hsagait.interfaces import NEUTRAL, Pose
from hsagait.reward import Reward
from hsagait.rig import Rig
from hsagait.search.algorithm import RoundEvent, SearchEvent, SearchResult
from hsagait.search.hints import gait_with_reward
from hsagait.search.log import (
    DoneRecord,
    EvaluationRecord,
    InterruptedRecord,
    LogWriter,
    MeasureRecord,
    ResumedRecord,
    RoundRecord,
    SearchLog,
    WorkspaceRecord,
    now_iso,
    pose_to_json,
)
from hsagait.search.methods import run_method
from hsagait.search.plan import SearchPlan, check_output_folder
from hsagait.workspace import Prompt, WorkspaceGuard, WorkspacePause

Pairs = dict[str, Pair]
MAX_CUTS = 5  # an evaluation cut this many times in a row stops the search
TAG_LOST = "robot tag lost during an evaluation (evaluation repeated)"
ENDED_NEAR_WALL = "evaluation ended near the cage wall (evaluation repeated)"


@dataclass(frozen=True)
class EvalResult:
    """One scored evaluation on the rig."""

    reward: float
    measurement: Measurement
    velocity_bl: tuple[float, float, float]  # BL, BL, rad per cycle
    wall: tuple[float, float]  # monotonic wall time at start and end


Recorder = Callable[[WorkspaceRecord], None]


class RigEvaluator:
    """``evaluate(pairs)`` on a rig: the end pose of one evaluation starts the next.

    Before each evaluation the :class:`~hsagait.workspace.WorkspaceGuard` makes sure the
    robot is clear of the walls and its tag seen (pausing otherwise: the simulator's
    ``rig.recenter()`` moves it back, on hardware ``prompt`` asks the user). An evaluation
    that ends within the margin, or whose end pose cannot be measured, is cut: logged as a
    workspace record, not scored, and repeated.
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
        self.record = record
        self.recording = True
        self.guard = WorkspaceGuard(
            rig, settle_time=settle_time, prompt=prompt, on_pause=self._paused
        )
        self.last: Pose | None = None
        self.motion_time = 0.0  # pure motion of scored evaluations (s)
        self.evaluations = 0

    @property
    def pauses(self) -> int:
        return self.guard.pauses

    def _paused(self, pause: WorkspacePause, action: str) -> None:
        self.last = None
        if self.record is None or not self.recording:
            return
        cut = pause.cut
        self.record(
            WorkspaceRecord(
                action=action,
                reason=pause.reason,
                pose=None if pause.pose is None else pose_to_json(pause.pose),
                distance=pause.distance,
                margin=pause.margin,
                time=now_iso(),
                cut=None
                if cut is None
                else {
                    "start": pose_to_json(cut.start),
                    "end": pose_to_json(cut.end),
                    "velocity": list(cut.per_cycle),
                },
            )
        )

    def run(self, pairs: Mapping[str, Pair], cycles: int) -> Measurement:
        """Play ``pairs`` for ``cycles`` cycles from the current pose, repeating cut runs."""
        gait = gait_from_pairs(self.config, pairs)
        guard = self.guard
        lost: TagNotVisible | None = None
        for _ in range(MAX_CUTS):
            start = guard.ready(self.last)
            self.last = start
            try:
                m = evaluate(
                    self.rig,
                    gait,
                    cycles,
                    self.step_delay,
                    start=start,
                    settle_time=self.settle_time,
                )
            except TagNotVisible as exc:
                self.last, lost = None, exc
                guard.recover(TAG_LOST, None)
                continue
            self.last, lost = m.end, None
            if guard.near_wall(m.end):
                guard.recover(ENDED_NEAR_WALL, m.end, m)
                continue
            return m
        if lost is not None:
            raise SearchError(
                f"one evaluation was cut {MAX_CUTS} times in a row because its end pose could "
                f"not be read ({lost}); check that the camera sees the robot tag and that "
                "this gait keeps the robot on its feet"
            )
        raise SearchError(
            f"one evaluation was cut by the workspace {MAX_CUTS} times in a row; "
            "the gait walks too far per evaluation: use fewer {cycles} or a larger cage",
            fields=("cycles",),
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

    With ``restore`` (a rig that ``replays_on_resume``, the simulator), each logged evaluation
    is also played again, unlogged, on the freshly built rig so that the robot's state (pose,
    wear, noise) is exactly the state it had when the evaluation was first logged; the
    re-played rewards are compared with the logged ones.
    """

    def __init__(
        self, logged: Sequence[EvaluationRecord], live: RigEvaluator, *, restore: bool
    ) -> None:
        self.logged = list(logged)
        self.live = live
        self.restore = restore
        self.calls = 0
        self.restored = 0
        self.mismatches = 0

    def __call__(self, pairs: Mapping[str, Pair]) -> EvalResult | EvaluationRecord:
        i = self.calls
        self.calls += 1
        if i >= len(self.logged):
            self.live.recording = True
            return self.live(pairs)
        ev = self.logged[i]
        if ev.pairs != dict(pairs):
            raise SearchError(
                f"log evaluation {i} tried {_pairs_text(ev.pairs)} but the search asks for "
                f"{_pairs_text(pairs)}: the log does not belong to this search"
            )
        if self.restore:
            self.live.recording = False
            live = self.live
            kept = (live.motion_time, live.evaluations, live.guard.pauses)
            again = live(pairs)
            live.motion_time, live.evaluations, live.guard.pauses = kept
            self.restored += 1
            if again.reward != ev.reward:
                self.mismatches += 1
        return ev


def _pairs_text(pairs: Mapping[str, Pair]) -> str:
    return str({leg: [a, b] for leg, (a, b) in pairs.items()})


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
    live_evaluations: int  # evaluations run on the robot in this session
    from_log: int  # evaluations answered from the log (a resumed search)
    replay_mismatches: int  # of those re-played to restore the simulator, how many differed
    pauses: int
    round_rewards: list[tuple[float | None, float]] = field(default_factory=list)
    kept: KeptExisting | None = None  # the gait at ``out`` re-measured better and stayed
    compared: Comparison | None = None  # the gait at ``out`` scored beside the new one
    kept_online: Saved | None = None  # the kept gait's runs folded into its online estimate

    @property
    def active(self) -> Gait:
        """The gait now at ``out``: the new one, or the better one that was already there."""
        return self.gait if self.kept is None else self.kept.compared.existing


@dataclass(frozen=True)
class Comparison:
    """The gait already at the output path (same reward) scored beside the new one:
    ``basis`` says how (``MEASURED_NOW``: played right after the new gait's final
    measurement, the same runs, the robot sent to neutral after; else the velocity commands
    use for it)."""

    existing: Gait
    existing_reward: float
    new_reward: float
    basis: str
    velocity: Velocity | None = None  # the existing gait's, when measured now
    runs: tuple[Measurement, ...] = ()  # and the runs of that measurement

    @property
    def existing_better(self) -> bool:
        return self.existing_reward > self.new_reward


MEASURED_NOW = "measured now, beside the new one"
IN_USE = "its stored velocity"


@dataclass(frozen=True)
class KeptExisting:
    """The gait already at the output path scores better than the new gait (``compared``),
    so it stays active; the new gait was written to ``candidate`` in ``.history/``."""

    compared: Comparison
    candidate: Path


def _existing_gait(plan: SearchPlan, config: RobotConfig) -> Gait | None:
    """The gait at ``plan.out`` if it was searched for the same reward (else None: no file,
    unreadable, or another reward)."""
    found = gait_with_reward(plan.out, config)
    return found[0] if found is not None and found[1].same_as(plan.reward) else None


def compare_existing(plan: SearchPlan, gait: Gait, evaluator: RigEvaluator) -> Comparison | None:
    """The gait already at ``plan.out`` (same reward) scored beside the new ``gait``.

    A searched gait at the plan's step delay is measured now, as the new one just was (the
    same cycles and runs), so that both are judged on the robot as it is, at the same place
    and wear: a stored velocity, or an online estimate, was measured elsewhere and earlier,
    and a noisy new measurement would replace a better gait as often as not. Any other gait
    is judged by the velocity commands use for it (its online estimate once it has enough
    cycles, else its stored velocity); with neither, or when the file holds the very gait the
    search found, there is nothing to compare (None)."""
    old = _existing_gait(plan, evaluator.config)
    if old is None or gait.velocity is None or old.same_motion(gait):
        return None  # nothing to compare (the same gait: the new measurement stands)
    bl = evaluator.config.body_length
    new_reward = plan.reward.of_velocity(gait.velocity.mean, bl)
    if old.legs is not None and old.step_delay in (None, plan.step_delay):
        velocity, runs = measure_runs(
            evaluator, old.legs, plan.measure_cycles, plan.measure_repeats
        )
        evaluator.rig.robot.apply(NEUTRAL)
        return Comparison(
            old,
            plan.reward.of_velocity(velocity.mean, bl),
            new_reward,
            MEASURED_NOW,
            velocity,
            tuple(runs),
        )
    walks = in_use(old, evaluator.config.adapt)
    if walks is None:
        return None
    basis = "its online estimate" if walks.online else IN_USE
    return Comparison(old, plan.reward.of_velocity(walks.mean, bl), new_reward, basis)


def lock_outputs(plans: Sequence[SearchPlan]) -> contextlib.AbstractContextManager[object]:
    """Hold a lock on each plan's output gait for the ``with`` block, so that two searches
    writing the same gait cannot interleave; another run holding one is refused (before the
    rig is opened) with its pid."""
    return output_locks([Path(p.out) for p in plans], "search", SearchError)


def measure_velocity(
    evaluator: RigEvaluator, pairs: Mapping[str, Pair], cycles: int, repeats: int
) -> Velocity:
    """Mean and spread of the per-cycle velocity over ``repeats`` runs of ``cycles`` cycles."""
    return measure_runs(evaluator, pairs, cycles, repeats)[0]


def measure_runs(
    evaluator: RigEvaluator, pairs: Mapping[str, Pair], cycles: int, repeats: int
) -> tuple[Velocity, list[Measurement]]:
    """:func:`measure_velocity` and its runs (they also start the gait's online estimate)."""
    runs = [evaluator.run(pairs, cycles) for _ in range(repeats)]
    return velocity_from(runs, evaluator.step_delay), runs


SearchObserver = Callable[[SearchEvent], None]


def run_search(
    rig: Rig,
    plan: SearchPlan,
    *,
    resume: SearchLog | None = None,
    observer: SearchObserver | None = None,
    on_round: Callable[[RoundEvent], None] | None = None,
    prompt: Prompt | None = None,
    name: str | None = None,
    on_log: Callable[[Path], None] | None = None,
) -> SearchOutcome:
    """Run (or resume) a search on ``rig``, log everything, write the gait file.

    ``on_log`` hears the log this run writes to as soon as it is open (a default name may
    have got a suffix). The gait file is replaced unless it holds a gait searched for the
    same reward that scores better than the new one, measured beside it
    (:func:`compare_existing`), and the plan does not ``replace``: then it stays, and the
    new gait goes to ``.history/`` (see :class:`KeptExisting`). On any exit other than
    success the robot is sent to neutral and an ``interrupted`` record closes the log; the
    exception propagates for the caller to report.
    """
    check_output_folder(plan.out)
    if resume is None:
        writer = LogWriter.create(
            plan.log, plan.header(rig.identity, rig.config), unique=plan.log_unique
        )
    else:
        if resume.finished:
            raise SearchError(f"{resume.path}: this search already finished; nothing to resume")
        writer = LogWriter.append_to(resume)
        writer.write(ResumedRecord(after=len(resume.evaluations), time=now_iso()))
    if on_log is not None:
        on_log(writer.path)
    log_path = writer.path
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
    evaluate_fn = ResumeEvaluator(logged, live, restore=rig.replays_on_resume)
    t_first: list[float] = []
    t_last: list[float] = []
    round_rewards: list[tuple[float | None, float]] = []

    def log_event(event: SearchEvent) -> None:
        result = event.result
        if isinstance(result, EvalResult):
            m = result.measurement
            if not t_first:
                t_first.append(result.wall[0])
            t_last[:] = [result.wall[1]]
            writer.write(
                EvaluationRecord(
                    n=event.number,
                    round=event.round,
                    index=event.index,
                    leg=event.leg,
                    candidate=event.candidate,
                    pairs=event.pairs,
                    start=pose_to_json(m.start),
                    end=pose_to_json(m.end),
                    velocity=list(m.per_cycle),
                    velocity_bl=list(result.velocity_bl),
                    reward=result.reward,
                    best_reward=event.best_reward,
                    best_pairs=event.best_pairs,
                    improved=event.improved,
                    wall=round(result.wall[1] - result.wall[0], 6),
                    time=now_iso(),
                    phase=event.phase,
                )
            )
        if observer is not None:
            observer(event)

    def log_round(event: RoundEvent) -> None:
        r = event.result
        round_rewards.append((r.start_reward, r.reward))
        writer.write(
            RoundRecord(
                round=event.round,
                start=r.start,
                start_reward=r.start_reward,
                pairs=r.pairs,
                reward=r.reward,
            )
        )
        if on_round is not None:
            on_round(event)

    try:
        result = run_method(plan, evaluate_fn, observer=log_event, on_round=log_round)
        wall = (t_last[0] - t_first[0]) if t_first else 0.0
        velocity, runs = measure_runs(live, result.pairs, plan.measure_cycles, plan.measure_repeats)
        rig.robot.apply(NEUTRAL)
        writer.write(MeasureRecord(velocity=velocity, time=now_iso()))
        gait = gait_from_pairs(
            rig.config,
            result.pairs,
            name=name or plan.out.stem,
            step_delay=plan.step_delay,
            reward=plan.reward.to_dict(),
            velocity=velocity,
            online=estimate_from(runs, rig.config.adapt.half_life),
            provenance={
                "robot": rig.identity.robot,
                "seed": rig.identity.seed,
                "date": now_iso(),
                "command": plan.command,
                "source_gait": plan.source_gait,
                "evaluations": result.evaluations,
                "rounds": plan.rounds,
                "method": plan.method,
                "cycles_per_evaluation": plan.cycles,
                "search_reward": result.reward,
                "round_rewards": [
                    {"before": before, "after": after} for before, after in round_rewards
                ],
                "log": str(log_path),
            },
        )
        keep = rig.config.files.history_versions
        compared = None if plan.replace else compare_existing(plan, gait, live)
        kept = None
        kept_online = None
        if compared is not None and compared.existing_better:
            kept = KeptExisting(compared, history_path(plan.out, "new"))
            if compared.runs:  # runs of the old gait: they go into its online estimate
                at = now()
                samples = back_to_back(compared.runs, at)
                kept_online = update_online(
                    plan.out, compared.existing, samples, rig.config, at, lock=False
                )
        backup = None
        if kept is None:
            backup = save_with_backup(gait, plan.out, keep)
        else:
            try:
                kept.candidate.parent.mkdir(exist_ok=True)
            except OSError as exc:
                raise SearchError(
                    f"{kept.candidate.parent}: cannot create ({exc.strerror or exc})"
                ) from None
            save_gait(gait, kept.candidate)
            prune_history(plan.out, keep)
        writer.write(
            DoneRecord(
                out=str(plan.out),
                backup=None if backup is None else str(backup),
                pairs=result.pairs,
                reward=result.reward,
                time=now_iso(),
                candidate=None if kept is None else str(kept.candidate),
            )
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
                InterruptedRecord(
                    after=len(logged) + live.evaluations, reason=reason, time=now_iso()
                )
            )
        raise
    finally:
        writer.close()
    return SearchOutcome(
        result=result,
        gait=gait,
        out=plan.out,
        backup=backup,
        log=log_path,
        wall_time=wall,
        motion_time=live.motion_time,
        live_evaluations=live.evaluations,
        from_log=len(logged),
        replay_mismatches=evaluate_fn.mismatches,
        pauses=live.pauses,
        round_rewards=round_rewards,
        kept=kept,
        compared=compared,
        kept_online=kept_online,
    )


def run_presets(
    plans: Sequence[SearchPlan],
    run_one: Callable[[SearchPlan], SearchOutcome],
    *,
    on_stop: Callable[[Sequence[SearchPlan]], None] | None = None,
) -> list[tuple[SearchPlan, SearchOutcome]]:
    """Search each plan in turn (the six-preset library); ``run_one`` runs one on a fresh rig, so
    every preset starts from the same robot state. If one stops, ``on_stop`` hears which
    plans were not searched before the error propagates."""
    done: list[tuple[SearchPlan, SearchOutcome]] = []
    for k, plan in enumerate(plans):
        try:
            done.append((plan, run_one(plan)))
        except BaseException:
            if on_stop is not None:
                on_stop(plans[k + 1 :])
            raise
    return done


def _safe_neutral(rig: Rig) -> None:
    """Best effort: servos to neutral even while handling another failure."""
    with contextlib.suppress(Exception):  # the original error is what the user must see
        rig.robot.apply(NEUTRAL)
