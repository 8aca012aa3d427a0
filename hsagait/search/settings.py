"""A search's settings: one typed object, :class:`SearchSettings`, every default written once.

Every other shape of them is derived from it: the settings the user gave (:class:`RunSettings`,
the same names, ``None`` for "not given") are laid over the defaults generically
(:meth:`SearchSettings.given`); a plan (:class:`hsagait.search.plan.SearchPlan`) is the settings
plus where to write; the log header (:class:`hsagait.search.log.LogHeader`) is the settings plus
where and when they ran, serialised field by field; a resume compares the logged settings with
the asked ones. A new setting is one field here (and, if the user sets it, one in
:class:`RunSettings` and one CLI option). Errors name fields as ``{field}`` so that the CLI can
show its flag.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, fields, replace
from typing import Any

from hsagait.config import RobotConfig
from hsagait.errors import SearchError, check_whole, choices, did_you_mean
from hsagait.gait import Pair, check_step_delay, neutral_pairs
from hsagait.reward import Reward

Pairs = dict[str, Pair]
PAPER, MODEL = "paper", "model"
METHODS = (MODEL, PAPER)
DEFAULT_METHOD = MODEL
STEPS_PER_CYCLE = 3


@dataclass(frozen=True)
class SearchSettings:
    """Everything that decides what a search does (all of it stored in the log header)."""

    reward: Reward
    start: Pairs  # the gait the search starts from (a refinement's own; else all neutral)
    legs: tuple[str, ...]
    primitives: tuple[str, ...]
    cycles: int  # gait cycles per evaluation
    step_delay: float  # s per step
    settle_time: float  # s to wait before each pose measurement
    rounds: int = 1  # robot time in rounds of Algorithm 1 (the paper's: rounds chained)
    measure_cycles: int = 5  # the final gait's re-measurement: cycles per run
    measure_repeats: int = 3  # and runs
    method: str = DEFAULT_METHOD  # the search method (methods.py)
    method_seed: int = 0  # the model's random choices (a search replays exactly from its log)
    budget: int | None = None  # evaluations in all; None: rounds x Algorithm 1's per round
    hints: tuple[Pairs, ...] = ()  # gaits the model measures first, after the start gait
    # where each hint came from: a gait file (absolute) and the mirror image it was seen
    # through, as hints.Hint.describe() writes it
    hint_sources: tuple[str, ...] = ()
    restart: bool = True  # the model's independent attempts and race at >= 2 rounds
    command: str = "search"  # or "refine"
    source_gait: str | None = None  # the refined gait file

    @classmethod
    def defaults(
        cls,
        config: RobotConfig,
        reward: Reward,
        *,
        start: Pairs | None = None,
        step_delay: float | None = None,
        **values: Any,
    ) -> SearchSettings:
        """The settings of a search on ``config``'s robot for ``reward``: the config's cycles
        (by the reward's kind), step delay (``step_delay``: a refined gait's) and settle time,
        from ``start`` (all neutral by default); ``values`` set any other field."""
        cycles = (
            config.search.cycles_rotation if reward.rotation else config.search.cycles_translation
        )
        return cls(
            reward=reward,
            start=dict(start) if start is not None else neutral_pairs(config),
            legs=config.legs,
            primitives=config.primitive_names,
            cycles=cycles,
            step_delay=step_delay or config.step_delay,
            settle_time=config.search.settle_time,
            **values,
        )

    @property
    def seconds_per_evaluation(self) -> float:
        """Robot time (motion) of one evaluation: cycles x steps x step delay."""
        return self.cycles * STEPS_PER_CYCLE * self.step_delay

    def values(self) -> dict[str, Any]:
        """The settings by field name (of this class; a subclass's own fields left out)."""
        return {f.name: getattr(self, f.name) for f in fields(SearchSettings)}

    def settings(self) -> SearchSettings:
        """Just the settings (of a plan or a log header, which add where they are written)."""
        return SearchSettings(**self.values())

    def given(self, asked: RunSettings) -> SearchSettings:
        """These settings with those the user gave in their place (the budget parsed at this
        robot time per evaluation); not checked (:meth:`check`)."""
        values: dict[str, Any] = asked.given()
        budget = values.pop("budget", None)
        applied = replace(self.settings(), **values)
        if budget is not None:
            applied = replace(applied, budget=parse_budget(budget, applied.seconds_per_evaluation))
        return applied

    def check(self) -> None:
        """Refuse settings no search can run with."""
        for name, check in CHECKS.items():
            check(getattr(self, name))
        if self.budget is not None:
            check_whole("budget", self.budget, SearchError)
            if self.method == PAPER:
                raise SearchError(
                    "{budget}: the paper's method runs whole rounds of Algorithm 1 (196 "
                    "evaluations each); give {rounds} instead, or {method} model",
                    fields=("budget", "rounds", "method"),
                )
            least = smallest_budget()
            if self.budget < least:
                raise SearchError(
                    f"{{budget}} {self.budget}: too few evaluations to search (the result would "
                    f"be the start gait); the model search needs at least {least}: the start "
                    "gait, one gait more and that one measured again "
                    f"({least * self.seconds_per_evaluation:g} s of motion at these settings)",
                    fields=("budget",),
                )
        if self.hints and self.method == PAPER:
            raise SearchError(
                "{hint}: the paper's method (Algorithm 1) starts from its start gait only; "
                "use {method} model, or refine the gait",
                fields=("hint", "method"),
            )


@dataclass(frozen=True)
class RunSettings:
    """The settings the user gave (a subset of :class:`SearchSettings`' fields by name);
    ``None`` means "not given" (the default applies). The budget is text: evaluations
    ("196") or seconds of motion ("176s", "3m"), parsed once the robot time per evaluation
    is known."""

    cycles: int | None = None
    step_delay: float | None = None
    settle_time: float | None = None
    rounds: int | None = None
    measure_cycles: int | None = None
    measure_repeats: int | None = None
    method: str | None = None
    method_seed: int | None = None
    budget: str | None = None

    def check(self) -> None:
        """Refuse a value no search can run with (the budget: once parsed)."""
        for name, check in CHECKS.items():
            value = getattr(self, name, None)
            if value is not None:
                check(value)

    def given(self) -> dict[str, float | int | str]:
        """The settings given, by field name."""
        return {
            f.name: getattr(self, f.name) for f in fields(self) if getattr(self, f.name) is not None
        }


def _method(name: object) -> None:
    if name not in METHODS:
        raise SearchError(
            f"{{method}}: unknown method '{name}'{did_you_mean(str(name), METHODS)}; "
            f"allowed: {choices(METHODS)}",
            fields=("method",),
        )


def _seed(seed: object) -> None:
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise SearchError(
            f"{{method_seed}}: value {seed!r} must be a whole number >= 0",
            fields=("method_seed",),
        )


def _whole(name: str) -> Callable[[object], None]:
    def check(value: object) -> None:
        check_whole(name, value, SearchError)

    return check


def _settle(settle: object) -> None:
    if not (isinstance(settle, (int, float)) and math.isfinite(settle) and settle >= 0):
        shown = f"{settle:g}" if isinstance(settle, float) else repr(settle)
        raise SearchError(
            f"{{settle_time}}: value {shown} must be a finite number of seconds >= 0",
            fields=("settle_time",),
        )


def _step_delay(value: object) -> None:
    check_step_delay(value)  # type: ignore[arg-type]  # it refuses a value of another type


# Each setting's own range, in the order they are checked (both the given and the whole).
def _budget_text(text: object) -> None:
    """A budget that is neither a number of evaluations nor robot time, refused before any
    work (its size is judged once the evaluation's robot time is known; None: the default)."""
    if text is not None:
        parse_budget(str(text), BUDGET_SYNTAX_SECONDS)


CHECKS: dict[str, Callable[[object], None]] = {
    "method": _method,
    "method_seed": _seed,
    "cycles": _whole("cycles"),
    "rounds": _whole("rounds"),
    "measure_cycles": _whole("measure_cycles"),
    "measure_repeats": _whole("measure_repeats"),
    "step_delay": _step_delay,
    "settle_time": _settle,
    "budget": _budget_text,
}


# Robot time per evaluation when a budget's syntax alone is checked: small enough that any
# time budget is at least one evaluation.
BUDGET_SYNTAX_SECONDS = 1e-9


def smallest_budget() -> int:
    """The smallest budget the model search can search in (methods.smallest_budget; that
    module reads these settings, so it is imported here when asked)."""
    from hsagait.search.methods import smallest_budget as smallest

    return smallest()


def default_of(name: str) -> Any:
    """A setting's default (for help texts: each is written once, on its field)."""
    return {f.name: f.default for f in fields(SearchSettings)}[name]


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
            f"of motion each); a search needs at least {smallest_budget()} "
            f"({smallest_budget() * seconds_per_evaluation:g} s)",
            fields=("budget",),
        )
    return evaluations
