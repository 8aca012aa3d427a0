"""Re-learning the gaits that drifted (``hsagait maintain``; docs/adaptation.md).

A gait has drifted when its online velocity estimate has left its measured band
(:func:`hsagait.adapt.drift_of`). Maintenance refines each drifted searched gait with the
search's own refinement (:func:`hsagait.search.refine_plan` and
:func:`hsagait.search.run_search`: one round by default, the workspace pauses, the search
log, the final re-measurement and the gait file with its previous version in ``.history/``),
and re-measures a drifted hand-crafted gait (raw steps: nothing to refine). A refined gait
that scores worse than the old one walks now (its online estimate) is not installed: the
search keeps it in ``.history/`` and the old gait is re-measured instead. Either way the
gait file gets a new measured velocity and an online estimate started afresh from that
measurement's runs, so the gait is no longer drifted.

Everything is decided before the robot moves (:func:`plan_maintenance`: which gaits, their
plans, their output checks); :func:`run_maintenance` then runs the jobs in turn on one rig.
Nothing here prints or prompts: the CLI passes the workspace ``prompt`` and observers.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

from hsagait.adapt import Drift, compare, drift_of, estimate_from, primary_axis
from hsagait.config import RobotConfig
from hsagait.errors import GaitError
from hsagait.evaluate import Measurement
from hsagait.fileio import yaml_line
from hsagait.gait import Gait, Pair, Velocity, gait_files, load_gait
from hsagait.measure import measure_gait, store_velocity
from hsagait.rig import Rig
from hsagait.search import RunSettings, SearchOutcome, SearchPlan, refine_plan, run_search
from hsagait.search.run import SearchObserver
from hsagait.workspace import Prompt

# Re-learning a damaged robot's gait: about a minute of robot time at 0.1 s steps (issue 32).
RECOVERY_BUDGET = 64


@dataclass(frozen=True)
class Damage:
    """What the recovery from damage knows of it: the fault (as the user wrote it), and
    per gait file the hints to try first (the simulator's map of the damaged robot) and where
    they came from."""

    fault: str
    hints: Mapping[Path, tuple[Pairs, ...]]
    source: str


# The re-measurement after a refinement: as `hsagait measure` measures (10 cycles x 5 runs),
# so that the new measured band is as tight as the one the gait drifted from.
Pairs = dict[str, Pair]
MEASURE_CYCLES = 10
MEASURE_REPEATS = 5


@dataclass(frozen=True)
class Job:
    """One drifted (or, recovering from damage, any searched) gait and what maintenance does
    with it: ``plan`` refines it (a searched gait); without one (raw steps) it is re-measured
    only. ``drift`` is None for a gait re-learned because of ``damage``."""

    path: Path
    gait: Gait
    drift: Drift | None
    plan: SearchPlan | None
    damage: str | None = None

    @property
    def name(self) -> str:
        return self.path.stem


@dataclass(frozen=True)
class Maintenance:
    """What :func:`plan_maintenance` found in a folder: the jobs, the gaits that have not
    drifted (or have too few online cycles to say) and the files that could not be read as
    gaits (``problems``: skipped, each one line naming the file and line; the rest is
    maintained all the same)."""

    folder: Path
    jobs: list[Job]
    steady: list[str]
    unjudged: list[str]  # no measured velocity, or too few online cycles
    problems: list[GaitError]

    @property
    def plans(self) -> list[SearchPlan]:
        return [j.plan for j in self.jobs if j.plan is not None]


@dataclass(frozen=True)
class Maintained:
    """One job done: the gait before and after, its new velocity's change against the one it
    drifted from (the truth the online estimate saw), the refinement (None: re-measured
    only) and where the previous version of the file went."""

    job: Job
    after: Gait
    change: Drift | None
    outcome: SearchOutcome | None
    backup: Path | None

    @property
    def kept(self) -> bool:
        """The refined gait scored worse than the old one walks now: the old one stayed (and
        was re-measured); the refined one is in ``.history/``."""
        return self.outcome is not None and self.outcome.kept is not None


def plan_maintenance(
    folder: Path,
    config: RobotConfig,
    settings: RunSettings,
    *,
    logs_dir: Path | None = None,
    damage: Damage | None = None,
) -> Maintenance:
    """The jobs for the drifted gaits of ``folder``, each refinement planned (and checked)
    as `hsagait refine` plans one, in place, with the gait's own reward; ``settings`` as
    refine's (one round unless given; the re-measurement ``MEASURE_CYCLES`` x
    ``MEASURE_REPEATS`` unless given).

    With ``damage`` (recovering a damaged robot): every searched gait of the folder, drifted
    or not, is re-learned in ``RECOVERY_BUDGET`` evaluations unless a budget is given, each
    with ``damage.hints`` for it measured right after it (the simulator's map of the damaged
    robot, hsagait/diagnose.py)."""
    if damage is not None and settings.budget is None and settings.rounds is None:
        settings = replace(settings, budget=str(RECOVERY_BUDGET))
    settings = replace(
        settings,
        rounds=settings.rounds if settings.rounds is not None else 1,
        measure_cycles=settings.measure_cycles or MEASURE_CYCLES,
        measure_repeats=settings.measure_repeats or MEASURE_REPEATS,
    )
    settings.check()
    jobs: list[Job] = []
    steady: list[str] = []
    unjudged: list[str] = []
    problems: list[GaitError] = []
    for path in gait_files(Path(folder)):
        try:
            gait = load_gait(path, config)
        except GaitError as exc:  # a notes file, a broken gait: skipped, the rest maintained
            problems.append(_with_line(exc, path))
            continue
        drift = drift_of(gait, config)
        recovering = damage is not None and gait.searched and path in damage.hints
        if not recovering:
            if drift is None:
                unjudged.append(path.stem)
                continue
            if not drift.flagged:
                steady.append(path.stem)
                continue
        plan = None
        if gait.searched:
            plan = refine_plan(
                config,
                path,
                gait,
                reward=None,
                coef=None,
                settings=settings,
                logs_dir=logs_dir,
                # The refined gait replaces the file's unless that one, as it walks now (its
                # online estimate), scores better: then it stays and is re-measured.
                replace=False,
            )
            if recovering and damage is not None:
                plan = replace(
                    plan,
                    hints=damage.hints[path],
                    hint_sources=tuple(damage.source for _ in damage.hints[path]),
                )
        jobs.append(Job(path, gait, drift, plan, damage.fault if recovering and damage else None))
    return Maintenance(Path(folder), jobs, steady, unjudged, problems)


_FIELD = re.compile(r": field '([^']+)'")


def _with_line(exc: GaitError, path: Path) -> GaitError:
    """``exc`` naming the line of the field it is about (a YAML syntax error names its own)."""
    text = str(exc)
    prefix = f"{path}: "
    field = _FIELD.search(text)
    line = None if field is None else yaml_line(path, field.group(1))
    if line is None or not text.startswith(prefix):
        return exc
    return GaitError(f"{path}: line {line}: {text[len(prefix) :]}")


def run_maintenance(
    rig: Rig,
    maintenance: Maintenance,
    settings: RunSettings,
    *,
    prompt: Prompt | None = None,
    on_job: Callable[[Job], None] | None = None,
    observer: Callable[[Job], SearchObserver | None] | None = None,
    on_done: Callable[[Maintained], None] | None = None,
) -> list[Maintained]:
    """Refine (or re-measure) each job's gait in turn on ``rig``; ``on_job`` hears each job
    as it starts, ``observer(job)`` gives the search observer for its evaluations and
    ``on_done`` hears each result. An error stops the run (the jobs done stay done)."""
    config = rig.config
    done: list[Maintained] = []
    for job in maintenance.jobs:
        if on_job is not None:
            on_job(job)
        if job.plan is not None:
            outcome = run_search(
                rig,
                job.plan,
                prompt=prompt,
                observer=None if observer is None else observer(job),
                name=job.gait.name,
            )
            if outcome.kept is not None:
                kept = replace(job, gait=outcome.kept.compared.existing)
                beside = outcome.kept.compared
                if beside.velocity is not None and beside.runs:  # just measured: stored as is
                    stored = _store(rig, kept, beside.velocity, list(beside.runs))
                else:
                    stored = _remeasure(rig, kept, settings, prompt)
                result = replace(stored, outcome=outcome)
            else:
                after = outcome.gait
                result = Maintained(
                    job, after, _change(job, after, config), outcome, outcome.backup
                )
        else:
            result = _remeasure(rig, job, settings, prompt)
        done.append(result)
        if on_done is not None:
            on_done(result)
    return done


def _remeasure(rig: Rig, job: Job, settings: RunSettings, prompt: Prompt | None) -> Maintained:
    """A gait of raw steps: measured again (its online estimate started from the runs)."""
    config = rig.config
    delay = settings.step_delay or job.gait.step_delay or config.step_delay
    velocity, runs = measure_gait(
        rig,
        job.gait,
        cycles=settings.measure_cycles or MEASURE_CYCLES,
        repeats=settings.measure_repeats or MEASURE_REPEATS,
        step_delay=delay,
        settle_time=config.search.settle_time,
        prompt=prompt,
        cycles_field="measure_cycles",
    )
    return _store(rig, job, velocity, runs)


def _store(rig: Rig, job: Job, velocity: Velocity, runs: list[Measurement]) -> Maintained:
    """The gait's new measured velocity and its online estimate started from ``runs``."""
    config = rig.config
    online = estimate_from(runs, config.adapt.half_life)
    # The estimate starts afresh from these runs (the file's is replaced, not continued). A
    # searched gait's file is locked for the whole run by the caller (lock_outputs of the
    # maintenance's plans, cli/maintain.py); a raw-steps gait's is locked here.
    after, backup = store_velocity(
        job.path, job.gait, velocity, config, lambda _: online, lock=job.plan is None
    )
    return Maintained(job, after, _change(job, after, config), None, backup)


def _change(job: Job, after: Gait, config: RobotConfig) -> Drift | None:
    """The new measured velocity against the one the gait drifted from."""
    before: Velocity | None = job.gait.velocity
    if before is None or after.velocity is None:
        return None
    axis = primary_axis(job.gait, config.body_length)
    return compare(before, after.velocity.mean, None, axis, config.adapt)


def describe_jobs(jobs: Sequence[Job]) -> list[str]:
    """One line per job: the gait, what will be done, how it drifted."""
    out = []
    for job in jobs:
        what = (
            f"refine ({job.plan.total} evaluations, then {job.plan.measure_repeats} x "
            f"{job.plan.measure_cycles} cycles measured)"
            if job.plan is not None
            else "re-measure (raw steps: nothing to refine)"
        )
        why = (
            f"drifted: {job.drift.summary()}"
            if job.drift is not None and job.drift.flagged
            else f"damaged ({job.damage})"
        )
        out.append(f"{job.name}: {what}; {why}")
    return out


def describe_left(maintenance: Maintenance, min_cycles: int) -> list[str]:
    """One line per kind of gait maintenance leaves as it is: those within their measured
    band, those it cannot judge (fewer than ``min_cycles`` online cycles, or no velocity)."""
    out = []
    if maintenance.steady:
        out.append(f"within their measured band: {', '.join(maintenance.steady)}")
    if maintenance.unjudged:
        out.append(
            f"too few online cycles (< {min_cycles}) or no measured velocity: "
            + ", ".join(maintenance.unjudged)
        )
    return out
