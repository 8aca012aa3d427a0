"""Algorithm 1 as a pure function, against deterministic synthetic evaluators."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import pytest

from hsagait.errors import SearchError
from hsagait.gait import Pair
from hsagait.search import SearchEvent, candidate_order, search, tree_search

P = ("neutral", "extend", "contract", "tilt_front", "tilt_back", "tilt_left", "tilt_right")
LEGS = ("A", "B", "C", "D")
NEUTRAL: Pair = ("neutral", "neutral")
START = {leg: NEUTRAL for leg in LEGS}
TARGET = {
    "A": ("extend", "tilt_front"),
    "B": ("contract", "tilt_back"),
    "C": ("tilt_left", "neutral"),
    "D": ("tilt_right", "extend"),
}


@dataclass(frozen=True)
class Score:
    reward: float


class Recorder:
    """Synthetic evaluator: reward = f(gait, call number); records every call."""

    def __init__(self, f) -> None:  # type: ignore[no-untyped-def]
        self.f = f
        self.calls: list[dict[str, Pair]] = []

    def __call__(self, pairs: Mapping[str, Pair]) -> Score:
        self.calls.append(dict(pairs))
        return Score(self.f(dict(pairs), len(self.calls) - 1))


def hits(pairs: dict[str, Pair]) -> float:
    """1 per leg at its target pair, a small penalty per leg at any other non-neutral pair."""
    return sum(
        1.0 if pairs[leg] == TARGET[leg] else (0.0 if pairs[leg] == NEUTRAL else -0.001)
        for leg in LEGS
    )


def test_primitive_set_is_the_configs(config) -> None:  # type: ignore[no-untyped-def]
    assert config.primitive_names == P


def test_196_candidates_in_order_and_the_known_final_gait() -> None:
    ev = Recorder(lambda pairs, n: hits(pairs))
    result = tree_search(ev, P, START, LEGS)
    # The 196 gaits, written out independently of the implementation.
    expected = []
    fixed = dict(START)
    for leg in LEGS:
        for a in P:
            for b in P:
                expected.append({**fixed, leg: (a, b)})
        fixed[leg] = TARGET[leg]
    assert len(ev.calls) == 196 == result.evaluations
    assert ev.calls == expected
    assert result.pairs == TARGET
    assert result.reward == 4.0
    assert result.start_reward == 0.0  # the all-neutral gait is leg A's first candidate
    assert [(leg, pair) for leg, pair in candidate_order(P, LEGS)] == [
        (leg, (a, b)) for leg in LEGS for a in P for b in P
    ]


def test_observer_sees_every_evaluation_with_the_best_so_far() -> None:
    events: list[SearchEvent] = []
    tree_search(Recorder(lambda p, n: hits(p)), P, START, LEGS, observer=events.append)
    assert [e.number for e in events] == list(range(196))
    assert all(e.total == 196 for e in events)
    improved = [e.number for e in events if e.improved]
    # -inf -> neutral gait (0), then the target pair of each leg.
    target_index = {
        leg: 49 * k + 7 * P.index(TARGET[leg][0]) + P.index(TARGET[leg][1])
        for k, leg in enumerate(LEGS)
    }
    assert improved == [0, *target_index.values()]
    assert events[-1].best_pairs == TARGET and events[-1].best_reward == 4.0
    e = events[target_index["B"]]
    assert e.leg == "B" and e.candidate == TARGET["B"] and e.pairs["A"] == TARGET["A"]


def test_ties_keep_the_first_candidate() -> None:
    # Every gait scores the same: only the very first beats -inf, so the result is the start.
    result = tree_search(Recorder(lambda p, n: 1.0), P, START, LEGS)
    assert result.pairs == START


def test_a_leg_keeps_its_previous_pair_when_nothing_beats_r_best() -> None:
    """R_best is carried across legs: a lucky leg-B evaluation (a noise spike) sets a bar
    that no leg-C candidate reaches, so leg C keeps its previous pair (neutral) although its
    target pair beats C's other candidates — exactly Algorithm 1's behaviour."""
    spike_at = 49 + 10  # leg B, candidate (extend, contract)
    spike_pair = (P[10 // 7], P[10 % 7])

    def noisy(pairs: dict[str, Pair], n: int) -> float:
        return hits(pairs) + (5.0 if n == spike_at else 0.0)

    ev = Recorder(noisy)
    result = tree_search(ev, P, START, LEGS)
    assert result.pairs == {"A": TARGET["A"], "B": spike_pair, "C": NEUTRAL, "D": NEUTRAL}
    assert result.reward == pytest.approx(1.0 - 0.001 + 5.0)
    # Leg C was evaluated in the context of B = spike pair, and its target did score best
    # among leg C's candidates — but below R_best.
    leg_c = ev.calls[98:147]
    c_rewards = [hits(p) for p in leg_c]
    assert leg_c[c_rewards.index(max(c_rewards))]["C"] == TARGET["C"]
    assert max(c_rewards) < result.reward
    # And after leg C, G_current went back to G_best: leg D's candidates carry C = neutral.
    assert all(p["C"] == NEUTRAL and p["B"] == spike_pair for p in ev.calls[147:])


def test_refinement_starts_from_the_given_gait() -> None:
    start = {"A": ("tilt_back", "tilt_back"), "B": TARGET["B"], "C": NEUTRAL, "D": NEUTRAL}
    ev = Recorder(lambda p, n: hits(p))
    result = tree_search(ev, P, start, LEGS)
    assert ev.calls[0] == {**start, "A": NEUTRAL}
    assert all(c["B"] == TARGET["B"] for c in ev.calls[:49])
    assert result.pairs == TARGET
    # The start gait itself is leg A's candidate (tilt_back, tilt_back): its reward is "before".
    assert result.start_reward == hits(start)


def test_rounds_chain_and_reset_r_best() -> None:
    """Round 2 starts from round 1's gait with R_best = -inf: a drop in every reward (wear)
    must not freeze the search at round 1's bar."""

    def worn(pairs: dict[str, Pair], n: int) -> float:
        return hits(pairs) - (10.0 if n >= 196 else 0.0)

    halfway = {**START, "A": TARGET["A"]}
    ev = Recorder(worn)
    rounds: list[int] = []
    result = search(ev, P, halfway, LEGS, rounds=2, on_round=lambda e: rounds.append(e.round))
    assert rounds == [0, 1]
    assert len(ev.calls) == 392 and result.evaluations == 392
    first, second = result.rounds
    assert first.start == halfway and first.pairs == TARGET and first.reward == 4.0
    assert second.start == TARGET and second.pairs == TARGET
    assert second.reward == 4.0 - 10.0  # measured in round 2, not round 1's bar
    assert second.start_reward == 4.0 - 10.0
    assert ev.calls[196] == {**TARGET, "A": NEUTRAL}


def test_event_numbering_spans_rounds() -> None:
    events: list[SearchEvent] = []
    search(Recorder(lambda p, n: hits(p)), P, START, LEGS, rounds=2, observer=events.append)
    assert [e.number for e in events] == list(range(392))
    assert [e.round for e in events[195:197]] == [0, 1]
    assert events[196].index == 0 and events[196].total == 392


def test_nan_reward_never_wins() -> None:
    result = tree_search(Recorder(lambda p, n: math.nan if n else 0.0), P, START, LEGS)
    assert result.pairs == START and result.reward == 0.0


def test_bad_arguments_are_refused() -> None:
    ev = Recorder(lambda p, n: 0.0)
    with pytest.raises(SearchError, match="rounds"):
        search(ev, P, START, LEGS, rounds=0)
    with pytest.raises(SearchError, match="no pair for leg 'D'"):
        tree_search(ev, P, {"A": NEUTRAL, "B": NEUTRAL, "C": NEUTRAL}, LEGS)
    with pytest.raises(SearchError, match="distinct"):
        tree_search(ev, ("neutral", "neutral"), START, LEGS)
