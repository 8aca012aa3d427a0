"""What to search: a new search, a refinement or a resumed log, turned into :class:`SearchPlan`s.

Every rule that decides a plan lives here, checked before the robot moves: the defaults
(config, gait file or log; the settings' own ranges and defaults are
:mod:`hsagait.search.settings`'), what a resumed search may not change (its logged settings,
its log, its output folder), the simulator seed a resume takes from its log, and what the
six-preset search (``reward='all'``) refuses. A plan is the settings plus where to write
(:class:`SearchPlan`). Settings are named by field (``cycles``, ``step_delay``, ...); an error
names them as ``{field}`` so the CLI can show its flag.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from dataclasses import replace as replace_fields
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from hsagait.config import RobotConfig
from hsagait.errors import GaitError, SearchError
from hsagait.fileio import check_output_path
from hsagait.gait import Gait, Pair, load_gait, neutral_pairs
from hsagait.reward import PRESETS, Reward, preset, resolve_reward, reward_from_dict
from hsagait.rig import RigIdentity
from hsagait.search.hints import Hint, folder_hints
from hsagait.search.log import (
    LogHeader,
    SearchLog,
    check_compatible,
    config_fingerprint,
    now_iso,
    read_log,
)
from hsagait.search.methods import attempts, evaluations
from hsagait.search.settings import PAPER, RunSettings, SearchSettings

Pairs = dict[str, Pair]
Identify = Callable[[RobotConfig], RigIdentity]
ALL_PRESETS = "all"
KEPT = "a resumed search keeps its logged settings"
NOTHING_GIVEN = RunSettings()


@dataclass(frozen=True, kw_only=True)
class SearchPlan(SearchSettings):
    """What to search (the settings, all stored in the log header) and where to write it."""

    out: Path
    log: Path
    replace: bool = False  # write the result even if the gait at ``out`` re-measured better
    log_unique: bool = False  # a default log name: take the next free one if it is taken
    created: tuple[Path, ...] = ()  # output folders made for this plan (to say so)

    def header(self, identity: RigIdentity, config: RobotConfig) -> LogHeader:
        """The log header: these settings (paths absolute), the robot and the moment."""
        values = self.values()
        if self.source_gait is not None:
            values["source_gait"] = str(Path(self.source_gait).absolute())
        return LogHeader(
            **values,
            robot=identity.robot,
            seed=identity.seed,
            config_fingerprint=config_fingerprint(config),
            out=str(Path(self.out).absolute()),
            created=now_iso(),
            started_in=str(Path.cwd()),
        )

    @classmethod
    def from_log(
        cls, log: SearchLog, out: Path | None = None, *, replace: bool = False
    ) -> SearchPlan:
        """The plan that resumes ``log`` (refused if this hsagait no longer runs its search)."""
        log.check_resumable()
        h = log.header
        values = h.values()
        if h.source_gait is not None:
            values["source_gait"] = str(h.path(h.source_gait))
        return cls(
            **values,
            out=Path(out) if out is not None else h.path(h.out),
            log=log.path,
            replace=replace,
        )

    @property
    def total(self) -> int:
        """Evaluations in the whole search."""
        return evaluations(self)

    @property
    def attempts(self) -> int:
        """The model's independent attempts (methods.restarted_search; 1: no restarts)."""
        return attempts(self)


@dataclass(frozen=True)
class Resume:
    """A resumed search: the config to run it on (seed from the log), its plan and its log."""

    config: RobotConfig
    plan: SearchPlan
    log: SearchLog


def _plan(
    config: RobotConfig,
    reward: Reward,
    settings: RunSettings,
    *,
    start: Mapping[str, Pair],
    out: Path,
    log: Path,
    step_delay: float | None = None,
    replace: bool = False,
    log_unique: bool = False,
    **values: Any,
) -> SearchPlan:
    """A plan from ``settings``, each missing one its default (the config's; ``step_delay``
    the gait's); ``values``: the fields the command sets (command, source gait)."""
    base = SearchSettings.defaults(
        config, reward, start=dict(start), step_delay=step_delay, **values
    ).given(settings)
    base.check()
    return SearchPlan(**base.values(), out=out, log=log, replace=replace, log_unique=log_unique)


def new_plans(
    config: RobotConfig,
    *,
    reward: str | None,
    coef: str | None,
    settings: RunSettings,
    out: Path | None = None,
    log: Path | None = None,
    gaits_dir: Path | None = None,
    logs_dir: Path | None = None,
    replace: bool = False,
    hint: Path | None = None,
    use_hint: bool = True,
) -> list[SearchPlan]:
    """One plan for a reward (preset and/or coefficients), six for ``reward='all'``.

    Missing output folders (the config's ``files.gaits_dir``, ``logs_dir`` too) are created as their
    paths are checked, after the settings and the reward; each plan's ``created`` lists those
    it made, for the command to say so. The model method's hints (see :func:`hint_for`) are
    ``hint``'s gait, else the searched gaits in the output's folder for the same reward and
    the robot's mirror images of the others there (at most ``MAX_HINTS``)."""
    settings.check()
    if hint is not None and not use_hint:
        raise SearchError("{hint} and {no_hint} contradict: give one", fields=("hint", "no_hint"))
    if hint is not None and reward == ALL_PRESETS:
        raise SearchError(
            "{reward} all takes each preset's hint from its own gait file (in {gaits_dir}); "
            "drop {hint}",
            fields=("reward", "gaits_dir", "hint"),
        )
    if reward == ALL_PRESETS:
        if coef is not None:
            raise SearchError(
                "{reward} all runs the six presets; it takes no {coef}", fields=("reward", "coef")
            )
        if out is not None or log is not None:
            raise SearchError(
                "{reward} all writes one file per preset: use {gaits_dir} and {logs_dir}, "
                "not {out}/{log}",
                fields=("reward", "gaits_dir", "logs_dir", "out", "log"),
            )
        rewards = [preset(name) for name in PRESETS]
    else:
        rewards = [resolve_reward(reward, coef)]
    plans = []
    for r in rewards:
        target = (
            out if out is not None else (gaits_dir or config.files.gaits_dir) / f"{r.name}.yaml"
        )
        made = check_output_folder(target, _label("out", out, "gaits_dir", gaits_dir, target))
        log_path = (
            log if log is not None else default_log_path(logs_dir or config.files.logs_dir, r)
        )
        made += check_log_path(log_path, _label("log", log, "logs_dir", logs_dir, log_path))
        plan = _plan(
            config,
            r,
            settings,
            start=neutral_pairs(config),
            out=target,
            log=log_path,
            replace=replace,
            log_unique=log is None,
        )
        found = hint_for(config, plan, hint) if use_hint else ()
        if found:
            plan = replace_fields(
                plan,
                hints=tuple(h.pairs for h in found),
                hint_sources=tuple(
                    replace_fields(h, file=h.file.absolute()).describe() for h in found
                ),
            )
        plans.append(replace_fields(plan, created=made))
    return plans


def hint_for(config: RobotConfig, plan: SearchPlan, given: Path | None) -> tuple[Hint, ...]:
    """The hints for ``plan``'s method (none for the paper's).

    A gait that walked before is a better first guess than random ones, and costs one
    evaluation to check (docs/search.md, "Hints"). ``given`` must be a searched gait for this
    robot's legs (refused otherwise) and is the only hint; without it,
    :func:`~hsagait.search.hints.folder_hints`: the searched gaits in the output's folder
    for the same reward (the output file's first) and the robot's mirror images of the
    others there.
    The paper's method takes none (Algorithm 1 exactly); a given hint is refused there.
    """
    if given is not None:
        gait = load_gait(Path(given), config, online=False)
        if not gait.searched or gait.legs is None:
            raise SearchError(
                f"{{hint}} {given}: has {len(gait.steps)} raw steps, not primitive pairs; a "
                "hint is a searched gait (a 'legs' field)",
                fields=("hint",),
            )
        if set(gait.legs) != set(plan.legs):
            raise SearchError(
                f"{{hint}} {given}: has legs {', '.join(sorted(gait.legs))}, this robot "
                f"{', '.join(plan.legs)}",
                fields=("hint",),
            )
        hint = Hint(dict(gait.legs), Path(given))
        replace_fields(plan.settings(), hints=(hint.pairs,)).check()  # the paper's refuses
        return (hint,)
    if plan.method == PAPER:
        return ()
    return folder_hints(config, plan.reward, Path(plan.out))


def _label(
    field: str, given: Path | None, folder_field: str, folder: Path | None, path: Path
) -> tuple[str, tuple[str, ...]]:
    """How a message names an output path: by the setting that gave it, else as a default."""
    if given is not None:
        return f"{{{field}}} {path}", (field,)
    what = "output file" if field == "out" else "search log"
    if folder is not None:
        return f"{{{folder_field}}} {folder}: {what} {path}", (folder_field,)
    return f"{what} {path}", ()


def refine_plan(
    config: RobotConfig,
    gait_file: Path,
    gait: Gait,
    *,
    reward: str | None,
    coef: str | None,
    settings: RunSettings,
    out: Path | None = None,
    log: Path | None = None,
    logs_dir: Path | None = None,
    replace: bool = False,
) -> SearchPlan:
    """Algorithm 1 started from a searched gait, with its reward unless another is given."""
    settings.check()
    if not gait.searched or gait.legs is None:
        raise GaitError(
            f"{gait_file}: has {len(gait.steps)} raw steps, not primitive pairs; refine works "
            "on searched gaits (a 'legs' field); run `hsagait search` to make one"
        )
    if reward == ALL_PRESETS:
        raise SearchError(
            "refine: {reward} all is for `hsagait search`; refine takes one preset",
            fields=("reward",),
        )
    stored = None if gait.reward is None else reward_from_dict(gait.reward, str(gait_file))
    if reward is not None or coef is not None:
        r = resolve_reward(reward, coef)
        if out is None and stored is not None and not r.same_as(stored):
            raise SearchError(
                f"{gait_file}: searched for reward {stored.describe()}, not {r.describe()}; "
                "refining in place would overwrite it: give {out} FILE to write the refined "
                "gait elsewhere",
                fields=("out",),
            )
    elif stored is not None:
        r = stored
    else:
        raise SearchError(
            f"{gait_file}: the gait names no reward; give {{reward}} or {{coef}}",
            fields=("reward", "coef"),
        )
    target = out if out is not None else gait_file
    made = check_output_folder(
        target, (f"{{out}} {target}", ("out",)) if out is not None else (f"{target}", ())
    )
    log_path = (
        log if log is not None else default_log_path(logs_dir or config.files.logs_dir, r, "refine")
    )
    made += check_log_path(log_path, _label("log", log, "logs_dir", logs_dir, log_path))
    plan = _plan(
        config,
        r,
        settings,
        start=gait.legs,
        out=target,
        log=log_path,
        command="refine",
        source_gait=str(gait_file),
        step_delay=gait.step_delay,
        replace=replace,
        log_unique=log is None,
    )
    return replace_fields(plan, created=made)


def resume_plan(
    config: RobotConfig,
    log_path: Path,
    identify: Identify,
    *,
    reward: str | None = None,
    coef: str | None = None,
    seed_given: bool = False,
    settings: RunSettings = NOTHING_GIVEN,
    out: Path | None = None,
    log: Path | None = None,
    gaits_dir: Path | None = None,
    logs_dir: Path | None = None,
    replace: bool = False,
    hint: Path | None = None,
    use_hint: bool = True,
) -> Resume:
    """The plan of an unfinished log, refusing anything that would change the search.

    ``identify`` says which robot a config drives (the factory's); on the simulator the seed
    comes from the log unless the user gave one.
    """
    settings.check()
    if reward == ALL_PRESETS:
        raise SearchError(
            "{reward} all cannot be combined with {resume} (a log holds one preset)",
            fields=("reward", "resume"),
        )
    logged = read_log(log_path)
    logged.check_resumable()
    h = logged.header
    if not seed_given and h.seed is not None and identify(config).seed is not None:
        config = config.with_sim(seed=h.seed)  # the log records the simulator's seed
    asked = resolve_reward(reward, coef) if (reward or coef) else None
    check_compatible(logged, asked, identify(config), config_fingerprint(config))
    if logged.finished:
        raise SearchError(f"{log_path}: this search already finished; nothing to resume")
    kept = h.settings()
    wanted = kept.given(settings)
    for name in settings.given():
        value, logged_value = getattr(wanted, name), getattr(kept, name)
        if value != logged_value:
            raise SearchError(
                f"{{{name}}} {_show(value)}: the log {logged.path} was started with "
                f"{_show(logged_value, name)}; {KEPT} (drop {{{name}}})",
                fields=(name,),
            )
    if log is not None and Path(log).absolute() != Path(logged.path).absolute():
        raise SearchError(
            f"{{log}} {log}: a resumed search appends to the log it resumes ({logged.path}); "
            "drop {log}",
            fields=("log",),
        )
    if hint is not None or not use_hint:
        name = "hint" if hint is not None else "no_hint"
        logged_hint = f"the hints {', '.join(h.hint_sources)}" if h.hint_sources else "no hint"
        raise SearchError(
            f"{{{name}}}: the log {logged.path} was started with {logged_hint}; {KEPT} "
            f"(drop {{{name}}})",
            fields=(name,),
        )
    for name, given in (("gaits_dir", gaits_dir), ("logs_dir", logs_dir)):
        if given is not None:
            raise SearchError(
                f"{{{name}}}: a resumed search writes the output file named in its log "
                f"({h.path(h.out)}); {KEPT}; drop {{{name}}}, or give {{out}} FILE",
                fields=(name, "out"),
            )
    plan = SearchPlan.from_log(logged, out, replace=replace)
    # A folder named only in the log (maybe another machine's) is not created: say so.
    made = check_output_folder(
        plan.out,
        (f"{{out}} {plan.out}", ("out",))
        if out is not None
        else (f"output file {plan.out} (named in the log)", ("out",)),
        create=out is not None,
        hint="" if out is not None else "; create it, or give {out} FILE",
    )
    return Resume(config, replace_fields(plan, created=made), logged)


def _show(value: object, name: str | None = None) -> str:
    """A setting's value for a message (``{name} value``, or what a missing one means)."""
    text = f"{value:g}" if isinstance(value, float) else str(value)
    if name is None:
        return text
    if value is None:
        return f"no {{{name}}}"
    return f"{{{name}}} {text}"


def check_output_folder(
    out: Path,
    label: tuple[str, tuple[str, ...]] | None = None,
    *,
    create: bool = True,
    hint: str = "",
) -> tuple[Path, ...]:
    """Refuse an output gait path that cannot be written (a folder, an unwritable folder, a
    previous version that cannot be kept), before the robot moves; create a missing folder
    and return it.

    ``label`` is how messages name the path, with the settings it names (default
    ``{out} PATH``).
    """
    text, names = label or (f"{{out}} {out}", ("out",))
    try:
        made = check_output_path(Path(out), text, SearchError, fields=names, create=create)
    except SearchError as exc:
        if not hint:
            raise
        raise SearchError(exc.template + hint, fields=exc.fields) from None
    return () if made is None else (made,)


def check_log_path(log: Path, label: tuple[str, tuple[str, ...]] | None = None) -> tuple[Path, ...]:
    """Refuse a new log that exists already or whose folder cannot be made or written;
    create a missing folder and return it."""
    log = Path(log)
    text, names = label or (f"{{log}} {log}", ("log",))
    if log.exists():
        raise SearchError(
            f"{text}: already exists; resume it with {{resume}} or pick a new name",
            fields=(*names, "resume"),
        )
    made = check_output_path(log, text, SearchError, fields=names, history=False)
    return () if made is None else (made,)


def default_log_path(folder: Path, reward: Reward, command: str = "search") -> Path:
    """logs/<command>-<preset>-<UTC time to the millisecond>.jsonl (a new name; the log is
    still created exclusively, a name taken meanwhile getting a suffix)."""
    now = datetime.now(timezone.utc)
    stamp = now.strftime("%Y%m%d-%H%M%S-") + f"{now.microsecond // 1000:03d}"
    path = Path(folder) / f"{command}-{reward.name}-{stamp}.jsonl"
    k = 1
    while path.exists():
        path = Path(folder) / f"{command}-{reward.name}-{stamp}-{k}.jsonl"
        k += 1
    return path
