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
  It *settles* (the ``settled`` rule, the default): a pass over every leg step that
  measures no gait for the first time and changes nothing ends the search before the
  budget, since every next pass would only measure the current gait again (the robot time
  left is the lab's; docs/search.md).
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

A new method plugs in here: a name in ``METHODS``, a function with :func:`model_search`'s
signature, a branch in :func:`run_method`, and its settings in :class:`MethodSettings`.
"""

from __future__ import annotations

import dataclasses
import json
import math
import statistics
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from hsagait.errors import SearchError, check_whole, choices, did_you_mean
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

Pairs = dict[str, Pair]
PAPER, MODEL = "paper", "model"
METHODS = (MODEL, PAPER)
DEFAULT_METHOD = MODEL
# The model search: random gaits first (the model's start), then the model's proposals for
# EXPLORE_SHARE of the budget; the rest refines the best gait one leg step at a time.
STARTUP = 20
EXPLORE_SHARE = 0.5
EXPLORE, REFINE = "explore", "refine"
# Refinement sweep rules (see model_search): logs keep the rule they started with.
SETTLED, ANCHORED, CONFIRMED, SINGLE = "settled", "anchored", "confirmed", "single"
SWEEPS = (SETTLED, ANCHORED, CONFIRMED, SINGLE)
DEFAULT_SWEEP = SETTLED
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
REFINE_ORDERS = (  # the leg order of each refinement sweep, in turn
    lambda legs: legs,
    lambda legs: legs[::-1],
    lambda legs: [legs[1], legs[0], legs[3], legs[2]] if len(legs) == 4 else legs,
    lambda legs: [legs[2], legs[3], legs[0], legs[1]] if len(legs) == 4 else legs[::-1],
)


@dataclass(frozen=True)
class MethodSettings:
    """Which method and its settings (all stored in the search log's header)."""

    name: str = DEFAULT_METHOD
    seed: int = 0  # the model's random choices (a search replays exactly from its log)
    budget: int | None = None  # evaluations in all; None: rounds x Algorithm 1's per round
    hints: tuple[Pairs, ...] = ()  # gaits the model measures first, after the start gait
    sweep: str = DEFAULT_SWEEP  # the refinement's sweep rule (SWEEPS; older logs: their own)
    restart: bool = True  # independent attempts and a race at >= 2 rounds (older logs: off)

    def check(self) -> None:
        if self.name not in METHODS:
            raise SearchError(
                f"{{method}}: unknown method '{self.name}'{did_you_mean(self.name, METHODS)}; "
                f"allowed: {choices(METHODS)}",
                fields=("method",),
            )
        if self.budget is not None:
            check_whole("budget", self.budget, SearchError)
            if self.name == PAPER:
                raise SearchError(
                    "{budget}: the paper's method runs whole rounds of Algorithm 1 (196 "
                    "evaluations each); give {rounds} instead, or {method} model",
                    fields=("budget", "rounds", "method"),
                )
        if self.hints and self.name == PAPER:
            raise SearchError(
                "{hint}: the paper's method (Algorithm 1) starts from its start gait only; "
                "use {method} model, or refine the gait",
                fields=("hint", "method"),
            )
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise SearchError(
                f"{{method_seed}}: value {self.seed!r} must be a whole number >= 0",
                fields=("method_seed",),
            )

    def evaluations(self, primitives: Sequence[str], legs: Sequence[str], rounds: int) -> int:
        """The search's evaluations: the budget, or ``rounds`` rounds of Algorithm 1."""
        if self.budget is not None:
            return self.budget
        return rounds * evaluations_per_round(primitives, legs)

    def attempts(self, primitives: Sequence[str], legs: Sequence[str], budget: int) -> int:
        """The model's independent attempts in ``budget`` evaluations: one per whole round of
        Algorithm 1 with ``restart`` (one below two rounds), else one."""
        per_round = evaluations_per_round(primitives, legs)
        if self.name == PAPER or not self.restart or per_round < MIN_ATTEMPT:
            return 1
        return max(1, budget // per_round)


def run_method(
    settings: MethodSettings,
    evaluate: Evaluate,
    primitives: Sequence[str],
    start: Mapping[str, Pair],
    legs: Sequence[str],
    *,
    rounds: int = 1,
    observer: Observer | None = None,
    on_round: RoundObserver | None = None,
) -> SearchResult:
    """Run the method ``settings`` names."""
    settings.check()
    if settings.name == PAPER:
        return search(
            evaluate, primitives, start, legs, rounds=rounds, observer=observer, on_round=on_round
        )
    budget = settings.evaluations(primitives, legs, rounds)
    result = restarted_search(
        evaluate,
        primitives,
        start,
        legs,
        budget=budget,
        attempts=settings.attempts(primitives, legs, budget),
        seed=settings.seed,
        observer=observer,
        hints=settings.hints,
        sweep=settings.sweep,
    )
    if on_round is not None:
        on_round(RoundEvent(0, result.rounds[0]))
    return result


@dataclass
class _Best:
    """The best gait so far by mean reward."""

    reward: float
    pairs: Pairs


def _key(pairs: Mapping[str, Pair]) -> str:
    return json.dumps({leg: list(pair) for leg, pair in pairs.items()}, sort_keys=True)


def _spread(rewards: Sequence[float]) -> float | None:
    """The sample standard deviation of a gait's rewards (None for one measurement)."""
    return statistics.stdev(rewards) if len(rewards) > 1 else None


# A gait as the progress shows the best: its mean reward, pairs, spread and measurements.
_Standing = tuple[float, Pairs, float | None, int]


def _standing(pairs: Pairs, rewards: Sequence[float]) -> _Standing:
    return statistics.fmean(rewards), pairs, _spread(rewards), len(rewards)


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
    sweep: str = DEFAULT_SWEEP,
) -> SearchResult:
    """The model search (see the module docstring): at most ``budget`` evaluations, the start
    gait first (a refinement's own gait; a new search's all-neutral gait costs one), then
    each of ``hints`` not yet queued. ``sweep``: the refinement's rule, ``settled`` (the
    module docstring), ``anchored`` (the same without the settled stop: it spends the whole
    budget; the rule of logs written on 2026-12-21), ``confirmed`` (without the anchor: logs
    of 2026-12-18 to 2026-12-21) or ``single`` (each candidate measured once, the largest
    taken: the logs before ``confirmed``); a log resumes with its own."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # multivariate TPE is marked experimental
        sampler = optuna.samplers.TPESampler(seed=seed, n_startup_trials=STARTUP, multivariate=True)
    study = optuna.create_study(direction="maximize", sampler=sampler)
    names = list(primitives)
    queued: list[dict[str, str]] = []
    for gait in (start, *hints):
        params = {f"{leg}{k}": str(gait[leg][k]) for leg in legs for k in (0, 1)}
        if params not in queued:
            queued.append(params)
            study.enqueue_trial(params)
    explore_until = max(1, round(EXPLORE_SHARE * budget))
    seen: dict[str, list[float]] = {}
    gaits: dict[str, Pairs] = {}
    best = _Best(-math.inf, {leg: (str(p[0]), str(p[1])) for leg, p in start.items()})
    start_reward: float | None = None
    count = [0]

    def average(key: str) -> float:
        """The mean reward of the gait with key ``key``, over all its measurements."""
        return statistics.fmean(seen[key])

    def anchor() -> str | None:
        """The gait with the best mean among those measured at least twice."""
        twice = [key for key, rewards in seen.items() if len(rewards) >= TWICE]
        return max(twice, key=average) if twice else None

    def back_to(key: str) -> str | None:
        """The anchor, when its mean beats that of the gait with key ``key`` (measured)."""
        back = anchor()
        if back is not None and key in seen and average(back) > average(key):
            return back
        return None

    def shown() -> str:
        """The best gait so far, as reported: the best measured twice (the anchored rule's
        own), else the best single measurement; its mean, not a stale maximum."""
        return anchor() or max(seen, key=average)

    def evaluate_and_report(pairs: Pairs, phase: str, leg: str, candidate: Pair) -> float:
        result = evaluate(pairs)
        reward = float(result.reward)
        key = _key(pairs)
        seen.setdefault(key, []).append(reward)
        gaits[key] = dict(pairs)
        mean = statistics.fmean(seen[key])
        improved = mean > best.reward
        if improved:
            best.reward, best.pairs = mean, dict(pairs)
        if observer is not None:
            top = shown()
            observer(
                SearchEvent(
                    round=0,
                    index=count[0],
                    number=count[0],
                    total=budget,
                    leg=leg,
                    candidate=candidate,
                    pairs=dict(pairs),
                    result=result,
                    best_reward=average(top),
                    best_pairs=dict(gaits[top]),
                    improved=improved,
                    phase=phase,
                    best_spread=_spread(seen[top]),
                    best_count=len(seen[top]),
                )
            )
        count[0] += 1
        return reward

    # 1. Explore: the model (TPE) proposes each gait from every evaluation so far.
    while count[0] < min(explore_until, budget):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            trial = study.ask()
        pairs = {
            leg: (
                str(trial.suggest_categorical(f"{leg}0", names)),
                str(trial.suggest_categorical(f"{leg}1", names)),
            )
            for leg in legs
        }
        reward = evaluate_and_report(pairs, EXPLORE, "", ("", ""))
        if count[0] == 1:
            start_reward = reward
        study.tell(trial, reward)
    # 2. Refine: from the best gait by mean, sweep one leg's step at a time over the seven
    # primitives (the current one measured again, first; with the confirmed rule a gait
    # measured before is judged by its mean) and keep the best of the sweep once a second
    # measurement confirms it, in a new leg order each sweep, until the budget is spent.
    anchored = sweep in (SETTLED, ANCHORED)
    if anchored:
        # Start from a gait measured twice: the best by mean is measured again until it is
        # one (a gait measured once at its luckiest does not become the starting point).
        while count[0] < budget:
            top = max(seen, key=average)
            if len(seen[top]) >= TWICE:
                break
            evaluate_and_report(gaits[top], REFINE, "", ("", ""))
        start_at = anchor()
        if start_at is not None:
            best.pairs = dict(gaits[start_at])
    current = {leg: [str(a), str(b)] for leg, (a, b) in best.pairs.items()}

    def current_gait() -> Pairs:
        return {lg: (v[0], v[1]) for lg, v in current.items()}

    def with_choice(leg: str, step: int, name: str) -> Pairs:
        """The current gait with ``leg``'s ``step`` set to primitive ``name``."""
        gait = current_gait()
        pair = list(gait[leg])
        pair[step] = name
        gait[leg] = (pair[0], pair[1])
        return gait

    def mean(gait: Pairs) -> float:
        return average(_key(gait))

    confirmed = sweep in (CONFIRMED, ANCHORED, SETTLED)
    sweeps = 0
    while count[0] < budget:
        seen_before, moved = len(seen), False
        for leg in REFINE_ORDERS[sweeps % len(REFINE_ORDERS)](list(legs)):
            for step in (0, 1):
                if anchored:
                    # Back to the best gait measured twice when it beats the current one (whose
                    # mean fell as it was measured again).
                    back = back_to(_key(current_gait()))
                    if back is not None:
                        current = {lg: [a, b] for lg, (a, b) in gaits[back].items()}
                        moved = True
                tried: list[tuple[float, str]] = []
                # The current choice first: a sweep the budget cuts short then still holds
                # it, so a change is always measured against it (never made blind).
                here = current[leg][step]
                for name in [here, *(n for n in names if n != here)]:
                    if count[0] >= budget:
                        break
                    trial_gait = with_choice(leg, step, name)
                    if confirmed and name != here and _key(trial_gait) in seen:
                        tried.append((mean(trial_gait), name))  # measured before: its mean
                        continue
                    reward = evaluate_and_report(trial_gait, REFINE, leg, trial_gait[leg])
                    tried.append((reward, name))
                if not tried:
                    continue
                # confirmed: a tie keeps the current choice (measured first); single: the
                # older rule's max, ties to the later name
                winner = max(tried, key=lambda t: t[0])[1] if confirmed else max(tried)[1]
                if confirmed and winner != here:
                    # One lucky measurement does not move the gait: the sweep's winner is
                    # measured once more and replaces the current choice only if its mean
                    # beats the current gait's (each over all its measurements so far). With
                    # no evaluation left to confirm it, the current choice stays.
                    challenger = with_choice(leg, step, winner)
                    if count[0] < budget:
                        evaluate_and_report(challenger, REFINE, leg, challenger[leg])
                    twice = len(seen[_key(challenger)]) >= 2
                    if not twice or mean(challenger) <= mean(with_choice(leg, step, here)):
                        winner = here
                moved = moved or winner != here
                current[leg][step] = winner
        sweeps += 1
        if sweep == SETTLED and not moved and len(seen) == seen_before:
            # The pass (every step's current choice measured again: a pass the budget cut
            # short ends the search anyway) measured no new gait and never moved the gait:
            # every next pass would only measure the current gait again.
            break
    chosen = current_gait()
    if anchored:
        # As a next sweep would: when the budget ends in the last step of a pass just after
        # the current gait's mean fell, the result is the best gait measured twice.
        back = back_to(_key(chosen))
        if back is not None:
            chosen = dict(gaits[back])
    return SearchResult(
        (
            RoundResult(
                start={leg: (str(p[0]), str(p[1])) for leg, p in start.items()},
                pairs=chosen,
                reward=statistics.fmean(seen.get(_key(chosen), [best.reward])),
                start_reward=start_reward,
                evaluations=count[0],
            ),
        )
    )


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
    sweep: str = DEFAULT_SWEEP,
) -> SearchResult:
    """``attempts`` independent :func:`model_search` runs in ``budget`` evaluations, then a
    race between their results (one attempt: :func:`model_search` itself).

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
    ``attempts``. At most one attempt per ``MIN_ATTEMPT`` evaluations of ``budget``."""
    attempts = min(attempts, budget // MIN_ATTEMPT)
    if attempts <= 1:
        return model_search(
            evaluate, primitives, start, legs, budget=budget, seed=seed, observer=observer,
            hints=hints, sweep=sweep,
        )  # fmt: skip
    rewards: dict[str, list[float]] = {}  # every measurement of each gait, over attempts
    spent = [0]
    leader: _Standing | None = None  # the best attempt's result so far, by its own mean

    def counted(pairs: Mapping[str, Pair]) -> Scored:
        result = evaluate(pairs)
        rewards.setdefault(_key(pairs), []).append(float(result.reward))
        spent[0] += 1
        return result

    def relay(round_: int, offset: int) -> Observer:
        def observe(event: SearchEvent) -> None:
            if observer is None:
                return
            best = (event.best_reward, event.best_pairs, event.best_spread, event.best_count)
            if leader is not None and leader[0] > event.best_reward:
                best = leader
            observer(
                dataclasses.replace(
                    event, round=round_, index=event.number, number=offset + event.number,
                    total=budget, best_reward=best[0], best_pairs=dict(best[1]),
                    best_spread=best[2], best_count=best[3],
                )
            )  # fmt: skip

        return observe

    reserve = RACE_BLOCKS * RACE_BLOCK * attempts
    results: list[RoundResult] = []
    for k in range(attempts):
        share = max(1, (budget - reserve - spent[0]) // (attempts - k))
        found = model_search(
            counted, primitives, start, legs, budget=share, seed=seed + ATTEMPT_SEED_STEP * k,
            observer=relay(k, spent[0]), hints=hints, sweep=sweep,
        ).rounds[0]  # fmt: skip
        results.append(found)
        own = _standing(found.pairs, rewards.get(_key(found.pairs), [found.reward]))
        if leader is None or own[0] > leader[0]:
            leader = own
    assert leader is not None  # attempts >= 2
    distinct = list({_key(r.pairs): r.pairs for r in results}.values())  # in attempt order
    race: dict[str, list[float]] = {_key(d): [] for d in distinct}

    def race_leader(fallback: Pairs) -> Pairs:
        """The result with the best mean of its scored race evaluations so far."""
        ahead = [d for d in distinct if race[_key(d)]]
        return max(ahead, key=lambda d: statistics.fmean(race[_key(d)])) if ahead else fallback

    index = 0
    for _ in range(RACE_BLOCKS if len(distinct) > 1 else 0):
        for gait in distinct:
            for i in range(RACE_BLOCK):
                if spent[0] >= budget:
                    break
                result = counted(gait)
                if i == RACE_BLOCK - 1:  # the feet have settled into the gait: scored
                    race[_key(gait)].append(float(result.reward))
                if observer is not None:
                    # the best so far: the race's leader by its scored evaluations, and
                    # until one is scored the best attempt's result by its own mean
                    top = race_leader(gait)
                    best = _standing(top, race[_key(top)]) if any(race.values()) else leader
                    observer(
                        SearchEvent(
                            round=attempts, index=index, number=spent[0] - 1, total=budget,
                            leg="", candidate=("", ""), pairs=dict(gait), result=result,
                            best_reward=best[0], best_pairs=dict(best[1]), improved=False,
                            phase=RACE, best_spread=best[2], best_count=best[3],
                        )
                    )  # fmt: skip
                index += 1
    chosen = race_leader(distinct[0])  # one distinct result: no race
    return SearchResult(
        (
            RoundResult(
                start=results[0].start,
                pairs=dict(chosen),
                # the race's scored mean when it raced (the measurements that chose it),
                # else the mean of all its measurements
                reward=statistics.fmean(
                    race[_key(chosen)] or rewards.get(_key(chosen), [results[0].reward])
                ),
                start_reward=results[0].start_reward,
                evaluations=spent[0],
            ),
        )
    )
