"""The search plan's rules, as unit tests of :mod:`hsagait.search.plan`: resume keeps the logged
settings, paths and seed from the log, bad values refused before anything moves; and what the
CLI shows of them (flags for fields, the progress line at 80 columns; docs/search.md)."""

from __future__ import annotations

import io
import json
import os
import re
from pathlib import Path
from types import SimpleNamespace

import pytest
from rich.console import Console

from hsagait.cli import common
from hsagait.cli.search_view import SearchProgress
from hsagait.config import load_config
from hsagait.errors import HsagaitError
from hsagait.factory import rig_identity
from hsagait.gait import load_gait, neutral_pairs
from hsagait.reward import preset
from hsagait.search import SearchEvent
from hsagait.search.log import LogWriter, read_log
from hsagait.search.plan import RunSettings, SearchPlan, new_plans, refine_plan, resume_plan
from tests.search_fakes import header_only_log
from tests.test_search_cli import FAST, one_line_error, run

CONFIG = load_config(search_cwd=False)


@pytest.fixture
def work(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """An empty working folder with gaits/."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "gaits").mkdir()
    return tmp_path


def refused(call, pattern: str) -> str:  # type: ignore[no-untyped-def]
    """``call()`` raises an HsagaitError matching ``pattern`` as the CLI shows it (flags)."""
    with pytest.raises(HsagaitError) as info:
        call()
    text = common.message(info.value)
    assert re.search(pattern, text), text
    return text


def resume(log_path: Path, **kw):  # type: ignore[no-untyped-def]
    return resume_plan(CONFIG, log_path, rig_identity, **kw)


# --- 1. refine with another reward does not overwrite the gait in place ------------------


def _searched_gait(path: Path, reward: str) -> Path:
    lines = ["format: 1", f"name: {path.stem}", "legs:"]
    lines += [f"  {leg}: [extend, contract]" for leg in CONFIG.legs]
    coefs = ", ".join(f"{k}: {v}" for k, v in preset(reward).coefficients.items())
    lines += ["step_delay: 0.1", f"reward: {{preset: {reward}, coefficients: {{{coefs}}}}}"]
    path.write_text("\n".join(lines) + "\n")
    return path


def _refine(path: Path, **kw):  # type: ignore[no-untyped-def]
    kw.setdefault("reward", None)
    kw.setdefault("coef", None)
    kw.setdefault("settings", RunSettings())
    return refine_plan(CONFIG, path, load_gait(path, CONFIG), **kw)


def test_refine_refuses_another_reward_in_place(work: Path) -> None:
    gait = _searched_gait(work / "gaits" / "forward.yaml", "forward")
    refused(
        lambda: _refine(gait, reward="backward"),
        r"gaits/forward.yaml: searched for reward 'forward' \(a=1 e=-0.1 f=-0.1\), not "
        r"'backward' \(a=-1 e=-0.1 f=-0.1\);.*give --out FILE to write the refined gait elsewhere",
    )
    assert not (work / "logs").exists()
    # The same reward in place, or another one to another file, goes ahead.
    assert _refine(gait, reward="forward").out == gait
    other = _refine(gait, reward="backward", out=Path("gaits/b.yaml"))
    assert other.reward.name == "backward"
    assert other.start == {leg: ("extend", "contract") for leg in "ABCD"}
    # And the CLI says it in one line, with the flag.
    one_line_error(run("refine", str(gait), "--reward", "backward", *FAST), r"give --out FILE")


# --- 2. resume keeps the logged settings --------------------------------------------------


@pytest.mark.parametrize(
    ("kw", "pattern"),
    [
        (
            {"settings": RunSettings(cycles=5)},
            r"--cycles 5: the log .*s.jsonl was started with --cycles 1",
        ),
        (
            {"settings": RunSettings(step_delay=0.2)},
            r"--step-delay 0.2: .* started with --step-delay 0.1",
        ),
        ({"settings": RunSettings(settle_time=0.5)}, r"--settle 0.5: .* started with --settle 0"),
        ({"settings": RunSettings(rounds=2)}, r"--rounds 2: .* started with --rounds 1"),
        (
            {"settings": RunSettings(measure_cycles=2)},
            r"--measure-cycles 2: .* with --measure-cycles 5",
        ),
        (
            {"settings": RunSettings(measure_repeats=1)},
            r"--measure-repeats 1: .* with --measure-repeats 3",
        ),
        (
            {"reward": "backward"},
            r"log is for reward 'forward' \(a=1 e=-0.1 f=-0.1\), not 'backward' "
            r"\(a=-1 e=-0.1 f=-0.1\); a resumed search keeps its logged settings",
        ),
        ({"coef": "a=2"}, r"not 'custom' \(a=2\); a resumed search keeps"),
        ({"log": Path("other.jsonl")}, r"--log other.jsonl: a resumed search appends to the log"),
        ({"gaits_dir": Path("gaits")}, r"--gaits-dir: a resumed search writes the output file"),
    ],
)
def test_resume_refuses_settings_that_change_the_logged_search(
    work: Path, kw: dict, pattern: str
) -> None:
    log = header_only_log(work / "s.jsonl")
    text = refused(lambda: resume(log, **kw), pattern)
    if "settings" in kw:
        assert "a resumed search keeps its logged settings" in text


def test_the_cli_shows_a_resume_refusal_with_its_flag(work: Path) -> None:
    log = header_only_log(work / "s.jsonl")
    result = run("search", "--resume", str(log), "--cycles", "5")
    one_line_error(result, r"--cycles 5: the log .*s.jsonl was started with --cycles 1")
    assert not (work / "gaits" / "forward.yaml").exists()


def test_resume_accepts_settings_equal_to_the_log(work: Path) -> None:
    log = header_only_log(work / "s.jsonl")
    same = RunSettings(cycles=1, step_delay=0.1, settle_time=0.0, rounds=1, measure_cycles=5)
    resumed = resume(log, settings=same, reward="forward", log=Path("s.jsonl"))
    assert (
        resumed.plan.cycles == 1 and resumed.plan.log == log and resumed.plan.measure_repeats == 3
    )


# --- 3. malformed values, refused before anything moves ----------------------------------


@pytest.mark.parametrize(
    ("kw", "pattern"),
    [
        ({"coef": "a=1,a=2"}, r"--coef: coefficient 'a' given twice"),
        (
            {"settings": RunSettings(settle_time=float("nan"))},
            r"--settle: value nan must be a finite number",
        ),
        (
            {"settings": RunSettings(settle_time=float("inf"))},
            r"--settle: value inf must be a finite",
        ),
        ({"settings": RunSettings(settle_time=-1.0)}, r"--settle: value -1 must be"),
        (
            {"settings": RunSettings(step_delay=float("inf"))},
            r"--step-delay: value inf s is outside",
        ),
        (
            {"settings": RunSettings(step_delay=float("nan"))},
            r"--step-delay: value nan s is outside",
        ),
        ({"settings": RunSettings(step_delay=0.001)}, r"outside \[0.005, 10\] s"),
        ({"settings": RunSettings(step_delay=11.0)}, r"--step-delay: value 11 s is outside"),
        ({"settings": RunSettings(rounds=0)}, r"--rounds: value 0 must be a whole number >= 1"),
        (
            {"reward": "all", "coef": "a=1"},
            r"--reward all runs the six presets; it takes no --coef",
        ),
        (
            {"reward": "all", "out": Path("x.yaml")},
            r"use --gaits-dir and --logs-dir, not --out/--log",
        ),
    ],
)
def test_bad_values_are_refused_before_anything_is_made(work: Path, kw: dict, pattern: str) -> None:
    kw.setdefault("reward", "forward")
    kw.setdefault("coef", None)
    kw.setdefault("settings", RunSettings())
    refused(lambda: new_plans(CONFIG, **kw), pattern)
    assert not (work / "logs").exists()


def test_the_cli_refuses_a_bad_value_in_one_line(work: Path) -> None:
    one_line_error(run("search", "-r", "forward", "--settle", "nan"), r"--settle: value nan")
    assert not (work / "logs").exists()


def test_refine_checks_settle_and_step_delay(work: Path) -> None:
    gait = _searched_gait(work / "gaits" / "forward.yaml", "forward")
    refused(
        lambda: _refine(gait, settings=RunSettings(settle_time=float("nan"))),
        r"--settle: value nan",
    )
    refused(
        lambda: _refine(gait, settings=RunSettings(step_delay=float("inf"))),
        r"--step-delay: value inf",
    )


# --- 4. --reward all with --resume ---------------------------------------------------------


def test_reward_all_with_resume_is_refused_plainly(work: Path) -> None:
    log = header_only_log(work / "s.jsonl")
    text = refused(
        lambda: resume(log, reward="all"),
        r"--reward all cannot be combined with --resume \(a log holds one",
    )
    assert "unknown preset" not in text


def test_reward_all_plans_the_six_presets(work: Path) -> None:
    plans = new_plans(CONFIG, reward="all", coef=None, settings=RunSettings())
    assert [p.reward.name for p in plans] == [
        "forward",
        "backward",
        "left",
        "right",
        "turn-left",
        "turn-right",
    ]
    assert [p.cycles for p in plans] == [3, 3, 3, 3, 1, 1]
    assert len({p.log for p in plans}) == 6 and all(p.out.parent == Path("gaits") for p in plans)


# --- 5. paths and seed from the log --------------------------------------------------------


def test_new_logs_store_absolute_paths_and_the_starting_folder(work: Path) -> None:
    plan = SearchPlan(
        reward=preset("forward"), cycles=1, step_delay=0.1, settle_time=0.0,
        start=neutral_pairs(CONFIG), rounds=1, legs=CONFIG.legs,
        primitives=CONFIG.primitive_names, out=Path("gaits/forward.yaml"),
        log=Path("n.jsonl"), command="refine", source_gait="gaits/forward.yaml",
    )  # fmt: skip
    with LogWriter.create(plan.log, plan.header(rig_identity(CONFIG), CONFIG)):
        pass
    header = json.loads((work / "n.jsonl").read_text().splitlines()[0])
    assert header["out"] == header["source_gait"] == str(work / "gaits" / "forward.yaml")
    assert header["started_in"] == str(work)
    os.chdir(work / "gaits")
    resumed = SearchPlan.from_log(read_log(Path("../n.jsonl")))
    assert resumed.out == work / "gaits" / "forward.yaml"


def test_resume_from_another_folder_finds_the_logged_output(work: Path) -> None:
    # A relative logged path is taken from the folder the search was started in.
    header_only_log(work / "s.jsonl", started_in=str(work))
    (work / "sub").mkdir()
    os.chdir(work / "sub")
    assert resume(Path("../s.jsonl")).plan.out == work / "gaits" / "forward.yaml"


def test_a_missing_logged_output_folder_is_worded_without_out(work: Path) -> None:
    log = header_only_log(work / "s.jsonl", out=str(work / "gone" / "forward.yaml"))
    text = refused(
        lambda: resume(log), r"output file .*gone/forward.yaml \(named in the log\): folder"
    )
    assert "--out " + str(work) not in text and "give --out FILE" in text


def test_resume_on_the_simulator_takes_the_seed_from_the_log(work: Path) -> None:
    log = header_only_log(work / "s.jsonl", seed=2)
    assert resume(log).config.sim.seed == 2
    refused(lambda: resume_plan(CONFIG.with_sim(seed=3), log, rig_identity, seed_given=True),
            r"resume with --seed 2")  # fmt: skip


# --- 6./7. output fits 80 columns; coefficients as a=1 e=-0.1 ------------------------------


def _progress_line(width: int, rounds: int = 1) -> str:
    console = Console(width=width, file=io.StringIO(), color_system=None)
    progress = SearchProgress("turn-right", 196 * rounds, rounds, console=console)
    pairs = {leg: ("tilt_front", "tilt_right") for leg in "ABCD"}
    progress.observe(
        SearchEvent(
            round=rounds - 1,
            index=190,
            number=196 * rounds - 6,
            total=196 * rounds,
            leg="D",
            candidate=("tilt_front", "tilt_right"),
            pairs=pairs,
            result=None,
            best_reward=-0.0124,
            best_pairs=pairs,
            improved=False,
        )
    )
    with console.capture() as capture:
        console.print(progress.progress.make_tasks_table(progress.progress.tasks))
    return capture.get()


@pytest.mark.parametrize("rounds", [1, 2])
def test_progress_line_keeps_every_number_at_80_columns(rounds: int) -> None:
    line = _progress_line(80, rounds)
    assert len(line.splitlines()) == 1 and "…" not in line, line
    assert f"{196 * rounds - 5}/{196 * rounds}" in line
    assert "tilt_front>tilt_right best -0.0124" in line
    assert ("r2 D" if rounds == 2 else "leg D") in line
    assert re.search(r"\d:\d\d:\d\d ETA [-\d]:[-\d]{2}:[-\d]{2}", line), line
    assert "━" not in line  # no room for the bar
    assert "━" in _progress_line(120)


def test_the_models_restarts_announce_each_attempt_and_keep_the_line_at_80_columns() -> None:
    """The model at three rounds: the progress line stays one line at 80 columns (the longest
    preset, a four-digit count, a spread) and a line above it says where each attempt and the
    race begin, once each."""
    out = io.StringIO()
    console = Console(width=80, file=out, color_system=None)
    progress = SearchProgress("turn-right", 588, 3, console=console)
    pairs = {leg: ("tilt_front", "tilt_right") for leg in "ABCD"}
    for number, (part, phase) in enumerate([(0, "explore"), (0, "refine"), (1, "explore"),
                                            (2, "refine"), (3, "race"), (3, "race")]):  # fmt: skip
        progress.observe(
            SearchEvent(
                round=part, index=number, number=580 + number, total=588, leg="",
                candidate=("", ""), pairs=pairs, result=SimpleNamespace(reward=-0.0123),
                best_reward=-0.0124, best_pairs=pairs, improved=False, phase=phase,
                best_spread=0.0021, best_count=1234,
            )
        )  # fmt: skip
    announced = [line for line in out.getvalue().splitlines() if line.startswith("turn-right:")]
    assert announced == [
        "turn-right: attempt 1 of 3", "turn-right: attempt 2 of 3", "turn-right: attempt 3 of 3",
        "turn-right: race of the attempts' results",
    ]  # fmt: skip
    with console.capture() as capture:
        console.print(progress.progress.make_tasks_table(progress.progress.tasks))
    line = capture.get()
    assert len(line.splitlines()) == 1 and "…" not in line, line
    assert "586/588 race -0.0123 best -0.0124 ±0.0021 (1234x)" in line


def test_header_prints_compact_coefficients_and_whole_paths(
    work: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(common.console, "width", 80)  # tests otherwise print 200 wide

    def stop_at_open(ctx, config):  # type: ignore[no-untyped-def]
        raise KeyboardInterrupt  # the header is printed before the rig opens

    monkeypatch.setattr(common, "open_rig", stop_at_open)
    deep = "logs/" + "/".join(["a-rather-long-folder-name"] * 4) + "/search.jsonl"
    result = run("search", "-r", "forward", *FAST, "--log", deep)
    assert result.exit_code == 130
    assert "search 'forward' (a=1 e=-0.1 f=-0.1): at most 196 evaluations" in result.stdout
    paper = run("search", "-r", "forward", *FAST, "--method", "paper", "--log", deep + "x")
    assert "(a=1 e=-0.1 f=-0.1): 196 evaluations" in paper.stdout  # Algorithm 1: all of them
    assert "{" not in result.stdout
    assert deep in result.stdout  # one unbroken path, not wrapped at 80 columns


def test_the_given_settings_are_the_settings_fields_and_the_cli_options_by_name() -> None:
    """RunSettings names a subset of SearchSettings' fields (laid over them by name), and
    `hsagait search` / `refine` have an option for each under the same name (the CLI builds
    RunSettings from its options by name)."""
    import dataclasses
    import inspect

    from hsagait.cli.search import refine_cmd, search_cmd
    from hsagait.search.settings import SearchSettings

    given = {f.name for f in dataclasses.fields(RunSettings)}
    assert given <= {f.name for f in dataclasses.fields(SearchSettings)}
    for command in (search_cmd, refine_cmd):
        assert given <= set(inspect.signature(command).parameters), command.__name__
    base = SearchSettings.defaults(CONFIG, preset("forward"))
    asked = RunSettings(cycles=2, measure_repeats=7, method="paper", budget=None)
    assert base.given(asked) == dataclasses.replace(
        base, cycles=2, measure_repeats=7, method="paper"
    )
    fast = dataclasses.replace(base, cycles=1, step_delay=0.1)  # 0.3 s of motion each
    assert fast.given(RunSettings(budget="3s")).budget == 10
    assert fast.given(RunSettings(cycles=2, budget="3s")).budget == 5  # at the given cycles
