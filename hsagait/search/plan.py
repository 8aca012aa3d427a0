"""What to search: a new search, a refinement or a resumed log, turned into :class:`SearchPlan`s.

Every rule that decides a plan lives here, checked before the robot moves: the run settings'
ranges, the defaults (config, gait file or log), what a resumed search may not change (its
logged settings, its log, its output folder), the simulator seed a resume takes from its log,
and what the six-preset search (``reward='all'``) refuses. Settings are named by field
(``cycles``, ``step_delay``, ...); an error names them as ``{field}`` so the CLI can show its
flag.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, fields
from dataclasses import replace as replace_fields
from datetime import datetime, timezone
from pathlib import Path

from hsagait.config import RobotConfig
from hsagait.errors import GaitError, SearchError, check_whole
from hsagait.fileio import check_output_path
from hsagait.gait import Gait, Pair, check_step_delay, load_gait, neutral_pairs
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
from hsagait.search.methods import DEFAULT_METHOD, PAPER, MethodSettings

Pairs = dict[str, Pair]
Identify = Callable[[RobotConfig], RigIdentity]
ALL_PRESETS = "all"
KEPT = "a resumed search keeps its logged settings"


@dataclass(frozen=True)
class RunSettings:
    """Run settings the user asked for; ``None`` means "not given" (the default applies)."""

    cycles: int | None = None
    step_delay: float | None = None
    settle_time: float | None = None
    rounds: int | None = None
    measure_cycles: int | None = None
    measure_repeats: int | None = None
    method: str | None = None
    method_seed: int | None = None
    budget: str | None = None  # evaluations ("196") or seconds of motion ("176s", "3m")

    def check(self) -> None:
        """Refuse a value no search can run with."""
        MethodSettings(self.method or DEFAULT_METHOD, self.method_seed or 0).check()
        for name in ("cycles", "rounds", "measure_cycles", "measure_repeats"):
            value = getattr(self, name)
            if value is not None:
                check_whole(name, value, SearchError)
        if self.step_delay is not None:
            check_step_delay(self.step_delay)
        settle = self.settle_time
        if settle is not None and not (math.isfinite(settle) and settle >= 0):
            raise SearchError(
                f"{{settle_time}}: value {settle:g} must be a finite number of seconds >= 0",
                fields=("settle_time",),
            )

    def given(self) -> dict[str, float | int | str]:
        return {
            f.name: getattr(self, f.name) for f in fields(self) if getattr(self, f.name) is not None
        }

    def method_settings(self, seconds_per_evaluation: float) -> MethodSettings:
        """The method, its seed and its budget in evaluations (checked)."""
        settings = MethodSettings(
            name=self.method or DEFAULT_METHOD,
            seed=self.method_seed or 0,
            budget=None
            if self.budget is None
            else parse_budget(self.budget, seconds_per_evaluation),
        )
        settings.check()
        return settings


def parse_budget(text: str, seconds_per_evaluation: float) -> int:
    """A budget as evaluations: a whole number of evaluations, or robot time (seconds of
    motion: '176s', '3m', '0.5h') at ``seconds_per_evaluation``, rounded down."""
    raw = str(text).strip().lower()
    units = {"s": 1.0, "m": 60.0, "h": 3600.0}
    try:
        if raw and raw[-1] in units:
            seconds = float(raw[:-1]) * units[raw[-1]]
            if not math.isfinite(seconds):
                raise ValueError(raw)
            evaluations = math.floor(seconds / seconds_per_evaluation + 1e-9)
        else:
            evaluations = int(raw)
    except ValueError:
        raise SearchError(
            f"{{budget}}: '{text}' is neither a number of evaluations (e.g. 196) nor seconds "
            "of motion (e.g. 176s, 3m)",
            fields=("budget",),
        ) from None
    if evaluations < 1:
        raise SearchError(
            f"{{budget}}: '{text}' is less than one evaluation ({seconds_per_evaluation:g} s "
            "of motion each); give at least 1",
            fields=("budget",),
        )
    return evaluations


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
    method: MethodSettings = field(default_factory=MethodSettings)
    replace: bool = False  # write the result even if the gait at ``out`` re-measured better
    log_unique: bool = False  # a default log name: take the next free one if it is taken
    created: tuple[Path, ...] = ()  # output folders made for this plan (to say so)
    hint_sources: tuple[str, ...] = ()  # where each of the method's hints came from

    def header(self, identity: RigIdentity, config: RobotConfig) -> LogHeader:
        return LogHeader(
            reward=self.reward,
            robot=identity.robot,
            seed=identity.seed,
            config_fingerprint=config_fingerprint(config),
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
            created=now_iso(),
            measure_cycles=self.measure_cycles,
            measure_repeats=self.measure_repeats,
            started_in=str(Path.cwd()),
            method=self.method.name,
            method_seed=self.method.seed,
            budget=self.method.budget,
            hints=self.method.hints,
            sweep=self.method.sweep,
            restart=self.method.restart,
            hint_sources=self.hint_sources,
        )

    @classmethod
    def from_log(
        cls, log: SearchLog, out: Path | None = None, *, replace: bool = False
    ) -> SearchPlan:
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
            measure_cycles=h.measure_cycles,
            measure_repeats=h.measure_repeats,
            method=MethodSettings(h.method, h.method_seed, h.budget, h.hints, h.sweep, h.restart),
            replace=replace,
            hint_sources=h.hint_sources,
        )

    @property
    def total(self) -> int:
        """Evaluations in the whole search."""
        return self.method.evaluations(self.primitives, self.legs, self.rounds)

    @property
    def attempts(self) -> int:
        """The model's independent attempts (methods.restarted_search; 1: no restarts)."""
        return self.method.attempts(self.primitives, self.legs, self.total)

    @property
    def seconds_per_evaluation(self) -> float:
        """Robot time (motion) of one evaluation: cycles x steps x step delay."""
        return self.cycles * 3 * self.step_delay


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
    command: str = "search",
    source_gait: str | None = None,
    step_delay: float | None = None,
    replace: bool = False,
    log_unique: bool = False,
) -> SearchPlan:
    """A plan from ``settings``, each missing one from the config (``step_delay`` the gait's)."""
    default_cycles = (
        config.search.cycles_rotation if reward.rotation else config.search.cycles_translation
    )
    s = settings
    cycles = s.cycles if s.cycles is not None else default_cycles
    delay = s.step_delay if s.step_delay is not None else (step_delay or config.step_delay)
    return SearchPlan(
        reward=reward,
        cycles=cycles,
        step_delay=delay,
        settle_time=s.settle_time if s.settle_time is not None else config.search.settle_time,
        start=dict(start),
        rounds=s.rounds if s.rounds is not None else 1,
        legs=config.legs,
        primitives=config.primitive_names,
        out=out,
        log=log,
        command=command,
        source_gait=source_gait,
        measure_cycles=s.measure_cycles if s.measure_cycles is not None else 5,
        measure_repeats=s.measure_repeats if s.measure_repeats is not None else 3,
        method=s.method_settings(cycles * 3 * delay),
        replace=replace,
        log_unique=log_unique,
    )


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
                method=replace_fields(plan.method, hints=tuple(h.pairs for h in found)),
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
        replace_fields(plan.method, hints=(hint.pairs,)).check()  # the paper's method refuses
        return (hint,)
    if plan.method.name == PAPER:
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
    settings: RunSettings = RunSettings(),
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
    h = logged.header
    if not seed_given and h.seed is not None and identify(config).seed is not None:
        config = config.with_sim(seed=h.seed)  # the log records the simulator's seed
    asked = resolve_reward(reward, coef) if (reward or coef) else None
    check_compatible(logged, asked, identify(config), config_fingerprint(config))
    if logged.finished:
        raise SearchError(f"{log_path}: this search already finished; nothing to resume")
    plan = SearchPlan.from_log(logged, out)
    logged_values: dict[str, float | int | str | None] = {
        "cycles": h.cycles,
        "step_delay": h.step_delay,
        "settle_time": h.settle_time,
        "rounds": h.rounds,
        "measure_cycles": h.measure_cycles,
        "measure_repeats": h.measure_repeats,
        "method": h.method,
        "method_seed": h.method_seed,
        "budget": h.budget,
    }
    for name, value in settings.given().items():
        logged_value = logged_values[name]
        if name == "budget":
            value = parse_budget(str(value), plan.seconds_per_evaluation)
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
