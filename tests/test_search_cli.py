"""`hsagait search` / `hsagait refine` end to end on the simulator, and every refusal."""

from __future__ import annotations

import json
import re
import shlex
from pathlib import Path

import pytest

from hsagait.cli import common
from hsagait.cli import search as search_cli
from hsagait.cli.app import app
from hsagait.config import load_config
from hsagait.errors import SearchError
from hsagait.gait import gait_files, load_gait
from hsagait.reward import preset
from tests.cli import one_line_error, run, runner
from tests.conftest import SHIPPED
from tests.search_fakes import Interrupting, header_only_log

FAST = ["--cycles", "1", "--measure-cycles", "1", "--measure-repeats", "1"]


@pytest.fixture
def work(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """An empty working folder with gaits/ (no ./hsagait.yaml: the simulator is used)."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "gaits").mkdir()
    # Ground-truth poses for the longer runs (the default measures through the tracker).
    (tmp_path / "truth.yaml").write_text("sim: {pose: truth}\n")
    return tmp_path


@pytest.fixture(scope="module")
def searched(tmp_path_factory) -> tuple[Path, dict]:  # type: ignore[no-untyped-def]
    """One uninterrupted CLI search on the simulator (seed 1, turn-left, 1 cycle)."""
    tmp = tmp_path_factory.mktemp("searched")
    out = tmp / "turn-left.yaml"
    result = run(
        "search", "--reward", "turn-left", "--seed", "1", *FAST, "--out", str(out),
        "--log", str(tmp / "ref.jsonl"),
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    return out, {"output": result.stdout, "log": tmp / "ref.jsonl"}


def test_search_end_to_end_on_the_simulator(searched) -> None:  # type: ignore[no-untyped-def]
    out, info = searched
    config = load_config(search_cwd=False)
    gait = load_gait(out, config)
    assert gait.searched and gait.reward == preset("turn-left").to_dict()
    assert gait.velocity is not None and gait.provenance["evaluations"] == 196
    assert gait.provenance["seed"] == 1 and gait.provenance["log"] == str(info["log"])
    text = info["output"]
    for needle in (
        "chosen primitive pair per leg",
        "re-measured velocity",
        "pure motion",
        "gait written to",
        "search log:",
    ):
        assert needle in text
    for leg, (a, b) in gait.legs.items():
        assert re.search(rf"{leg}\W+{a}\W+{b}\W", text)
    lines = info["log"].read_text().splitlines()
    assert sum('"type":"evaluation"' in ln for ln in lines) == 196


def test_interrupted_cli_search_prints_the_resume_command_and_resumes_to_the_same_gait(
    work: Path,
    searched,
    monkeypatch: pytest.MonkeyPatch,  # type: ignore[no-untyped-def]
) -> None:
    real_open = common.open_rig

    def open_and_interrupt(ctx, config):  # type: ignore[no-untyped-def]
        rig = real_open(ctx, config)
        return rig.with_(robot=Interrupting(rig.robot, 200))  # a Ctrl-C in evaluation 66

    monkeypatch.setattr(common, "open_rig", open_and_interrupt)
    result = run("search", "--reward", "turn-left", "--seed", "1", *FAST, "--out", "tl.yaml")
    assert result.exit_code == 130, result.output
    assert "Traceback" not in result.output
    match = re.search(r"resume with: (.+)", result.stderr)
    assert match, result.stderr
    command = shlex.split(match.group(1))
    assert command[:3] == ["hsagait", "search", "--resume"] and "--seed" in command
    log = Path(command[3])
    assert log.parent == Path("logs") and log.exists()
    records = [json.loads(x) for x in log.read_text().splitlines()]
    assert records[-1]["type"] == "interrupted"
    assert not Path("tl.yaml").exists()

    monkeypatch.setattr(common, "open_rig", real_open)
    resumed = run(*command[1:])
    assert resumed.exit_code == 0, resumed.output
    assert "66 replayed from the log" in resumed.stdout
    ref, _ = searched
    config = load_config(search_cwd=False)
    assert load_gait(Path("tl.yaml"), config).legs == load_gait(ref, config).legs
    again = run(*command[1:])
    one_line_error(again, "already finished")


def test_refine_writes_rewards_per_round_and_keeps_the_old_file(work: Path, searched) -> None:  # type: ignore[no-untyped-def]
    ref, _ = searched
    target = work / "gaits" / "turn-left.yaml"
    target.write_text(ref.read_text())
    result = run(
        "--config", "truth.yaml", "refine", str(target), "--rounds", "2", "--method", "paper",
        "--replace", *FAST,
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    assert "reward per round" in result.stdout
    for k in (1, 2):
        row = rf"^\W*{k}\W+196\W+\d\.\d{{4}}\W+\d\.\d{{4}}\W*$"  # evaluations, before, after
        assert re.search(row, result.stdout, re.MULTILINE), result.stdout
    assert "previous version kept as" in result.stdout
    history = list((work / "gaits" / ".history").glob("turn-left.*.yaml"))
    assert len(history) == 1 and history[0].read_text() == ref.read_text()
    assert gait_files(work / "gaits") == [target]
    gait = load_gait(target, load_config(search_cwd=False))
    assert gait.provenance["command"] == "refine" and gait.provenance["rounds"] == 2
    assert gait.provenance["evaluations"] == 392


def test_reward_all_writes_the_six_gait_library(
    work: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(common.console, "width", 80)  # the summary must fit a plain terminal
    result = run("--config", "truth.yaml", "search", "--reward", "all", "--seed", "2", *FAST)
    assert result.exit_code == 0, result.output
    names = sorted(p.name for p in gait_files(work / "gaits"))
    assert names == sorted(
        f"{p}.yaml" for p in ("forward", "backward", "left", "right", "turn-left", "turn-right")
    )
    assert len(list((work / "logs").glob("search-*.jsonl"))) == 6
    # One closing table of the six (fits 80 columns), and a total over the whole run.
    text = result.stdout
    table = text[text.index("gait library in gaits/") : text.index("re-measured velocity per")]
    table = table.splitlines()
    config = load_config(search_cwd=False)
    for name in ("forward", "backward", "left", "right", "turn-left", "turn-right"):
        gait = load_gait(work / "gaits" / f"{name}.yaml", config)
        row = next(ln for ln in table if ln.startswith(f"{name} "))
        assert row.split()[-1] == f"{name}.yaml"
        assert gait.velocity is not None
        assert f"{gait.velocity.mean[2]:+.3f}" in row  # the re-measured θ per cycle
        r = preset(name).of_velocity(gait.velocity.mean, config.body_length)
        assert f"{r:+.4f}" in row
    assert len(table) == 9 and all(len(ln) <= 80 for ln in table), table
    assert text.count("time for '") == 6
    total = re.search(r"^total time (\d+\.\d) s for 6 presets$", text, re.MULTILINE)
    parts = [float(x) for x in re.findall(r"^time for '[a-z-]+' (\d+\.\d) s$", text, re.M)]
    assert total and float(total.group(1)) >= sum(parts) - 0.3, text


# --- refusals: one line, exit 1, no traceback, nothing moved -------------------------------


@pytest.mark.parametrize(
    ("args", "pattern"),
    [
        (["--reward", "fowrard"], r"unknown preset 'fowrard' \(did you mean 'forward'\?\)"),
        (["--coef", "a=1,e"], r"--coef: malformed 'e'; expected name=value with names a, b, c"),
        (["--coef", "a=1,q=2"], r"unknown coefficient 'q'.*allowed: a, b, c, d, e, f"),
        ([], r"no reward given"),
        (["--reward", "all", "--coef", "a=1"], r"takes no --coef"),
        (["--reward", "forward", "--rounds", "0"], r"--rounds: value 0"),
    ],
)
def test_search_refusals(work: Path, args: list[str], pattern: str) -> None:
    result = run("search", *args)
    one_line_error(result, pattern)
    assert not (work / "logs").exists()  # refused before the robot moved or a log was opened


def test_unwritable_output_folder(work: Path) -> None:
    locked = work / "locked"
    locked.mkdir(mode=0o555)
    # Root writes through permission bits (CI runs as root); nobody creates files in /proc.
    folder = "/proc" if __import__("os").geteuid() == 0 else "locked"
    result = run("search", "--reward", "forward", "--out", f"{folder}/f.yaml")
    one_line_error(result, f"folder {folder} is not writable")
    assert not (work / "logs").exists()


def test_output_path_that_is_a_folder(work: Path) -> None:
    one_line_error(run("search", "--reward", "forward", "--out", "gaits"), "is a folder")


def test_refine_refuses_a_raw_steps_gait(work: Path, repo: Path) -> None:
    result = run("refine", str(SHIPPED / "handcrafted.yaml"))
    one_line_error(result, r"has 11 raw steps, not primitive pairs; refine works on searched")


@pytest.mark.parametrize(
    ("make", "args", "pattern"),
    [
        (lambda p: p.write_text("not json\n"), [], r"not an hsagait search log"),
        (lambda p: p.write_text('{"hello": 1}\n'), [], r"not an hsagait search log"),
        (lambda p: p.write_text(""), [], r"empty search log"),
        (
            lambda p: p.write_text(
                header_only_log(p.with_suffix(".x")).read_text() + "{oops\n{}\n"
            ),
            [],
            r"line 2 is not valid JSON: the log is corrupt",
        ),
        (header_only_log, ["--reward", "backward"], r"log is for reward 'forward'"),
        (header_only_log, ["--seed", "5"], r"seed 0, this is seed 5; resume with --seed 0"),
        (header_only_log, ["--robot", "hsabot"], r"written on robot 'sim', this is 'hsabot'"),
        (
            lambda p: header_only_log(p, config_fingerprint="0123456789abcdef"),
            [],
            r"another robot config \(fingerprint 0123456789abcdef",
        ),
    ],
)
def test_resume_refusals(work: Path, make, args: list[str], pattern: str) -> None:  # type: ignore[no-untyped-def]
    log = work / "s.jsonl"
    make(log)
    one_line_error(run("search", "--resume", str(log), *args), pattern)


@pytest.mark.parametrize(
    ("error", "line"),
    [
        (SearchError("servo bus lost"), "error: servo bus lost"),
        (
            RuntimeError("boom"),
            "error: unexpected RuntimeError: boom (run with --verbose for details)",
        ),
    ],
)
def test_a_failed_search_names_the_error_and_how_to_resume(
    work: Path, monkeypatch: pytest.MonkeyPatch, error: Exception, line: str
) -> None:
    def fail(rig, plan, **kw):  # type: ignore[no-untyped-def]
        header_only_log(plan.log)
        kw["on_log"](plan.log)  # the log this run opened
        raise error

    monkeypatch.setattr(search_cli, "run_search", fail)
    result = run("search", "--reward", "forward", "--seed", "2", *FAST, "--log", "s.jsonl")
    assert result.exit_code == 1, result.output
    assert "Traceback" not in result.output
    assert result.stderr.splitlines()[-2:] == [
        line,
        "robot sent to neutral; log kept: s.jsonl; "
        "resume with: hsagait search --resume s.jsonl --seed 2",
    ]


def test_resume_refuses_a_missing_log(work: Path) -> None:
    one_line_error(run("search", "--resume", "nope.jsonl"), r"nope.jsonl: search log not found")


def test_resume_with_another_config_is_refused(work: Path) -> None:
    log = header_only_log(work / "s.jsonl")
    (work / "other.yaml").write_text("travel_limit: 0.7\n")
    result = run("--config", "other.yaml", "search", "--resume", str(log))
    one_line_error(result, r"another robot config")


def test_hardware_style_pause_prompts_the_user(work: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A rig without recenter (as on hardware): the CLI asks the user; no answer stops safely."""
    real_open = common.open_rig

    def open_near_wall(ctx, config):  # type: ignore[no-untyped-def]
        rig = real_open(ctx, config)
        cx, cy = config.workspace.center
        rig.sim.place((cx + config.workspace.size / 2 - 0.04, cy), 0.0)
        return rig.with_(recenter=None)

    monkeypatch.setattr(common, "open_rig", open_near_wall)
    result = runner.invoke(
        app, ["search", "--reward", "forward", *FAST, "--log", "s.jsonl"], input="\n"
    )
    assert result.exit_code == 130, result.output
    assert result.stderr.count("search paused: robot near the cage wall") == 2
    assert "Move the robot back to the cage centre" in result.stderr
    assert "resume with: hsagait search --resume s.jsonl" in result.stderr
    records = [json.loads(x) for x in Path("s.jsonl").read_text().splitlines()]
    assert [r["action"] for r in records if r["type"] == "workspace"] == ["user"]
    assert records[-1]["type"] == "interrupted"


def test_log_path_problems_are_refused_before_the_robot_moves(work: Path) -> None:
    (work / "taken.jsonl").write_text("x\n")
    one_line_error(run("search", "-r", "forward", "--log", "taken.jsonl"), "already exists")
    (work / "afile").write_text("")
    one_line_error(
        run("search", "-r", "forward", "--log", "afile/s.jsonl"), "afile is a file, not a folder"
    )
    assert not (work / "gaits" / "forward.yaml").exists()
