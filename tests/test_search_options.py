"""Search/refine option checks: resume keeps the logged settings, paths and seed from the log,
bad values refused before the robot moves, the progress line at 80 columns (docs/search.md)."""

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
from hsagait.cli.search import _Progress
from hsagait.config import RobotConfig, load_config
from hsagait.gait import neutral_pairs
from hsagait.reward import preset
from hsagait.search import SearchEvent
from hsagait.searchlog import LogWriter, read_log
from hsagait.searchrun import SearchPlan
from tests.search_fakes import header_only_log
from tests.test_search_cli import FAST, one_line_error, run


@pytest.fixture
def opened() -> list[RobotConfig]:
    """The configs the command opened a rig with (in ``work``, opening it is a Ctrl-C)."""
    return []


@pytest.fixture
def work(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, opened: list[RobotConfig]) -> Path:
    """An empty working folder with gaits/; opening the rig counts as a Ctrl-C (nothing moves)."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "gaits").mkdir()

    def open_rig(ctx, config):  # type: ignore[no-untyped-def]
        opened.append(config)
        raise KeyboardInterrupt

    monkeypatch.setattr(common, "open_rig", open_rig)
    return tmp_path


def _interrupted(result) -> None:  # type: ignore[no-untyped-def]
    """The command got as far as opening the rig (every check passed)."""
    assert result.exit_code == 130, result.output
    assert "resume with:" in result.stderr


# --- 1. refine with another reward does not overwrite the gait in place ------------------


def _searched_gait(path: Path, reward: str) -> Path:
    config = load_config(search_cwd=False)
    lines = ["format: 1", f"name: {path.stem}", "legs:"]
    lines += [f"  {leg}: [extend, contract]" for leg in config.legs]
    coefs = ", ".join(f"{k}: {v}" for k, v in preset(reward).coefficients.items())
    lines += ["step_delay: 0.1", f"reward: {{preset: {reward}, coefficients: {{{coefs}}}}}"]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_refine_refuses_another_reward_in_place(work: Path) -> None:
    gait = _searched_gait(work / "gaits" / "forward.yaml", "forward")
    before = gait.read_text()
    result = run("refine", str(gait), "--reward", "backward", *FAST)
    one_line_error(
        result,
        r"gaits/forward.yaml: searched for reward 'forward' \(a=1 e=-0.1 f=-0.1\), not "
        r"'backward' \(a=-1 e=-0.1 f=-0.1\);.*give --out FILE to write the refined gait elsewhere",
    )
    assert gait.read_text() == before and not (work / "logs").exists()
    # The same reward in place, or another one to another file, goes ahead.
    _interrupted(run("refine", str(gait), "--reward", "forward", *FAST))
    _interrupted(run("refine", str(gait), "-r", "backward", "--out", "gaits/b.yaml", *FAST))


# --- 2. resume keeps the logged settings --------------------------------------------------


@pytest.mark.parametrize(
    ("args", "pattern"),
    [
        (["--cycles", "5"], r"--cycles 5: the log .*s.jsonl was started with --cycles 1"),
        (["--step-delay", "0.2"], r"--step-delay 0.2: .* started with --step-delay 0.1"),
        (["--settle", "0.5"], r"--settle 0.5: .* started with --settle 0"),
        (["--rounds", "2"], r"--rounds 2: .* started with --rounds 1"),
        (["--measure-cycles", "2"], r"--measure-cycles 2: .* with --measure-cycles 5"),
        (["--measure-repeats", "1"], r"--measure-repeats 1: .* with --measure-repeats 3"),
        (
            ["--reward", "backward"],
            r"log is for reward 'forward' \(a=1 e=-0.1 f=-0.1\), not 'backward' "
            r"\(a=-1 e=-0.1 f=-0.1\); a resumed search keeps its logged settings",
        ),
        (["--coef", "a=2"], r"not 'custom' \(a=2\); a resumed search keeps"),
        (["--log", "other.jsonl"], r"--log other.jsonl: a resumed search appends to the log"),
        (["--gaits-dir", "gaits"], r"--gaits-dir: a resumed search writes the output file"),
    ],
)
def test_resume_refuses_options_that_change_the_logged_search(
    work: Path, opened: list[RobotConfig], args: list[str], pattern: str
) -> None:
    log = header_only_log(work / "s.jsonl")
    result = run("search", "--resume", str(log), *args)
    one_line_error(result, pattern)
    if "keeps" not in pattern and not args[0].endswith("dir") and args[0] != "--log":
        assert "a resumed search keeps its logged settings" in result.stderr
    assert not opened


def test_resume_accepts_options_equal_to_the_log(work: Path) -> None:
    log = header_only_log(work / "s.jsonl")
    same = ["--cycles", "1", "--step-delay", "0.1", "--settle", "0", "--rounds", "1"]
    same += ["--measure-cycles", "5", "--reward", "forward", "--log", "s.jsonl"]
    _interrupted(run("search", "--resume", str(log), *same))


# --- 3. malformed values, refused before anything moves ----------------------------------


@pytest.mark.parametrize(
    ("args", "pattern"),
    [
        (["--coef", "a=1,a=2"], r"--coef: coefficient 'a' given twice"),
        (["-r", "forward", "--settle", "nan"], r"--settle: value nan must be a finite number"),
        (["-r", "forward", "--settle", "inf"], r"--settle: value inf must be a finite"),
        (["-r", "forward", "--settle", "-1"], r"--settle: value -1 must be"),
        (["-r", "forward", "--step-delay", "inf"], r"--step-delay: value inf s is outside"),
        (["-r", "forward", "--step-delay", "nan"], r"--step-delay: value nan s is outside"),
        (["-r", "forward", "--step-delay", "0.001"], r"outside \[0.005, 10\] s"),
        (["-r", "forward", "--step-delay", "11"], r"--step-delay: value 11 s is outside"),
    ],
)
def test_bad_values_are_refused_before_the_robot_moves(
    work: Path, opened: list[RobotConfig], args: list[str], pattern: str
) -> None:
    one_line_error(run("search", *args), pattern)
    assert not opened and not (work / "logs").exists()


def test_refine_checks_settle_and_step_delay(work: Path) -> None:
    gait = _searched_gait(work / "gaits" / "forward.yaml", "forward")
    one_line_error(run("refine", str(gait), "--settle", "nan"), r"--settle: value nan")
    one_line_error(run("refine", str(gait), "--step-delay", "inf"), r"--step-delay: value inf")


# --- 4. --reward all with --resume ---------------------------------------------------------


def test_reward_all_with_resume_is_refused_plainly(work: Path) -> None:
    log = header_only_log(work / "s.jsonl")
    result = run("search", "--reward", "all", "--resume", str(log))
    one_line_error(result, r"--reward all cannot be combined with --resume \(a log holds one")
    assert "unknown preset" not in result.stderr


# --- 5. paths and seed from the log --------------------------------------------------------


def test_new_logs_store_absolute_paths_and_the_starting_folder(work: Path) -> None:
    config = load_config(search_cwd=False)
    plan = SearchPlan(
        reward=preset("forward"), cycles=1, step_delay=0.1, settle_time=0.0,
        start=neutral_pairs(config), rounds=1, legs=config.legs,
        primitives=config.primitive_names, out=Path("gaits/forward.yaml"),
        log=Path("n.jsonl"), command="refine", source_gait="gaits/forward.yaml",
    )  # fmt: skip
    with LogWriter.create(plan.log, plan.header(SimpleNamespace(config=config))):  # type: ignore[arg-type]
        pass
    header = json.loads((work / "n.jsonl").read_text().splitlines()[0])
    assert header["out"] == header["source_gait"] == str(work / "gaits" / "forward.yaml")
    assert header["started_in"] == str(work)
    os.chdir(work / "gaits")
    resumed = SearchPlan.from_log(read_log(Path("../n.jsonl")))
    assert resumed.out == work / "gaits" / "forward.yaml"


def test_resume_from_another_folder_finds_the_logged_output(work: Path) -> None:
    # A relative logged path is taken from the folder the search was started in.
    header_only_log(work / "s.jsonl", extra={"started_in": str(work)})
    (work / "sub").mkdir()
    os.chdir(work / "sub")
    _interrupted(run("search", "--resume", "../s.jsonl"))


def test_a_missing_logged_output_folder_is_worded_without_out(work: Path) -> None:
    log = header_only_log(work / "s.jsonl", out=str(work / "gone" / "forward.yaml"))
    result = run("search", "--resume", str(log))
    one_line_error(result, r"output file .*gone/forward.yaml \(named in the log\): folder")
    assert "--out " + str(work) not in result.stderr and "give --out FILE" in result.stderr


def test_resume_on_the_simulator_takes_the_seed_from_the_log(
    work: Path, opened: list[RobotConfig]
) -> None:
    log = header_only_log(work / "s.jsonl", seed=2)
    _interrupted(run("search", "--resume", str(log)))
    assert [c.sim.seed for c in opened] == [2]
    one_line_error(run("search", "--resume", str(log), "--seed", "3"), r"resume with --seed 2")


# --- 6./7. output fits 80 columns; coefficients as a=1 e=-0.1 ------------------------------


def _progress_line(width: int, rounds: int = 1) -> str:
    console = Console(width=width, file=io.StringIO(), color_system=None)
    progress = _Progress("turn-right", 196 * rounds, rounds, console=console)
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


def test_header_prints_compact_coefficients_and_whole_paths(
    work: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(common.console, "width", 80)  # tests otherwise print 200 wide
    deep = "logs/" + "/".join(["a-rather-long-folder-name"] * 4) + "/search.jsonl"
    result = run("search", "-r", "forward", *FAST, "--log", deep)
    _interrupted(result)
    assert "search 'forward' (a=1 e=-0.1 f=-0.1): 196 evaluations" in result.stdout
    assert "{" not in result.stdout
    assert deep in result.stdout  # one unbroken path, not wrapped at 80 columns
