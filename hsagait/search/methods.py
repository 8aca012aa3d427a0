"""Search methods, by name (docs/search.md): what a search does with its robot time.

- ``paper``: Algorithm 1 exactly (:func:`hsagait.search.algorithm.search`), 196 evaluations a
  round, ``rounds`` rounds chained.
- ``model`` (the default): first a model of the reward over the four legs' primitive
  choices, fitted to every evaluation so far, proposes each next gait (Optuna's
  tree-structured Parzen estimator over the eight categorical choices, two steps per leg,
  seeded so that a search replays exactly) for half the budget; then the best gait by mean
  is refined one leg step at a time: each sweep tries the seven primitives for one step of
  one leg (the current one measured again, first; a candidate measured before is judged by
  its mean, not measured again); the sweep's best is measured once more and replaces the
  current choice only if its mean beats the current gait's (with no evaluation left to
  measure it again, the current choice stays). So a lucky measurement neither sets a bar
  the robot cannot meet again nor moves the gait. The refinement is *anchored*: it starts
  from the best gait by mean among those measured at least twice (the best explored gait
  is measured again until the best by mean has two measurements), each sweep starts from
  the best such gait when its mean beats the current gait's, and so does the result when
  the search ends, so a gait whose one good measurement was luck is left for a better one.
  It *settles*: a pass over every leg step that measures no gait for the first time and
  changes nothing ends the search before the budget, since every next pass would only
  measure the current gait again (the robot time left is the lab's; docs/search.md). (The
  sweep rules of older logs, ``anchored``, ``confirmed`` and ``single``, are retired: such a
  log is read, not resumed; :mod:`hsagait.search.log`.)
  ``hints`` (gaits that walked before: the searched gaits in the output's folder for the
  same reward, and the robot's mirror images of the others there,
  :mod:`hsagait.search.hints`) are measured right after the start gait, as the model's
  first trials: one evaluation each, inside the budget.
  It *restarts* (``restart``, the default): a budget of two or more of Algorithm 1's rounds
  runs that many independent model searches (attempts, each with its own model, seed and
  share of the budget; :func:`restarted_search`) and a final race between their results,
  each played in turn in blocks of two evaluations (the first lets the feet settle into
  the gait, the second scored), the best mean of the scored ones kept.

Every method is a pure function of an ``evaluate(pairs)`` callable, as Algorithm 1 is: the
log, the progress line, resume and the workspace pauses come from :mod:`hsagait.search.run`.
Both use the same robot time by default (``rounds`` x 196 evaluations of the plan's cycles;
the model's at most that).

The model search is a :class:`ModelSearch` of named parts: the proposals (:class:`Proposals`,
the model), the measurements (:class:`Measurements`, every reward of each gait and the events
the observer hears), the start of the refinement (:meth:`ModelSearch.anchor`), the sweeps and
their settling (:meth:`ModelSearch.refine`); the restarts are a :class:`RestartedSearch` of
attempts and a race.

A new method plugs in here: a name in ``settings.METHODS``, a function of the same
``evaluate`` callable, a branch in :func:`run_method`, and its settings as fields of
:class:`hsagait.search.settings.SearchSettings`.
"""

from __future__ import annotations

import dataclasses
import json
import math
import statistics
import warnings
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from hsagait.gait import Pair
from hsagait.search.algorithm import (
    Evaluate,
    Observer,
    RoundEvent,
    RoundObserver,
    RoundResult,
    Scored,
    SearchEvent,
    SearchResult,
    evaluations_per_round,
    search,
)
from hsagait.search.settings import DEFAULT_METHOD, METHODS, MODEL, PAPER, SearchSettings

__all__ = ["DEFAULT_METHOD", "METHODS", "MODEL", "PAPER"]  # the names, from settings
Pairs = dict[str, Pair]
# The model search: random gaits first (the model's start), then the model's proposals for
# EXPLORE_SHARE of the budget; the rest refines the best gait one leg step at a time.
STARTUP = 20
EXPLORE_SHARE = 0.5
EXPLORE, REFINE = "explore", "refine"
TWICE = 2  # measurements a gait needs before the anchored refinement starts from it
# Restarts (see restarted_search): a budget of k >= 2 rounds of Algorithm 1 runs k attempts;
# each attempt's model is seeded ATTEMPT_SEED_STEP apart; the final race plays each distinct
# result in RACE_BLOCKS blocks of RACE_BLOCK evaluations (only the last of a block scored).
# (attempt k's seed is seed + 1000 k: method seed 1000 repeats seed 0's second attempt,
# which is harmless: each search is still seeded and replays exactly)
ATTEMPT_SEED_STEP = 1000
RACE_BLOCKS = 4
RACE_BLOCK = 2
RACE = "race"
# A round shorter than this (a config of few legs or primitives) holds no restarts: the race
# would eat the attempts.
MIN_ATTEMPT = 4 * RACE_BLOCKS * RACE_BLOCK
REFINE_ORDERS: tuple[Callable[[list[str]], list[str]], ...] = (  # each sweep's leg order, in turn
    lambda legs: legs,
    lambda legs: legs[::-1],
    lambda legs: [legs[1], legs[0], legs[3], legs[2]] if len(legs) == 4 else legs,
    lambda legs: [legs[2], legs[3], legs[0], legs[1]] if len(legs) == 4 else legs[::-1],
)


def explored(budget: int) -> int:
    """The model search's exploration: the first evaluations of ``budget`` (at least one,
    the start gait), EXPLORE_SHARE of it."""
    return min(max(1, round(EXPLORE_SHARE * budget)), budget)


def smallest_budget() -> int:
    """The fewest evaluations in which the model search can end on another gait than its
    start: the start gait and one gait more explored, that one measured again (a gait is
    the result only once measured TWICE). Fewer would write the start gait back unsearched."""
    budget = 1
    while explored(budget) < 2 or budget - explored(budget) < TWICE - 1:
        budget += 1
    return budget


def evaluations(settings: SearchSettings) -> int:
    """The search's evaluations: the budget, or ``rounds`` rounds of Algorithm 1."""
    if settings.budget is not None:
        return settings.budget
    return settings.rounds * evaluations_per_round(settings.primitives, settings.legs)


def attempts(settings: SearchSettings) -> int:
    """The model's independent attempts: one per whole round of Algorithm 1 in the budget
    with ``restart`` (one below two rounds), else one."""
    per_round = evaluations_per_round(settings.primitives, settings.legs)
    if settings.method == PAPER or not settings.restart or per_round < MIN_ATTEMPT:
        return 1
    return max(1, evaluations(settings) // per_round)


def run_method(
    settings: SearchSettings,
    evaluate: Evaluate,
    *,
    observer: Observer | None = None,
    on_round: RoundObserver | None = None,
) -> SearchResult:
    """Run the method ``settings`` names, from its start gait."""
    settings.check()
    s = settings
    if s.method == PAPER:
        return search(
            evaluate, s.primitives, s.start, s.legs, rounds=s.rounds, observer=observer,
            on_round=on_round,
        )  # fmt: skip
    result = restarted_search(
        evaluate, s.primitives, s.start, s.legs, budget=evaluations(s), attempts=attempts(s),
        seed=s.method_seed, observer=observer, hints=s.hints,
    )  # fmt: skip
    if on_round is not None:
        for k, found in enumerate(result.rounds):  # the attempts and their race, if restarted
            on_round(RoundEvent(k, found))
    return result


def _key(pairs: Mapping[str, Pair]) -> str:
    return json.dumps({leg: list(pair) for leg, pair in pairs.items()}, sort_keys=True)


def _spread(rewards: Sequence[float]) -> float | None:
    """The sample standard deviation of a gait's rewards (None for one measurement)."""
    return statistics.stdev(rewards) if len(rewards) > 1 else None


# A gait as the progress shows the best: its mean reward, pairs, spread and measurements.
_Standing = tuple[float, Pairs, float | None, int]


def _standing(pairs: Pairs, rewards: Sequence[float]) -> _Standing:
    return statistics.fmean(rewards), pairs, _spread(rewards), len(rewards)


class Proposals:
    """The model: Optuna's tree-structured Parzen estimator over the legs' eight categorical
    choices, seeded (a search replays exactly), fitted to every evaluation so far; the
    ``first`` gaits (the start gait and the hints) are its first trials, each once."""

    def __init__(
        self,
        primitives: Sequence[str],
        legs: Sequence[str],
        seed: int,
        first: Sequence[Mapping[str, Pair]],
    ) -> None:
        import optuna

        optuna.logging.set_verbosity(optuna.logging.WARNING)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # multivariate TPE is marked experimental
            sampler = optuna.samplers.TPESampler(
                seed=seed, n_startup_trials=STARTUP, multivariate=True
            )
        self.study = optuna.create_study(direction="maximize", sampler=sampler)
        self.names = list(primitives)
        self.legs = list(legs)
        queued: list[dict[str, str]] = []
        for gait in first:
            params = {f"{leg}{k}": str(gait[leg][k]) for leg in legs for k in (0, 1)}
            if params not in queued:
                queued.append(params)
                self.study.enqueue_trial(params)

    def ask(self) -> tuple[Any, Pairs]:
        """The next trial and the gait it proposes."""
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            trial = self.study.ask()
        pairs = {
            leg: (
                str(trial.suggest_categorical(f"{leg}0", self.names)),
                str(trial.suggest_categorical(f"{leg}1", self.names)),
            )
            for leg in self.legs
        }
        return trial, pairs

    def tell(self, trial: Any, reward: float) -> None:
        self.study.tell(trial, reward)


class Measurements:
    """Every measurement of each gait in the model search, the evaluations spent, the best
    gait by mean, and the event the observer hears after each evaluation."""

    def __init__(
        self, evaluate: Evaluate, budget: int, start: Mapping[str, Pair], observer: Observer | None
    ) -> None:
        self.evaluate = evaluate
        self.budget = budget
        self.observer = observer
        self.seen: dict[str, list[float]] = {}  # rewards by gait key, in first-measured order
        self.gaits: dict[str, Pairs] = {}
        self.best_reward = -math.inf  # the best mean so far, as it was when measured
        self.best_pairs: Pairs = {leg: (str(p[0]), str(p[1])) for leg, p in start.items()}
        self.count = 0

    @property
    def left(self) -> bool:
        return self.count < self.budget

    def mean(self, key: str) -> float:
        """The mean reward of the gait with key ``key``, over all its measurements."""
        return statistics.fmean(self.seen[key])

    def mean_of(self, gait: Mapping[str, Pair]) -> float:
        return self.mean(_key(gait))

    def times(self, gait: Mapping[str, Pair]) -> int:
        """How often ``gait`` was measured."""
        return len(self.seen.get(_key(gait), []))

    def best_by_mean(self) -> str:
        return max(self.seen, key=self.mean)

    def anchor(self) -> str | None:
        """The gait with the best mean among those measured at least twice."""
        twice = [key for key, rewards in self.seen.items() if len(rewards) >= TWICE]
        return max(twice, key=self.mean) if twice else None

    def back_to(self, gait: Mapping[str, Pair]) -> Pairs | None:
        """The anchor, when its mean beats that of ``gait`` (measured)."""
        back, key = self.anchor(), _key(gait)
        if back is not None and key in self.seen and self.mean(back) > self.mean(key):
            return self.gaits[back]
        return None

    def shown(self) -> str:
        """The best gait so far, as reported: the best measured twice (the anchor), else the
        best single measurement; its mean, not a stale maximum."""
        return self.anchor() or self.best_by_mean()

    def measure(self, pairs: Pairs, phase: str, leg: str = "", candidate: Pair = ("", "")) -> float:
        """Evaluate ``pairs`` once, record it and tell the observer; its reward."""
        result = self.evaluate(pairs)
        reward = float(result.reward)
        key = _key(pairs)
        self.seen.setdefault(key, []).append(reward)
        self.gaits[key] = dict(pairs)
        mean = self.mean(key)
        improved = mean > self.best_reward
        if improved:
            self.best_reward, self.best_pairs = mean, dict(pairs)
        if self.observer is not None:
            top = self.shown()
            self.observer(
                SearchEvent(
                    round=0, index=self.count, number=self.count, total=self.budget, leg=leg,
                    candidate=candidate, pairs=dict(pairs), result=result,
                    best_reward=self.mean(top), best_pairs=dict(self.gaits[top]),
                    improved=improved, phase=phase, best_spread=_spread(self.seen[top]),
                    best_count=len(self.seen[top]),
                )
            )  # fmt: skip
        self.count += 1
        return reward


class _Current:
    """The gait the refinement holds: one primitive per leg step, changed one at a time."""

    def __init__(self, pairs: Mapping[str, Pair]) -> None:
        self.choices = {leg: [str(a), str(b)] for leg, (a, b) in pairs.items()}

    def gait(self) -> Pairs:
        return {leg: (v[0], v[1]) for leg, v in self.choices.items()}

    def with_choice(self, leg: str, step: int, name: str) -> Pairs:
        """The gait with ``leg``'s ``step`` set to primitive ``name``."""
        gait = self.gait()
        pair = list(gait[leg])
        pair[step] = name
        gait[leg] = (pair[0], pair[1])
        return gait


class ModelSearch:
    """The model search (the module docstring), in its parts: :meth:`explore` (the model's
    proposals for half the budget), :meth:`anchor` (the refinement's start: the best gait by
    mean measured twice), :meth:`refine` (the sweeps, until settled or the budget is spent)
    and :meth:`result`."""

    def __init__(
        self,
        evaluate: Evaluate,
        primitives: Sequence[str],
        start: Mapping[str, Pair],
        legs: Sequence[str],
        *,
        budget: int,
        seed: int = 0,
        observer: Observer | None = None,
        hints: Sequence[Mapping[str, Pair]] = (),
    ) -> None:
        self.primitives = list(primitives)
        self.start = {leg: (str(p[0]), str(p[1])) for leg, p in start.items()}
        self.legs = list(legs)
        self.budget = budget
        self.proposals = Proposals(primitives, legs, seed, (start, *hints))
        self.measured = Measurements(evaluate, budget, start, observer)
        self.start_reward: float | None = None

    def run(self) -> SearchResult:
        self.explore()
        return self.result(self.refine(self.anchor()))

    def explore(self) -> None:
        """The model proposes each gait from every evaluation so far, for half the budget
        (the start gait and the hints first)."""
        m = self.measured
        until = explored(self.budget)
        while m.count < until:
            trial, pairs = self.proposals.ask()
            reward = m.measure(pairs, EXPLORE)
            if m.count == 1:
                self.start_reward = reward
            self.proposals.tell(trial, reward)

    def anchor(self) -> _Current:
        """The refinement's start: the best gait by mean is measured again until it has been
        measured twice (a gait measured once at its luckiest does not become the starting
        point); the best such gait."""
        m = self.measured
        while m.left:
            top = m.best_by_mean()
            if len(m.seen[top]) >= TWICE:
                break
            m.measure(m.gaits[top], REFINE)
        start_at = m.anchor()
        if start_at is not None:
            m.best_pairs = dict(m.gaits[start_at])
        return _Current(m.best_pairs)

    def refine(self, current: _Current) -> Pairs:
        """Sweep one leg's step at a time over the primitives, in a new leg order each pass,
        until a pass settles (measures no new gait and changes nothing) or the budget is
        spent; the gait it ends on (the anchor, when its mean beats it)."""
        m = self.measured
        sweeps = 0
        while m.left:
            seen_before, moved = len(m.seen), False
            for leg in REFINE_ORDERS[sweeps % len(REFINE_ORDERS)](list(self.legs)):
                for step in (0, 1):
                    # Back to the best gait measured twice when it beats the current one
                    # (whose mean fell as it was measured again).
                    back = m.back_to(current.gait())
                    if back is not None:
                        current = _Current(back)
                        moved = True
                    moved = self.sweep(current, leg, step) or moved
            sweeps += 1
            if not moved and len(m.seen) == seen_before:
                # The pass (every step's current choice measured again: a pass the budget cut
                # short ends the search anyway) measured no new gait and never moved the
                # gait: every next pass would only measure the current gait again.
                break
        chosen = current.gait()
        # As a next sweep would: when the budget ends in the last step of a pass just after
        # the current gait's mean fell, the result is the best gait measured twice.
        back = m.back_to(chosen)
        return dict(back) if back is not None else chosen

    def sweep(self, current: _Current, leg: str, step: int) -> bool:
        """Try the primitives for ``leg``'s ``step`` (the current one measured again, first:
        a sweep the budget cuts short still holds it; a gait measured before judged by its
        mean); the sweep's best replaces the current choice only once a second measurement
        confirms that its mean beats the current gait's. Whether the choice changed."""
        m = self.measured
        tried: list[tuple[float, str]] = []
        here = current.choices[leg][step]
        for name in [here, *(n for n in self.primitives if n != here)]:
            if not m.left:
                break
            trial = current.with_choice(leg, step, name)
            if name != here and m.times(trial):
                tried.append((m.mean_of(trial), name))  # measured before: its mean
                continue
            tried.append((m.measure(trial, REFINE, leg, trial[leg]), name))
        if not tried:
            return False
        winner = max(tried, key=lambda t: t[0])[1]  # a tie keeps the current choice
        if winner != here:
            # One lucky measurement does not move the gait: the winner is measured once more
            # and replaces the current choice only if its mean beats the current gait's
            # (each over all its measurements so far). With no evaluation left to confirm
            # it, the current choice stays.
            challenger = current.with_choice(leg, step, winner)
            if m.left:
                m.measure(challenger, REFINE, leg, challenger[leg])
            twice = m.times(challenger) >= TWICE
            if not twice or m.mean_of(challenger) <= m.mean_of(
                current.with_choice(leg, step, here)
            ):
                winner = here
        current.choices[leg][step] = winner
        return winner != here

    def result(self, chosen: Pairs) -> SearchResult:
        m = self.measured
        return SearchResult(
            (
                RoundResult(
                    start=dict(self.start),
                    pairs=chosen,
                    reward=statistics.fmean(m.seen.get(_key(chosen), [m.best_reward])),
                    start_reward=self.start_reward,
                    evaluations=m.count,
                ),
            )
        )


def model_search(
    evaluate: Evaluate,
    primitives: Sequence[str],
    start: Mapping[str, Pair],
    legs: Sequence[str],
    *,
    budget: int,
    seed: int = 0,
    observer: Observer | None = None,
    hints: Sequence[Mapping[str, Pair]] = (),
) -> SearchResult:
    """The model search (see the module docstring and :class:`ModelSearch`): at most
    ``budget`` evaluations, the start gait first (a refinement's own gait; a new search's
    all-neutral gait costs one), then each of ``hints`` not yet queued."""
    return ModelSearch(
        evaluate, primitives, start, legs, budget=budget, seed=seed, observer=observer,
        hints=hints,
    ).run()  # fmt: skip


def restarted_search(
    evaluate: Evaluate,
    primitives: Sequence[str],
    start: Mapping[str, Pair],
    legs: Sequence[str],
    *,
    budget: int,
    attempts: int,
    seed: int = 0,
    observer: Observer | None = None,
    hints: Sequence[Mapping[str, Pair]] = (),
) -> SearchResult:
    """``attempts`` independent :func:`model_search` runs in ``budget`` evaluations, then a
    race between their results (one attempt: :func:`model_search` itself); see
    :class:`RestartedSearch`. At most one attempt per ``MIN_ATTEMPT`` evaluations."""
    attempts = min(attempts, budget // MIN_ATTEMPT)
    if attempts <= 1:
        return model_search(
            evaluate, primitives, start, legs, budget=budget, seed=seed, observer=observer,
            hints=hints,
        )  # fmt: skip
    return RestartedSearch(
        evaluate, primitives, start, legs, budget=budget, attempts=attempts, seed=seed,
        observer=observer, hints=hints,
    ).run()  # fmt: skip


class RestartedSearch:
    """Independent model searches (:meth:`attempt`) and a race between their results
    (:meth:`race`).

    A search's misses are mostly a good gait measured once at a bad moment (the gait before
    still in the feet, the table's friction drifting over seconds) and left for a worse one;
    a second search with its own model and seed misses elsewhere, so the better of two
    results is what twice the robot time buys (docs/search.md, *Restarts*). Their means are
    measured minutes apart and cannot be compared as they are, so the results race: each in
    turn, ``RACE_BLOCKS`` blocks of ``RACE_BLOCK`` evaluations, the last of each block
    scored; the best mean of the scored ones wins (ties: the earlier attempt) and is the
    result's reward. The race's evaluations are kept back from the attempts; an attempt
    that settles early leaves its robot time to the attempts after it; results that are the
    same gait need no race. Attempt ``k`` (0-based) reports round ``k``, the race round
    ``attempts``."""

    def __init__(
        self,
        evaluate: Evaluate,
        primitives: Sequence[str],
        start: Mapping[str, Pair],
        legs: Sequence[str],
        *,
        budget: int,
        attempts: int,
        seed: int = 0,
        observer: Observer | None = None,
        hints: Sequence[Mapping[str, Pair]] = (),
    ) -> None:
        self.evaluate = evaluate
        self.primitives, self.start, self.legs = primitives, start, legs
        self.budget, self.attempts, self.seed = budget, attempts, seed
        self.observer, self.hints = observer, hints
        self.rewards: dict[str, list[float]] = {}  # every measurement of each gait, over attempts
        self.spent = 0
        self.leader: _Standing | None = None  # the best attempt's result so far, by its own mean
        self.results: list[RoundResult] = []

    def run(self) -> SearchResult:
        for k in range(self.attempts):
            self.attempt(k)
        distinct = list({_key(r.pairs): r.pairs for r in self.results}.values())  # attempt order
        before = self.spent
        chosen, scored = self.race(distinct)
        first = self.results[0]
        # Each attempt a round, then the race (the result; round `attempts` of the events): it
        # starts from the attempts' results, so it has no start gait's reward of its own.
        race = RoundResult(
            start=first.start,
            pairs=dict(chosen),
            # the race's scored mean when it raced (the measurements that chose it), else the
            # mean of all its measurements
            reward=statistics.fmean(scored or self.rewards.get(_key(chosen), [first.reward])),
            start_reward=None,
            evaluations=self.spent - before,
        )
        return SearchResult((*self.results, race))

    def counted(self, pairs: Mapping[str, Pair]) -> Scored:
        result = self.evaluate(pairs)
        self.rewards.setdefault(_key(pairs), []).append(float(result.reward))
        self.spent += 1
        return result

    def attempt(self, k: int) -> None:
        """Attempt ``k``: a model search with its own seed in its share of what is left (the
        race's evaluations kept back), its events numbered on and showing the best attempt's
        result when that is better."""
        reserve = RACE_BLOCKS * RACE_BLOCK * self.attempts
        share = max(1, (self.budget - reserve - self.spent) // (self.attempts - k))
        found = model_search(
            self.counted, self.primitives, self.start, self.legs, budget=share,
            seed=self.seed + ATTEMPT_SEED_STEP * k, observer=self.relay(k, self.spent),
            hints=self.hints,
        ).rounds[0]  # fmt: skip
        self.results.append(found)
        own = _standing(found.pairs, self.rewards.get(_key(found.pairs), [found.reward]))
        if self.leader is None or own[0] > self.leader[0]:
            self.leader = own

    def relay(self, round_: int, offset: int) -> Observer:
        def observe(event: SearchEvent) -> None:
            if self.observer is None:
                return
            best = (event.best_reward, event.best_pairs, event.best_spread, event.best_count)
            if self.leader is not None and self.leader[0] > event.best_reward:
                best = self.leader
            self.observer(
                dataclasses.replace(
                    event, round=round_, index=event.number, number=offset + event.number,
                    total=self.budget, best_reward=best[0], best_pairs=dict(best[1]),
                    best_spread=best[2], best_count=best[3],
                )
            )  # fmt: skip

        return observe

    def race(self, distinct: list[Pairs]) -> tuple[Pairs, list[float]]:
        """The winner of the race between the ``distinct`` results and its scored rewards
        (one distinct result: no race, and none)."""
        race: dict[str, list[float]] = {_key(d): [] for d in distinct}

        def race_leader(fallback: Pairs) -> Pairs:
            """The result with the best mean of its scored race evaluations so far."""
            ahead = [d for d in distinct if race[_key(d)]]
            return max(ahead, key=lambda d: statistics.fmean(race[_key(d)])) if ahead else fallback

        index = 0
        for _ in range(RACE_BLOCKS if len(distinct) > 1 else 0):
            for gait in distinct:
                for i in range(RACE_BLOCK):
                    if self.spent >= self.budget:
                        break
                    result = self.counted(gait)
                    if i == RACE_BLOCK - 1:  # the feet have settled into the gait: scored
                        race[_key(gait)].append(float(result.reward))
                    if self.observer is not None:
                        # the best so far: the race's leader by its scored evaluations, and
                        # until one is scored the best attempt's result by its own mean
                        top = race_leader(gait)
                        best = (
                            _standing(top, race[_key(top)]) if any(race.values()) else self.leader
                        )
                        assert best is not None  # an attempt ran
                        self.observer(
                            SearchEvent(
                                round=self.attempts, index=index, number=self.spent - 1,
                                total=self.budget, leg="", candidate=("", ""), pairs=dict(gait),
                                result=result, best_reward=best[0], best_pairs=dict(best[1]),
                                improved=False, phase=RACE, best_spread=best[2],
                                best_count=best[3],
                            )
                        )  # fmt: skip
                    index += 1
        chosen = race_leader(distinct[0])  # one distinct result: no race
        return chosen, race[_key(chosen)]
