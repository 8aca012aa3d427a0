"""Evaluating gaits on a rig for a search: one measurement per boundary, the workspace pauses,
the evaluations a resumed search answers from its log, and the final re-measurement.

The pure algorithm (:mod:`hsagait.search.algorithm`) sees only ``evaluate(pairs) -> result``;
:class:`RigEvaluator` provides that callable for a rig. Nothing here prints or prompts: the CLI
passes a ``prompt`` callback for the hardware workspace pause.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

from hsagait.errors import SearchError, TagNotVisible
from hsagait.evaluate import Measurement, evaluate, velocity_from
from hsagait.gait import Pair, Velocity, gait_from_pairs
from hsagait.interfaces import Pose
from hsagait.reward import Reward
from hsagait.rig import Rig
from hsagait.search.algorithm import SearchEvent
from hsagait.search.log import EvaluationRecord, WorkspaceRecord, now_iso, pose_to_json
from hsagait.workspace import Prompt, WorkspaceGuard, WorkspacePause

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


def evaluation_record(event: SearchEvent, result: EvalResult, time: str = "") -> EvaluationRecord:
    """The log record of an evaluation just scored on the rig (the search log's, and a
    recording's)."""
    m = result.measurement
    return EvaluationRecord(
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
        time=time,
        phase=event.phase,
    )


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
            if again.reward != ev.reward:
                self.mismatches += 1
        return ev


def _pairs_text(pairs: Mapping[str, Pair]) -> str:
    return str({leg: [a, b] for leg, (a, b) in pairs.items()})


def measure_runs(
    evaluator: RigEvaluator, pairs: Mapping[str, Pair], cycles: int, repeats: int
) -> tuple[Velocity, list[Measurement]]:
    """Mean and spread of the per-cycle velocity over ``repeats`` runs of ``cycles`` cycles,
    and the runs (they also start the gait's online estimate)."""
    runs = [evaluator.run(pairs, cycles) for _ in range(repeats)]
    return velocity_from(runs, evaluator.step_delay), runs
