"""Running a search on a rig: the search log, resume, the method, the final velocity
measurement, then publishing the result (:mod:`hsagait.search.publish`).

The pure algorithm (:mod:`hsagait.search.algorithm`) sees only ``evaluate(pairs) -> result``;
:mod:`hsagait.search.evaluator` provides that callable for a rig and this module observes the
search to log every evaluation. Nothing here prints or prompts: the CLI passes a ``prompt``
callback for the hardware workspace pause.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from hsagait.adapt import Saved
from hsagait.errors import HsagaitError, SearchError
from hsagait.fileio import output_locks
from hsagait.gait import Gait
from hsagait.interfaces import NEUTRAL
from hsagait.rig import Rig
from hsagait.search.algorithm import RoundEvent, SearchEvent, SearchResult
from hsagait.search.evaluator import (
    MAX_CUTS,
    EvalResult,
    ResumeEvaluator,
    RigEvaluator,
    evaluation_record,
    measure_runs,
)
from hsagait.search.log import (
    DoneRecord,
    EvaluationRecord,
    InterruptedRecord,
    LogWriter,
    MeasureRecord,
    ResumedRecord,
    RoundRecord,
    SearchLog,
    now_iso,
)
from hsagait.search.methods import run_method
from hsagait.search.plan import SearchPlan, check_output_folder
from hsagait.search.publish import (
    IN_USE,
    MEASURED_NOW,
    Comparison,
    Found,
    KeptExisting,
    compare_existing,
    publish,
)
from hsagait.workspace import Prompt

__all__ = [  # the evaluator's and the publishing's names, as they were imported from here
    "IN_USE",
    "MAX_CUTS",
    "MEASURED_NOW",
    "Comparison",
    "EvalResult",
    "KeptExisting",
    "ResumeEvaluator",
    "RigEvaluator",
    "SearchObserver",
    "SearchOutcome",
    "compare_existing",
    "lock_outputs",
    "measure_runs",
    "run_presets",
    "run_search",
]
SearchObserver = Callable[[SearchEvent], None]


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


def lock_outputs(plans: Sequence[SearchPlan]) -> contextlib.AbstractContextManager[object]:
    """Hold a lock on each plan's output gait for the ``with`` block, so that two searches
    writing the same gait cannot interleave; another run holding one is refused (before the
    rig is opened) with its pid."""
    return output_locks([Path(p.out) for p in plans], "search", SearchError)


class _Session:
    """One run's search on the rig, logged: the evaluator (answering from the log first when
    resuming), the observer that logs each evaluation and round, and their times."""

    def __init__(
        self,
        rig: Rig,
        plan: SearchPlan,
        writer: LogWriter,
        logged: Sequence[EvaluationRecord],
        *,
        observer: SearchObserver | None,
        on_round: Callable[[RoundEvent], None] | None,
        prompt: Prompt | None,
    ) -> None:
        self.plan, self.writer = plan, writer
        self.observer, self.on_round = observer, on_round
        self.live = RigEvaluator(
            rig,
            plan.reward,
            cycles=plan.cycles,
            step_delay=plan.step_delay,
            settle_time=plan.settle_time,
            prompt=prompt,
            record=writer.write,
        )
        self.logged = list(logged)
        self.evaluate = ResumeEvaluator(self.logged, self.live, restore=rig.replays_on_resume)
        self.first: float | None = None  # wall time of the first and last live evaluation
        self.last: float | None = None
        self.round_rewards: list[tuple[float | None, float]] = []

    @property
    def wall_time(self) -> float:
        return self.last - self.first if self.first is not None and self.last is not None else 0.0

    def search(self) -> Found:
        """Run the plan's method, then re-measure its gait (the robot sent to neutral after)."""
        plan, live = self.plan, self.live
        result = run_method(plan, self.evaluate, observer=self.log_event, on_round=self.log_round)
        velocity, runs = measure_runs(live, result.pairs, plan.measure_cycles, plan.measure_repeats)
        live.rig.robot.apply(NEUTRAL)
        self.writer.write(MeasureRecord(velocity=velocity, time=now_iso()))
        return Found(result, tuple(self.round_rewards), velocity, tuple(runs), self.writer.path)

    def log_event(self, event: SearchEvent) -> None:
        result = event.result
        if isinstance(result, EvalResult):
            if self.first is None:
                self.first = result.wall[0]
            self.last = result.wall[1]
            self.writer.write(evaluation_record(event, result, now_iso()))
        if self.observer is not None:
            self.observer(event)

    def log_round(self, event: RoundEvent) -> None:
        r = event.result
        self.round_rewards.append((r.start_reward, r.reward))
        self.writer.write(
            RoundRecord(
                round=event.round,
                start=r.start,
                start_reward=r.start_reward,
                pairs=r.pairs,
                reward=r.reward,
            )
        )
        if self.on_round is not None:
            self.on_round(event)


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
    """Run (or resume) a search on ``rig``, log everything, publish the gait
    (:func:`~hsagait.search.publish.publish`: the gait file, or the better one there kept).

    ``on_log`` hears the log this run writes to as soon as it is open (a default name may
    have got a suffix). On any exit other than success the robot is sent to neutral and an
    ``interrupted`` record closes the log; the exception propagates for the caller to report.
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
    session = _Session(
        rig,
        plan,
        writer,
        resume.evaluations if resume is not None else [],
        observer=observer,
        on_round=on_round,
        prompt=prompt,
    )
    live = session.live
    try:
        found = session.search()
        published = publish(plan, found, live, name=name)
        writer.write(
            DoneRecord(
                out=str(plan.out),
                backup=None if published.backup is None else str(published.backup),
                pairs=found.result.pairs,
                reward=found.result.reward,
                time=now_iso(),
                candidate=None if published.kept is None else str(published.kept.candidate),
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
                    after=len(session.logged) + live.evaluations, reason=reason, time=now_iso()
                )
            )
        raise
    finally:
        writer.close()
    return SearchOutcome(
        result=found.result,
        gait=published.gait,
        out=plan.out,
        backup=published.backup,
        log=writer.path,
        wall_time=session.wall_time,
        motion_time=live.motion_time,
        live_evaluations=live.evaluations,
        from_log=len(session.logged),
        replay_mismatches=session.evaluate.mismatches,
        pauses=live.pauses,
        round_rewards=list(found.round_rewards),
        kept=published.kept,
        compared=published.compared,
        kept_online=published.kept_online,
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
