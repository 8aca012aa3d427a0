"""Search methods (hsagait.search.methods): the model search's budget, determinism and race,
resume for every method, and the settings a search refuses."""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path
from types import SimpleNamespace

import pytest
from rich.console import Console

from hsagait.cli import common
from hsagait.cli.search_view import summary
from hsagait.errors import HsagaitError, SearchError
from hsagait.factory import rig_identity
from hsagait.gait import load_gait, neutral_pairs
from hsagait.reward import preset
from hsagait.search import SearchPlan, run_search
from hsagait.search.hints import folder_hints
from hsagait.search.log import LogHeader, read_log
from hsagait.search.methods import (
    METHODS,
    MODEL,
    PAPER,
    RACE,
    RACE_BLOCK,
    RACE_BLOCKS,
    attempts,
    model_search,
    restarted_search,
    smallest_budget,
)
from hsagait.search.plan import new_plans, resume_plan
from hsagait.search.settings import RunSettings, SearchSettings, parse_budget
from tests.conftest import SHIPPED
from tests.search_fakes import header_only_log, transition_rig
from tests.test_search_cli import FAST, one_line_error, run


def make_plan(tmp: Path, config, **method) -> SearchPlan:  # type: ignore[no-untyped-def]
    """A plan for the fake robot; ``method``: the method's settings (method, method_seed, ...)."""
    (tmp / "gaits").mkdir(parents=True, exist_ok=True)
    return SearchPlan(
        reward=preset("forward"), cycles=1, step_delay=0.1, settle_time=0.0,
        start=neutral_pairs(config), legs=config.legs, primitives=config.primitive_names,
        out=tmp / "gaits" / "forward.yaml", log=tmp / "logs" / "forward.jsonl",
        **{"measure_cycles": 2, "measure_repeats": 2, **method},
    )  # fmt: skip


def evaluations(log: Path) -> list[dict]:
    return [r for r in map(json.loads, log.read_text().splitlines()) if r["type"] == "evaluation"]


class Scored:
    def __init__(self, reward: float) -> None:
        self.reward = reward


def test_the_model_search_finds_the_optimum_of_a_separable_reward(config) -> None:  # type: ignore[no-untyped-def]
    """A noiseless reward that adds up per leg: the best gait scores 4; one pass of Algorithm
    1 would find it too, the model must come close in the same 196 evaluations."""
    names = config.primitive_names
    best = {"A": ("extend", "contract"), "B": ("tilt_front", "tilt_back"),
            "C": ("contract", "extend"), "D": ("tilt_left", "tilt_right")}  # fmt: skip

    def reward(pairs) -> Scored:  # type: ignore[no-untyped-def]
        score = 0.0
        for leg, (a, b) in pairs.items():
            score += 0.5 * (a == best[leg][0]) + 0.5 * (b == best[leg][1])
            score += 0.1 * (names.index(a) - names.index(b) == 0)
        return Scored(score)

    seen: list[float] = []
    result = model_search(
        reward, names, neutral_pairs(config), config.legs, budget=196, seed=0,
        observer=lambda e: seen.append(e.result.reward),
    )  # fmt: skip
    assert len(seen) == result.evaluations <= 196  # it may settle before the budget
    assert reward(result.pairs).reward >= 3.5  # at least 7 of the 8 choices right
    again = model_search(reward, names, neutral_pairs(config), config.legs, budget=196, seed=0)
    assert again.pairs == result.pairs  # seeded: the same search, evaluation for evaluation


def test_a_settled_search_stops_when_a_pass_only_measures_its_gait_again(config) -> None:  # type: ignore[no-untyped-def]
    """A noiseless reward with one best gait: once a pass over the eight leg steps measures
    no new gait and changes nothing, the search stops (every next pass would measure the
    same gait again)."""
    names = config.primitive_names
    best = {leg: ("extend", "contract") for leg in config.legs}

    def reward(pairs) -> Scored:  # type: ignore[no-untyped-def]
        return Scored(sum(0.5 * (a == best[leg][0]) + 0.5 * (b == best[leg][1])
                          for leg, (a, b) in pairs.items()))  # fmt: skip

    tried: list[dict] = []  # type: ignore[type-arg]
    settled = model_search(
        reward, names, neutral_pairs(config), config.legs, budget=300, seed=0,
        observer=lambda e: tried.append(dict(e.pairs)),
    )  # fmt: skip
    assert settled.pairs == best and settled.evaluations == len(tried) < 300
    passes = 2 * len(config.legs)
    assert all(t == best for t in tried[-passes:])  # the settling pass: the gait again only
    # the budget still bounds it: a budget that ends before it settles is spent whole
    short = model_search(reward, names, neutral_pairs(config), config.legs, budget=40, seed=0)
    assert short.evaluations == 40


def test_one_lucky_measurement_does_not_decide(config) -> None:  # type: ignore[no-untyped-def]
    """The start gait scores 10 once (a lucky draw), -10 ever after; every other gait 1. The
    lucky gait leads the exploration, is measured again in the refinement and loses."""
    names = config.primitive_names
    lucky = {leg: ("extend", "contract") for leg in config.legs}
    draws: list[float] = []

    def reward(pairs) -> Scored:  # type: ignore[no-untyped-def]
        if pairs != lucky:
            return Scored(1.0)
        draws.append(10.0 if not draws else -10.0)
        return Scored(draws[-1])

    result = model_search(reward, names, dict(lucky), config.legs, budget=30, seed=3)
    assert len(draws) >= 2  # measured again
    assert result.pairs != lucky and result.reward == 1.0


def _counted(scores):  # type: ignore[no-untyped-def]
    """A reward of named gaits: ``scores`` maps a gait key to the list of its successive
    rewards (the last repeats); every other gait scores 0. Returns (reward, tried)."""
    tried: list[dict] = []  # type: ignore[type-arg]

    def reward(pairs) -> Scored:  # type: ignore[no-untyped-def]
        tried.append(dict(pairs))
        for gait, values in scores:
            if pairs == gait:
                n = sum(t == gait for t in tried) - 1
                return Scored(values[min(n, len(values) - 1)])
        return Scored(0.0)

    return reward, tried


def test_the_anchored_refinement_starts_from_a_gait_measured_twice(config) -> None:  # type: ignore[no-untyped-def]
    """A hint scores 3 once, -3 ever after; another scores 1 always. The best explored gait
    is measured again before the refinement starts from it, and the steady one is where the
    refinement starts and ends."""
    names = config.primitive_names
    start = neutral_pairs(config)
    freak = {leg: ("extend", "contract") for leg in config.legs}
    steady = {leg: ("tilt_left", "tilt_right") for leg in config.legs}
    scores = [(freak, [3.0, -3.0]), (steady, [1.0])]
    reward, tried = _counted(scores)
    events: list = []  # type: ignore[type-arg]
    result = model_search(
        reward, names, start, config.legs, budget=40, seed=0, hints=(freak, steady),
        observer=events.append,
    )  # fmt: skip
    assert tried[1] == freak and tried[2] == steady  # the hints, first
    assert tried[20] == freak and tried[21] == steady  # measured again at the hand-over
    assert result.pairs == steady
    # the best reported is a mean, not a stale maximum: the lucky 3 until the hand-over,
    # then the steady gait, with its spread and measurements
    assert events[19].best_reward == 3.0 and events[19].best_spread is None
    last = events[-1]
    assert last.best_pairs == steady and last.best_reward == 1.0
    assert last.best_spread == 0.0 and last.best_count >= 2


def _fading(config, leg: str):  # type: ignore[no-untyped-def]
    """Names, the all-neutral start gait (scores 1 always), and its neighbour with ``leg``'s
    first step changed (3 twice, then -10), with the scores for :func:`_counted`."""
    names = config.primitive_names
    start = neutral_pairs(config)
    fading = {**start, leg: (names[3], start[leg][1])}
    return names, start, fading, [(start, [1.0]), (fading, [3.0, 3.0, -10.0])]


def test_the_anchored_refinement_goes_back_to_a_better_gait_measured_twice(config) -> None:  # type: ignore[no-untyped-def]
    """The start gait scores 1 always; its neighbour (leg A's first step changed) scores 3
    twice, then -10. The first sweep takes the neighbour (confirmed), the second finds it
    fading and moves on to a gait scoring 0; the third sweep starts from the start gait
    again (measured four times, mean 1)."""
    names, start, _, scores = _fading(config, "A")
    reward, _ = _counted(scores)
    result = model_search(reward, names, start, config.legs, budget=50, seed=0)
    assert result.pairs == start and result.reward == 1.0


def test_the_anchored_result_is_the_best_gait_measured_twice_when_the_budget_ends(config) -> None:  # type: ignore[no-untyped-def]
    """The start gait scores 1 always; its neighbour (leg D's first step changed) 3 twice,
    then -10. The first pass's D step 0 sweep takes the neighbour; the budget (110) ends in
    the pass's last step (D step 1), whose sweep measured the neighbour at -10 first: no next
    sweep goes back, so the result is the start gait (mean 1 over many measurements), not
    the neighbour the pass ended on."""
    names, start, fading, scores = _fading(config, "D")
    reward, tried = _counted(scores)
    result = model_search(reward, names, start, config.legs, budget=110, seed=0)
    assert sum(t == fading for t in tried) == 3  # taken, then measured at -10
    assert result.pairs == start and result.reward == 1.0


def _lucky_sweep(config, steady: bool, budget: int = 20):  # type: ignore[no-untyped-def]
    """A model search from all-neutral over a flat reward (0) where one gait, leg A's first
    step changed to the fourth primitive, scores 1 at first and then 1 (``steady``) or -10:
    the first sweep (leg A, step 0) finds it, the confirmation measures it again."""
    names = config.primitive_names
    start = neutral_pairs(config)
    lucky = {**start, "A": (names[3], start["A"][1])}
    tried: list[dict] = []  # type: ignore[type-arg]

    def reward(pairs) -> Scored:  # type: ignore[no-untyped-def]
        tried.append(dict(pairs))
        first = sum(1 for t in tried if t == lucky) == 1
        return Scored(1.0 if pairs == lucky and (first or steady) else -10.0 * (pairs == lucky))

    # 10 explored (the start gait first: the best, as nothing random beats it), the start
    # gait measured again (10: the anchor), then A step 0's sweep (evaluations 11-17: the
    # lucky gait 14), the confirmation (18), one more
    result = model_search(reward, names, start, config.legs, budget=budget, seed=0)
    return result, tried, start, lucky


def test_a_sweeps_winner_is_measured_again_before_it_replaces_the_current_choice(config) -> None:  # type: ignore[no-untyped-def]
    result, tried, start, lucky = _lucky_sweep(config, steady=False)
    assert tried[0] == tried[10] == tried[11] == start and tried[14] == tried[18] == lucky
    assert sum(t == lucky for t in tried) == 2  # its winner, measured again
    assert result.pairs["A"] == start["A"]  # its mean (-4.5) lost to the current one's (0)
    steady, tried, _, lucky = _lucky_sweep(config, steady=True)
    assert tried[18] == lucky and steady.pairs["A"] == lucky["A"]  # a real gain is taken


def test_a_winner_the_budget_leaves_no_evaluation_to_confirm_is_not_taken(config) -> None:  # type: ignore[no-untyped-def]
    """Budget 16: 8 explored, the anchor, then the sweep of leg A's step 0 ends on the last
    evaluation, so its winner (a real gain here) cannot be measured again and the current
    choice stays. Budget 17 (one left): the confirmation measures it and it is taken."""
    cut, tried, start, lucky = _lucky_sweep(config, steady=True, budget=16)
    assert len(tried) == 16 and tried[8] == start and sum(t == lucky for t in tried) == 1
    assert cut.pairs == start
    room, tried, _, lucky = _lucky_sweep(config, steady=True, budget=17)
    assert tried[16] == lucky and room.pairs["A"] == lucky["A"]


def test_a_sweep_judges_a_gait_measured_before_by_its_mean(config) -> None:  # type: ignore[no-untyped-def]
    """The flat reward of the lucky sweep, budget 130: after 65 explored and the anchor, the
    first sweep over the eight leg steps measures every neighbour of the start gait (7 x 8,
    and the lucky gait's confirmation: 66-121); the second meets only gaits measured
    before, so it measures just the current gait, once a step (122-129)."""
    result, tried, start, _ = _lucky_sweep(config, steady=False, budget=130)
    assert len(tried) == 130 and tried[122:] == [start] * 8 and result.pairs == start


def test_the_log_header_is_the_settings_field_by_field(tmp_path: Path, config) -> None:  # type: ignore[no-untyped-def]
    """Format 2: every setting under its field name, read back equal; no sweep rule."""
    plan = make_plan(tmp_path, config, method=MODEL, method_seed=4, hints=(neutral_pairs(config),))
    header = plan.header(rig_identity(config), config)
    data = json.loads(json.dumps(header.to_json()))
    assert data["format"] == 2 and "sweep" not in data and data["restart"] is True
    settings = {f.name for f in dataclasses.fields(SearchSettings)}
    assert settings <= set(data) and data["method_seed"] == 4
    assert LogHeader.from_json(data, "log") == header
    assert LogHeader.from_json(data, "log").settings() == plan.settings()
    with pytest.raises(SearchError) as bad:
        LogHeader.from_json({**data, "restart": "yes"}, "logs/x.jsonl")
    assert str(bad.value) == "logs/x.jsonl: header field 'restart' is 'yes'; allowed: true, false"
    with pytest.raises(SearchError, match="header field 'cycles' is 'many'; expected a whole"):
        LogHeader.from_json({**data, "cycles": "many"}, "log")
    with pytest.raises(SearchError, match="incomplete or invalid \\(no field 'cycles'\\)"):
        LogHeader.from_json({k: v for k, v in data.items() if k != "cycles"}, "log")


def _format_1(log: Path, **change) -> Path:  # type: ignore[no-untyped-def]
    """``log`` rewritten as the format-1 hsagait wrote it (its header's 'sweep' and
    'restart' as given in ``change``; None: left out)."""
    lines = log.read_text().splitlines()
    head = {**json.loads(lines[0]), "format": 1, "sweep": "settled"} | change
    head = {k: v for k, v in head.items() if v is not None}
    log.write_text("\n".join([json.dumps(head), *lines[1:]]) + "\n")
    return log


def test_a_format_1_log_of_the_current_rule_is_migrated_and_resumes(tmp_path: Path, config) -> None:  # type: ignore[no-untyped-def]
    reference = run_search(transition_rig(), make_plan(tmp_path / "ref", config, method_seed=1))
    plan = make_plan(tmp_path / "cut", config, method_seed=1)
    with pytest.raises(KeyboardInterrupt):
        run_search(transition_rig(interrupt_at=150), plan)
    log = read_log(_format_1(plan.log))
    assert log.legacy is None and log.header.restart is True
    outcome = run_search(transition_rig(), SearchPlan.from_log(log), resume=log)
    assert outcome.result.pairs == reference.result.pairs and outcome.replay_mismatches == 0
    assert [e["reward"] for e in evaluations(plan.log)] == [
        e["reward"] for e in evaluations(reference.log)
    ]


@pytest.mark.parametrize(
    ("change", "why"),
    [
        ({"sweep": "anchored"}, "the model's 'anchored' refinement rule"),
        ({"sweep": None}, "the model's 'single' refinement rule"),  # before the field: the first
        ({"sweep": "confirmed"}, "the model's 'confirmed' refinement rule"),
        ({"restart": None}, "the model without restarts"),
    ],
)
def test_a_format_1_log_of_a_retired_rule_reads_but_is_refused_for_resume(
    tmp_path: Path,
    config,
    monkeypatch,
    change: dict,
    why: str,  # type: ignore[no-untyped-def]
) -> None:
    monkeypatch.chdir(tmp_path)
    plan = make_plan(tmp_path, config)
    with pytest.raises(KeyboardInterrupt):
        run_search(transition_rig(interrupt_at=60), plan)
    log = read_log(_format_1(plan.log, **change))
    assert log.legacy == why
    assert log.header.method == MODEL and len(log.evaluations) > 0  # plot and view read it
    expected = (
        f"{plan.log}: a search of an older hsagait (log format 1: {why}) that this one no "
        "longer runs, so it cannot be resumed; start a new search: `hsagait search --reward "
        f"forward --out {plan.out}`"
    )
    with pytest.raises(SearchError) as refused:
        SearchPlan.from_log(log)
    assert common.message(refused.value) == expected
    with pytest.raises(SearchError) as refused:
        resume_plan(config, plan.log, rig_identity)
    assert common.message(refused.value) == expected
    plan.out.write_text("gait\n")  # a gait there: refine it, says the line
    line = one_line_error(run("search", "--resume", str(plan.log)), "cannot be resumed")
    assert line == f"error: {expected}, or refine the gait there: `hsagait refine {plan.out}`"


def test_format_1_headers_read_as_they_were_written(tmp_path: Path, config) -> None:  # type: ignore[no-untyped-def]
    """A log from before methods: Algorithm 1 (resumable: it has no rule); one from before
    the mirror images names its one hint file in 'hint_source'; an unknown rule is refused."""
    data = make_plan(tmp_path, config).header(rig_identity(config), config).to_json()
    data = {k: v for k, v in data.items() if k not in ("method", "restart")} | {"format": 1}
    head = tmp_path / "old.jsonl"
    head.write_text(json.dumps(data) + "\n")
    old = read_log(head)
    assert old.header.method == PAPER and old.legacy is None and old.header.restart is False
    older = {k: v for k, v in data.items() if k != "hint_sources"}
    head.write_text(json.dumps({**older, "hint_source": "/g/forward.yaml"}) + "\n")
    assert read_log(head).header.hint_sources == ("/g/forward.yaml",)
    head.write_text(json.dumps(older) + "\n")
    assert read_log(head).header.hint_sources == ()
    head.write_text(json.dumps({**data, "sweep": "greedy"}) + "\n")
    with pytest.raises(SearchError) as bad:
        read_log(head)
    assert str(bad.value) == (
        f"{head}: header field 'sweep' is 'greedy'; allowed: settled, anchored, confirmed, single"
    )
    head.write_text(json.dumps({**data, "format": 3}) + "\n")
    with pytest.raises(SearchError, match="format 3 is not supported; this hsagait reads 1 and 2"):
        read_log(head)


@pytest.mark.parametrize("budget", [99, 100, 155, 196])
def test_a_sweep_cut_short_by_the_budget_never_changes_a_step_blind(config, budget: int) -> None:  # type: ignore[no-untyped-def]
    """The start gait is the only good one (noiseless). Whatever evaluation the budget ends
    on, a half-done sweep has measured the current choice first, so the start gait stays."""
    names = config.primitive_names
    start = {leg: ("extend", "contract") for leg in config.legs}

    def reward(pairs) -> Scored:  # type: ignore[no-untyped-def]
        return Scored(sum(1.0 for leg in pairs if pairs[leg] == start[leg]))

    result = model_search(reward, names, dict(start), config.legs, budget=budget, seed=0)
    assert result.evaluations <= budget  # it may settle before
    assert result.pairs == start and result.reward == 4.0


@pytest.mark.parametrize("interrupt_at", [2, 40, 350, 587])
def test_a_model_search_interrupted_then_resumed_equals_uninterrupted(
    tmp_path: Path,
    config,
    interrupt_at: int,  # type: ignore[no-untyped-def]
) -> None:
    reference = run_search(transition_rig(), make_plan(tmp_path / "ref", config, method_seed=1))
    plan = make_plan(tmp_path / "cut", config, method_seed=1)
    with pytest.raises(KeyboardInterrupt):
        run_search(transition_rig(interrupt_at=interrupt_at), plan)
    log = read_log(plan.log)
    assert len(log.evaluations) < 196 and log.header.method == MODEL
    assert log.header.method_seed == 1
    outcome = run_search(transition_rig(), SearchPlan.from_log(log), resume=log)
    assert outcome.result.pairs == reference.result.pairs
    assert outcome.replay_mismatches == 0
    assert [e["reward"] for e in evaluations(plan.log)] == [
        e["reward"] for e in evaluations(reference.log)
    ]
    phases = [e["phase"] for e in evaluations(plan.log)]
    assert phases[0] == "explore" and phases[-1] == "refine"


def test_the_budget_is_robot_time(tmp_path: Path, config) -> None:  # type: ignore[no-untyped-def]
    assert parse_budget("196", 0.3) == 196
    assert parse_budget("176.4s", 0.9) == 196  # 196 evaluations of 3 cycles x 3 steps x 0.1 s
    assert parse_budget("3m", 0.9) == 200
    plan = new_plans(config, reward="forward", coef=None, settings=RunSettings(budget="50"))[0]
    assert plan.total == 50
    outcome = run_search(transition_rig(), make_plan(tmp_path, config, budget=plan.budget))
    assert (
        outcome.live_evaluations == 50
        and len(evaluations(tmp_path / "logs" / "forward.jsonl")) == 50
    )


@pytest.mark.parametrize(
    ("settings", "pattern"),
    [
        (RunSettings(method="bogus"), r"--method: unknown method 'bogus'; allowed: 'model' or"),
        (RunSettings(method="papr"), r"did you mean 'paper'\?"),
        (RunSettings(budget="0.2s"), r"--budget: '0.2s' is less than one evaluation \(0.9 s of"),
        (RunSettings(budget="0"), r"--budget: '0' is less than one evaluation"),
        (RunSettings(budget="lots"), r"--budget: 'lots' is neither a number of evaluations"),
        (RunSettings(method="paper", budget="300"), r"--budget: the paper's method runs whole"),
        (RunSettings(method_seed=-1), r"--method-seed: value -1 must be a whole number >= 0"),
    ],
)  # fmt: skip
def test_bad_method_settings_are_one_line_errors(
    config, settings: RunSettings, pattern: str
) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(HsagaitError) as info:
        new_plans(config, reward="forward", coef=None, settings=settings)
    assert re.search(pattern, common.message(info.value)), common.message(info.value)


def test_a_resume_keeps_the_logged_method(tmp_path: Path, config, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.chdir(tmp_path)
    (tmp_path / "gaits").mkdir()
    log = header_only_log(tmp_path / "s.jsonl", method=MODEL, method_seed=2)
    with pytest.raises(SearchError) as info:
        resume_plan(config, log, rig_identity, settings=RunSettings(method=PAPER))
    text = common.message(info.value)
    assert (
        "--method paper: the log" in text and "--method model" in text and "drop --method" in text
    )
    resumed = resume_plan(config, log, rig_identity, settings=RunSettings(method=MODEL))
    assert (resumed.plan.method, resumed.plan.method_seed, resumed.plan.budget) == (MODEL, 2, None)


def test_the_cli_searches_with_the_model_by_default_and_paper_on_request(
    tmp_path: Path, monkeypatch
) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.chdir(tmp_path)
    (tmp_path / "gaits").mkdir()
    (tmp_path / "truth.yaml").write_text("sim: {pose: truth}\n")
    result = run(
        "--config",
        "truth.yaml",
        "search",
        "-r",
        "forward",
        *FAST,
        "--budget",
        "40",
        "--log",
        "m.jsonl",
    )
    assert result.exit_code == 0, result.output
    assert "40 evaluations" in result.stdout
    header = json.loads(Path("m.jsonl").read_text().splitlines()[0])
    assert (header["method"], header["budget"]) == ("model", 40)
    one_line_error(
        run("search", "-r", "forward", "--method", "tree"), r"--method: unknown method 'tree'"
    )
    assert set(METHODS) == {"model", "paper"}


def test_a_hint_is_measured_right_after_the_start_gait(config) -> None:  # type: ignore[no-untyped-def]
    """The hint is the only good gait (noiseless): it is the second evaluation, a hint equal
    to the start gait is not measured twice, and the search keeps the hint."""
    names = config.primitive_names
    hint = {leg: ("extend", "contract") for leg in config.legs}
    tried: list[dict] = []

    def reward(pairs) -> Scored:  # type: ignore[no-untyped-def]
        tried.append(dict(pairs))
        return Scored(sum(1.0 for leg in pairs if pairs[leg] == hint[leg]))

    start = neutral_pairs(config)
    result = model_search(
        reward, names, start, config.legs, budget=60, seed=0, hints=(start, hint, hint)
    )
    assert tried[0] == start and tried[1] == hint and tried[2] != hint
    assert result.pairs == hint and result.reward == 4.0
    tried.clear()
    model_search(reward, names, start, config.legs, budget=3, seed=0)
    assert hint not in tried  # without the hint, three evaluations do not stumble on it


@pytest.mark.parametrize("interrupt_at", [1, 2, 76, 120])
def test_a_hinted_search_interrupted_then_resumed_equals_uninterrupted(
    tmp_path: Path,
    config,
    interrupt_at: int,  # type: ignore[no-untyped-def]
) -> None:
    """Two hints (as the mirror images give); 76: at the anchored hand-over, where the best
    explored gaits are measured again (75 explored of 150)."""
    hint = {leg: ("tilt_front", "extend") for leg in config.legs}
    image = {leg: ("tilt_back", "extend") for leg in config.legs}
    method = {"method_seed": 1, "budget": 150, "hints": (hint, image)}
    reference = run_search(transition_rig(), make_plan(tmp_path / "ref", config, **method))
    plan = make_plan(tmp_path / "cut", config, **method)
    with pytest.raises(KeyboardInterrupt):
        run_search(transition_rig(interrupt_at=interrupt_at), plan)
    log = read_log(plan.log)
    assert log.header.hints == (hint, image)
    resumed = SearchPlan.from_log(log)
    assert resumed.settings() == plan.settings()
    outcome = run_search(transition_rig(), resumed, resume=log)
    assert outcome.result.pairs == reference.result.pairs and outcome.replay_mismatches == 0
    assert [e["gait"] for e in evaluations(plan.log)] == [
        e["gait"] for e in evaluations(reference.log)
    ]
    assert evaluations(plan.log)[1]["gait"] == {k: list(v) for k, v in hint.items()}
    assert evaluations(plan.log)[2]["gait"] == {k: list(v) for k, v in image.items()}


def _write_searched(path: Path, config, reward: str) -> dict:  # type: ignore[no-untyped-def]
    from hsagait.gait import gait_from_pairs, save_gait

    pairs = {leg: ("tilt_back", "extend") for leg in config.legs}
    save_gait(gait_from_pairs(config, pairs, name=path.stem, reward=preset(reward).to_dict()), path)
    return pairs


def test_the_output_files_gait_is_the_default_hint(tmp_path: Path, config, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.chdir(tmp_path)
    (tmp_path / "gaits").mkdir()
    pairs = _write_searched(tmp_path / "gaits" / "forward.yaml", config, "forward")
    _write_searched(tmp_path / "gaits" / "left.yaml", config, "right")  # another reward's

    def plan(**kw):  # type: ignore[no-untyped-def]
        return new_plans(config, coef=None, settings=kw.pop("settings", RunSettings()), **kw)[0]

    hinted = plan(reward="forward")
    # its mirror image is the same gait (every leg alike), so it is tried once
    g = f"{tmp_path}/gaits"  # the sources are absolute
    assert hinted.hints == (pairs,) and hinted.hint_sources == (f"{g}/forward.yaml",)
    assert plan(reward="forward", use_hint=False).hints == ()
    assert plan(reward="forward", settings=RunSettings(method=PAPER)).hints == ()
    # left.yaml was searched for 'right': not left's own hint, but its mirror image is one,
    # and so is the gait turned half a turn (tilt_back becomes tilt_front)
    left = plan(reward="left")
    turned = {leg: ("tilt_front", "extend") for leg in config.legs}
    assert left.hints == (pairs, turned)
    assert left.hint_sources == (f"{g}/left.yaml (mirror)", f"{g}/left.yaml (rotate)")
    # no backward.yaml: forward's gait turned half a turn
    backward = plan(reward="backward")
    assert backward.hints == (turned,)
    assert backward.hint_sources == (f"{g}/forward.yaml (rotate)",)
    given = plan(reward="backward", hint=Path("gaits/left.yaml"))  # given: that gait only
    assert given.hints == (pairs,) and given.hint_sources == (f"{g}/left.yaml",)
    (tmp_path / "gaits" / "forward.yaml").write_text("legs: [oops\n")
    # unreadable: replaced, not a hint; the folder then gives none: the shipped library's
    unreadable = plan(reward="forward")
    assert unreadable.hints == tuple(
        h.pairs for h in folder_hints(config, preset("forward"), SHIPPED / "forward.yaml")
    )
    assert all(source.startswith(str(SHIPPED)) for source in unreadable.hint_sources)


@pytest.mark.parametrize(
    ("kw", "pattern"),
    [
        ({"hint": Path("gaits/raw.yaml")}, r"--hint gaits/raw.yaml: has 3 raw steps, not pri"),
        ({"hint": Path("gaits/none.yaml")}, r"gaits/none.yaml"),
        ({"hint": Path("gaits/forward.yaml"), "use_hint": False}, r"--hint and --no-hint contra"),
        ({"hint": Path("gaits/forward.yaml"), "reward": "all"}, r"--reward all takes each preset"),
        (
            {"hint": Path("gaits/forward.yaml"), "settings": RunSettings(method=PAPER)},
            r"--hint: the paper's method \(Algorithm 1\) starts from its start gait only",
        ),
    ],
)  # fmt: skip
def test_bad_hints_are_one_line_errors(
    tmp_path: Path, config, monkeypatch, kw: dict, pattern: str
) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.chdir(tmp_path)
    (tmp_path / "gaits").mkdir()
    _write_searched(tmp_path / "gaits" / "forward.yaml", config, "forward")
    (tmp_path / "gaits" / "raw.yaml").write_text("format: 1\nsteps: " + str([[0.5] * 16] * 3))
    args = {"reward": "forward", "settings": RunSettings(), **kw}
    with pytest.raises(HsagaitError) as info:
        new_plans(config, coef=None, **args)
    assert re.search(pattern, common.message(info.value)), common.message(info.value)


def test_the_cli_says_which_gait_it_tries_first_and_a_resume_keeps_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "truth.yaml").write_text("sim: {pose: truth}\n")
    args = ["--config", "truth.yaml", "search", "-r", "forward", *FAST, "--budget", "12"]
    assert run(*args, "--log", "a.jsonl").exit_code == 0
    result = run(*args, "--log", "b.jsonl")
    assert result.exit_code == 0, result.output
    # the gait a.jsonl found, and its mirror image (a turn-free reward: the same reward)
    sources = "gaits/forward.yaml, gaits/forward.yaml (mirror)"
    assert f"the model tries the gaits of {sources} early" in result.stdout
    header = json.loads(Path("b.jsonl").read_text().splitlines()[0])
    assert header["hint_sources"] == [f"{tmp_path}/{s}" for s in sources.split(", ")]
    assert len(header["hints"]) == 2

    unfinished = Path("b.jsonl").read_text().splitlines()[:4]
    Path("b.jsonl").write_text("\n".join(unfinished) + "\n")
    one_line_error(
        run("--config", "truth.yaml", "search", "--resume", "b.jsonl", "--no-hint"),
        r"--no-hint: the log b.jsonl was started with the hints /.*/gaits/forward.yaml, /.*",
    )


def test_the_shipped_librarys_hints_are_named_by_their_files(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)  # no gaits here: the shipped library's hints
    result = run("search", "-r", "forward", *FAST, "--budget", "3", "--log", "a.jsonl")
    assert result.exit_code == 0, result.output
    assert "the model tries the shipped library's forward.yaml, forward-robust.yaml," in (
        result.stdout
    )
    assert str(SHIPPED) not in result.stdout
    header = json.loads(Path("a.jsonl").read_text().splitlines()[0])
    assert header["hint_sources"][0] == f"{SHIPPED}/forward.yaml"  # the log keeps the path


def test_attempts_are_whole_rounds_of_the_model_with_restarts(config) -> None:  # type: ignore[no-untyped-def]
    model = SearchSettings.defaults(config, preset("forward"))
    budgets = (1, 196, 391, 392, 588)
    assert [attempts(dataclasses.replace(model, budget=b)) for b in budgets] == [1, 1, 1, 2, 3]
    assert attempts(dataclasses.replace(model, rounds=3)) == 3
    assert attempts(dataclasses.replace(model, budget=588, restart=False)) == 1
    assert attempts(dataclasses.replace(model, rounds=3, method=PAPER)) == 1


@pytest.mark.parametrize("kind_to", ["first", "second"])
def test_restarts_race_their_results_instead_of_trusting_their_means(
    config,
    monkeypatch,
    kind_to: str,  # type: ignore[no-untyped-def]
) -> None:
    """Two attempts (stand-ins for model_search: each measures its own gait 30 times, reports
    each evaluation and stops early). One attempt's measurements are inflated (the table was
    kind then), so by their means its gait would win; the race, each result in turn in
    blocks of two, the second scored, finds the better gait, whichever attempt found it. The
    second attempt gets the robot time the first left; the events count on over both."""
    good = {leg: ("extend", "contract") for leg in config.legs}
    worse = {leg: ("contract", "extend") for leg in config.legs}
    found = (worse, good) if kind_to == "first" else (good, worse)
    value = {json.dumps(good, sort_keys=True): 2.0, json.dumps(worse, sort_keys=True): 1.0}
    played: list[dict] = []  # type: ignore[type-arg]
    calls: list[tuple[int, int]] = []

    def reward(pairs) -> Scored:  # type: ignore[no-untyped-def]
        played.append(dict(pairs))
        inflated = len(played) <= 30 if kind_to == "first" else 30 < len(played) <= 60
        return Scored(value[json.dumps(dict(pairs), sort_keys=True)] + 10.0 * inflated)

    def attempt(evaluate, primitives, start, legs, *, budget, seed, observer, hints):  # type: ignore[no-untyped-def]
        from hsagait.search.algorithm import RoundResult, SearchEvent, SearchResult

        gait = found[len(calls)]
        calls.append((budget, seed))
        for k in range(30):
            r = evaluate(gait)
            observer(SearchEvent(round=0, index=k, number=k, total=budget, leg="",
                                 candidate=("", ""), pairs=gait, result=r, best_reward=r.reward,
                                 best_pairs=gait, improved=False, phase="refine"))  # fmt: skip
        return SearchResult((RoundResult(start, dict(gait), 0.0, None, 30),))

    monkeypatch.setattr("hsagait.search.methods.model_search", attempt)
    events: list = []  # type: ignore[type-arg]
    result = restarted_search(
        reward, config.primitive_names, neutral_pairs(config), config.legs, budget=400,
        attempts=2, seed=3, observer=events.append,
    )  # fmt: skip
    race = 2 * RACE_BLOCKS * RACE_BLOCK
    assert calls == [((400 - race) // 2, 3), (400 - race - 30, 1003)]  # own seeds, the rest
    assert result.pairs == good and result.evaluations == 60 + race == len(played)
    assert result.reward == 2.0  # the race's scored mean, not the inflated one
    blocks = [played[60 + i] for i in range(0, race, RACE_BLOCK)]
    assert blocks == list(found) * RACE_BLOCKS  # the results in turn, first attempt first
    assert all(played[60 + i] == played[61 + i] for i in range(0, race, RACE_BLOCK))
    assert [e.number for e in events] == list(range(len(played)))
    assert all(e.total == 400 for e in events)
    assert [e.round for e in events] == [0] * 30 + [1] * 30 + [2] * race
    assert [e.index for e in events] == [*range(30), *range(30), *range(race)]
    assert [e.phase for e in events[-race:]] == [RACE] * race and events[-1].best_pairs == good
    # the first attempt's result is the best shown through the second while it leads
    if kind_to == "first":
        assert all(e.best_pairs == worse for e in events[30:60])


@pytest.mark.parametrize("where", ["first", "second", "race"])
def test_a_restarted_search_interrupted_then_resumed_equals_uninterrupted(
    tmp_path: Path,
    config,
    where: str,  # type: ignore[no-untyped-def]
) -> None:
    """Two rounds of the model: two attempts and the race, logged with their rounds; cut in
    either attempt or in the race, a resume gives the same gait and the same log."""
    plan = make_plan(tmp_path / "ref", config, method_seed=1, rounds=2)
    reference = run_search(transition_rig(), plan)
    logged = evaluations(reference.log)
    rounds = [e["round"] for e in logged]
    assert rounds == sorted(rounds) and set(rounds) == {0, 1, 2}
    assert {e["phase"] for e in logged if e["round"] == 2} == {RACE}
    assert [e["n"] for e in logged] == list(range(len(logged))) and len(logged) <= 392
    assert reference.result.evaluations == len(logged)
    first = {"first": 0, "second": 1, "race": 2}[where]
    # the robot's steps before evaluation rounds.index(first) + 8: three an evaluation, one
    # a workspace pause, and those of the runs a pause cut (0.1 s each)
    steps, seen = 0, 0
    for record in map(json.loads, reference.log.read_text().splitlines()):
        if record["type"] == "evaluation":
            seen += 1
            steps += 3
        elif record["type"] == "workspace":
            cut_run = record.get("cut")
            steps += 1 + (round((cut_run["end"][3] - cut_run["start"][3]) / 0.1) if cut_run else 0)
        if seen == rounds.index(first) + 8:
            break
    cut = make_plan(tmp_path / "cut", config, method_seed=1, rounds=2)
    with pytest.raises(KeyboardInterrupt):
        run_search(transition_rig(interrupt_at=steps + 1), cut)
    log = read_log(cut.log)
    assert rounds[len(log.evaluations)] == first  # the cut fell in that part
    outcome = run_search(transition_rig(), SearchPlan.from_log(log), resume=log)
    assert outcome.result.pairs == reference.result.pairs and outcome.replay_mismatches == 0
    fields = ("n", "round", "index", "phase", "gait", "reward", "best_reward", "best_gait")
    assert [[e[f] for f in fields] for e in evaluations(cut.log)] == [
        [e[f] for f in fields] for e in logged
    ]


def _prefers_any_change(pairs):  # type: ignore[no-untyped-def]
    """A reward that grows with every leg step moved off neutral (noiseless)."""
    moved = sum(p != "neutral" for pair in pairs.values() for p in pair)
    return SimpleNamespace(reward=float(moved))


def test_below_the_smallest_budget_the_model_search_returns_its_start(config) -> None:  # type: ignore[no-untyped-def]
    """Issue 33: `search --budget 1` wrote the neutral gait as if it were a result. Below
    smallest_budget() the search cannot leave its start whatever it finds; at it, it can."""
    least = smallest_budget()
    start = neutral_pairs(config)
    names = list(config.primitive_names)
    for seed in range(5):
        for budget in range(1, least):
            found = model_search(
                _prefers_any_change, names, start, config.legs, budget=budget, seed=seed
            )
            assert found.pairs == start
    found = model_search(_prefers_any_change, names, start, config.legs, budget=least, seed=0)
    assert found.pairs != start


@pytest.mark.parametrize("budget", ["1", "2", "1s"])
def test_a_budget_too_small_to_search_is_refused_naming_the_smallest(config, budget: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(HsagaitError) as info:
        new_plans(config, reward="forward", coef=None, settings=RunSettings(budget=budget))
    text = common.message(info.value)
    assert re.search(r"^--budget .*needs at least 3\b", text), text
    plan = new_plans(config, reward="forward", coef=None, settings=RunSettings(budget="3"))[0]
    assert plan.total == 3


def test_the_paper_method_refuses_a_budget_and_runs_whole_rounds(config) -> None:  # type: ignore[no-untyped-def]
    """The paper's method: no budget (whole rounds of 196), and at least one round."""
    for settings, pattern in (
        (RunSettings(method="paper", budget="1"), r"^--budget: the paper's method .* --rounds"),
        (RunSettings(method="paper", rounds=0), r"^--rounds: "),
    ):
        with pytest.raises(HsagaitError) as info:
            new_plans(config, reward="forward", coef=None, settings=settings)
        assert re.search(pattern, common.message(info.value)), common.message(info.value)
    plan = new_plans(config, reward="forward", coef=None, settings=RunSettings(method="paper"))
    assert plan[0].total == 196


def test_search_budget_1_writes_nothing(tmp_path: Path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.chdir(tmp_path)
    result = run("search", "-r", "forward", "--budget", "1", "--out", "g.yaml", "--log", "g.jsonl")
    one_line_error(result, r"--budget 1: too few evaluations to search .* at least 3")
    assert sorted(p.name for p in tmp_path.iterdir()) == []


@pytest.mark.parametrize("method", [MODEL, PAPER])
def test_every_round_is_reported_logged_and_shown(
    tmp_path: Path,
    config,
    method: str,
    monkeypatch: pytest.MonkeyPatch,  # type: ignore[no-untyped-def]
) -> None:
    """Issue 33: `search --rounds 2` showed only the first round (the model's restarts were
    one round). Each of the model's attempts and their race is a round of the result, heard
    by on_round, logged, kept in the gait's provenance and shown in the summary; so are
    Algorithm 1's rounds."""
    plan = make_plan(tmp_path, config, method=method, method_seed=1, rounds=2)
    outcome = run_search(transition_rig(), plan)
    rounds = outcome.result.rounds
    labels = ["attempt 1", "attempt 2", "race"] if method == MODEL else ["1", "2"]
    assert len(rounds) == len(labels) == len(outcome.round_rewards)
    assert sum(r.evaluations for r in rounds) == outcome.live_evaluations
    logged = [r for r in map(json.loads, plan.log.read_text().splitlines()) if r["type"] == "round"]
    assert [r["round"] for r in logged] == list(range(len(labels)))
    if method == MODEL:
        assert rounds[-1].start_reward is None and rounds[-1].evaluations > 0
        assert all(r.start_reward is not None for r in rounds[:-1])
    provenance = load_gait(plan.out, config).provenance["round_rewards"]
    assert len(provenance) == len(labels)
    shown = Console(record=True, width=100)
    monkeypatch.setattr(common, "console", shown)
    summary(outcome, config, plan)
    text = shown.export_text()
    for label, found in zip(labels, rounds, strict=True):
        assert re.search(rf"^\W*{label}\W+{found.evaluations}\W", text, re.MULTILINE), text
