"""Publishing a search's result: the gait file, or the gait already there kept when it scores
better.

:func:`publish` turns what a search found on the rig (:class:`Found`: the method's result and
the final gait's re-measurement) into the gait file: the new gait replaces the file (the
previous version kept in ``.history/``) unless the file holds a gait searched for the same
reward that scores better beside it (:func:`compare_existing`) and the plan does not
``replace``: then that one stays (its runs folded into its online estimate) and the new gait
goes to ``.history/`` (:class:`KeptExisting`). The log, the plot and the summary are the
caller's (:func:`hsagait.search.run.run_search`, the CLI).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from hsagait.adapt import Saved, back_to_back, estimate_from, in_use, now, update_online
from hsagait.config import RobotConfig
from hsagait.errors import SearchError
from hsagait.evaluate import Measurement
from hsagait.fileio import history_path, prune_history
from hsagait.gait import Gait, Velocity, gait_from_pairs, save_gait, save_with_backup
from hsagait.interfaces import NEUTRAL
from hsagait.search.algorithm import SearchResult
from hsagait.search.evaluator import RigEvaluator, measure_runs
from hsagait.search.hints import gait_with_reward
from hsagait.search.log import now_iso
from hsagait.search.plan import SearchPlan


@dataclass(frozen=True)
class Found:
    """What a search found on the rig, to publish: the method's result, its rounds' rewards
    (before, after), the final gait's re-measured velocity and runs, and the log."""

    result: SearchResult
    round_rewards: tuple[tuple[float | None, float], ...]
    velocity: Velocity
    runs: tuple[Measurement, ...]
    log: Path


@dataclass(frozen=True)
class Published:
    """The gait file written: the new gait, the previous version kept (``backup``), or the
    gait that stayed (``kept``) and how the two compared."""

    gait: Gait
    backup: Path | None
    kept: KeptExisting | None
    compared: Comparison | None
    kept_online: Saved | None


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


def found_gait(plan: SearchPlan, found: Found, evaluator: RigEvaluator, name: str | None) -> Gait:
    """The new gait: its pairs, re-measured velocity (and online estimate from those runs),
    and where it came from."""
    rig, result = evaluator.rig, found.result
    return gait_from_pairs(
        rig.config,
        result.pairs,
        name=name or plan.out.stem,
        step_delay=plan.step_delay,
        reward=plan.reward.to_dict(),
        velocity=found.velocity,
        online=estimate_from(list(found.runs), rig.config.adapt.half_life),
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
                {"before": before, "after": after} for before, after in found.round_rewards
            ],
            "log": str(found.log),
        },
    )


def publish(
    plan: SearchPlan, found: Found, evaluator: RigEvaluator, *, name: str | None = None
) -> Published:
    """Write the gait ``plan`` found to ``plan.out``, or keep the better one there (the module
    docstring); ``name``: the gait's (default: the file's stem)."""
    gait = found_gait(plan, found, evaluator, name)
    config = evaluator.config
    keep = config.files.history_versions
    compared = None if plan.replace else compare_existing(plan, gait, evaluator)
    kept = None
    kept_online = None
    if compared is not None and compared.existing_better:
        kept = KeptExisting(compared, history_path(plan.out, "new"))
        if compared.runs:  # runs of the old gait: they go into its online estimate
            at = now()
            samples = back_to_back(compared.runs, at)
            kept_online = update_online(
                plan.out, compared.existing, samples, config, at, lock=False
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
    return Published(gait, backup, kept, compared, kept_online)
