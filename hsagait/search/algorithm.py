"""Algorithm 1 of the paper (tree search over primitive pairs) and refinement, as pure functions.

The search knows nothing of robots, logs or screens: it calls ``evaluate(pairs)`` for each
candidate gait and reads ``result.reward``; everything else (playing on a rig, the search
log, the progress display, resuming) observes it through an :data:`Observer` or wraps the
``evaluate`` callable.

Algorithm 1, exactly::

    G_current <- start (all-neutral for a new search); G_best <- G_current; R_best <- -inf
    for L in legs (A, B, C, D):
        for p_a in P: for p_b in P:          # 49 ordered pairs, P in config order
            G_current[L] = (p_a, p_b)
            R = evaluate(G_current)
            if R > R_best: R_best, G_best = R, copy(G_current)     # strict
        G_current <- G_best

R_best is kept across legs, so a leg keeps its previous pair when none of its 49 candidates
beats the best reward found so far. Each refinement round runs the same loop from the
previous round's result with R_best reset to -inf (as Algorithm 1 starts); the start gait
itself is then the candidate of leg A whose pair equals the start's pair for A, which gives
each round's "reward before" without an extra evaluation.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Protocol

from hsagait.errors import SearchError, check_whole
from hsagait.gait import Pair

Pairs = dict[str, Pair]


class Scored(Protocol):
    """What ``evaluate`` returns: anything with a reward."""

    @property
    def reward(self) -> float: ...


Evaluate = Callable[[Mapping[str, Pair]], Scored]


@dataclass(frozen=True)
class SearchEvent:
    """One finished evaluation, as the observer sees it."""

    round: int  # 0-based refinement round
    index: int  # 0-based evaluation within the round
    number: int  # 0-based evaluation over the whole search
    total: int  # evaluations in the whole search
    leg: str
    candidate: Pair
    pairs: Pairs  # the full gait that was evaluated
    result: Scored
    best_reward: float
    best_pairs: Pairs
    improved: bool
    phase: str = "tree"  # Algorithm 1's tree search; other methods name their own phases
    # The model method's best gait is a mean: its sample standard deviation and measurements
    best_spread: float | None = None
    best_count: int = 1


@dataclass(frozen=True)
class RoundEvent:
    """A finished round."""

    round: int
    result: RoundResult


Observer = Callable[[SearchEvent], None]
RoundObserver = Callable[[RoundEvent], None]


@dataclass(frozen=True)
class RoundResult:
    """One run of Algorithm 1."""

    start: Pairs
    pairs: Pairs
    reward: float
    start_reward: float | None  # the start gait's reward measured in this round
    evaluations: int


@dataclass(frozen=True)
class SearchResult:
    """All rounds; the result is the last round's."""

    rounds: tuple[RoundResult, ...] = field(default_factory=tuple)

    @property
    def pairs(self) -> Pairs:
        return dict(self.rounds[-1].pairs)

    @property
    def reward(self) -> float:
        return self.rounds[-1].reward

    @property
    def evaluations(self) -> int:
        return sum(r.evaluations for r in self.rounds)


def evaluations_per_round(primitives: Sequence[str], legs: Sequence[str]) -> int:
    """N_evals = N_legs · N_primitives² (196 for 4 legs and 7 primitives)."""
    return len(legs) * len(primitives) ** 2


def candidate_order(primitives: Sequence[str], legs: Sequence[str]) -> Iterator[tuple[str, Pair]]:
    """(leg, (p_a, p_b)) in the order Algorithm 1 tries them: legs in order, p_a outer."""
    for leg in legs:
        for a in primitives:
            for b in primitives:
                yield leg, (a, b)


def _check(primitives: Sequence[str], start: Mapping[str, Pair], legs: Sequence[str]) -> None:
    if not primitives or len(set(primitives)) != len(primitives):
        raise SearchError(f"primitive set must be non-empty and distinct, got {list(primitives)}")
    if not legs or len(set(legs)) != len(legs):
        raise SearchError(f"leg order must be non-empty and distinct, got {list(legs)}")
    for leg in legs:
        if leg not in start:
            raise SearchError(f"start gait has no pair for leg '{leg}'")


def tree_search(
    evaluate: Evaluate,
    primitives: Sequence[str],
    start: Mapping[str, Pair],
    legs: Sequence[str],
    *,
    observer: Observer | None = None,
    round_index: int = 0,
    first_number: int = 0,
    total: int | None = None,
) -> RoundResult:
    """One run of Algorithm 1 from ``start`` (see the module docstring)."""
    _check(primitives, start, legs)
    current: Pairs = {leg: (str(p[0]), str(p[1])) for leg, p in start.items()}
    start_pairs = dict(current)
    best: Pairs = dict(current)
    best_reward = -math.inf
    start_reward: float | None = None
    per_round = evaluations_per_round(primitives, legs)
    total = per_round if total is None else total
    index = 0
    leg_now: str | None = None
    for leg, pair in candidate_order(primitives, legs):
        if leg != leg_now:  # each leg starts from the best gait so far
            current, leg_now = dict(best), leg
        current[leg] = pair
        evaluated = dict(current)
        result = evaluate(evaluated)
        reward = float(result.reward)
        if start_reward is None and evaluated == start_pairs:
            start_reward = reward
        improved = reward > best_reward
        if improved:
            best_reward = reward
            best = dict(current)
        if observer is not None:
            observer(
                SearchEvent(
                    round=round_index,
                    index=index,
                    number=first_number + index,
                    total=total,
                    leg=leg,
                    candidate=pair,
                    pairs=evaluated,
                    result=result,
                    best_reward=best_reward,
                    best_pairs=dict(best),
                    improved=improved,
                )
            )
        index += 1
    return RoundResult(
        start=start_pairs,
        pairs=dict(best),
        reward=best_reward,
        start_reward=start_reward,
        evaluations=index,
    )


def search(
    evaluate: Evaluate,
    primitives: Sequence[str],
    start: Mapping[str, Pair],
    legs: Sequence[str],
    *,
    rounds: int = 1,
    observer: Observer | None = None,
    on_round: RoundObserver | None = None,
) -> SearchResult:
    """``rounds`` chained runs of Algorithm 1, each starting from the previous result."""
    check_whole("rounds", rounds, SearchError)
    per_round = evaluations_per_round(primitives, legs)
    done: list[RoundResult] = []
    current: Mapping[str, Pair] = start
    for r in range(rounds):
        result = tree_search(
            evaluate,
            primitives,
            current,
            legs,
            observer=observer,
            round_index=r,
            first_number=r * per_round,
            total=rounds * per_round,
        )
        done.append(result)
        if on_round is not None:
            on_round(RoundEvent(r, result))
        current = result.pairs
    return SearchResult(tuple(done))
