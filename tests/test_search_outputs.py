"""`hsagait search` and `refine` outputs (issue 12): folders made and said, unique logs, a resume
hint for this run's own log only, output locks, a better gait kept, interrupts, the summary's
terms. On the fast history-dependent fake rig (tests/search_fakes.py) through the CLI."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from hsagait.cli import app as app_module
from hsagait.cli import common
from hsagait.config import RobotConfig
from hsagait.fileio import OutputLock
from hsagait.gait import load_gait, save_gait
from hsagait.search import plan as plan_module
from hsagait.search.log import LogHeader, LogWriter, read_log
from tests.cli import one_line_error, run
from tests.conftest import REPO
from tests.search_fakes import header_only_log, transition_rig

FAST = ["--cycles", "1", "--measure-cycles", "1", "--measure-repeats", "2"]


@pytest.fixture
def empty(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """An empty folder (no gaits/, no logs/) and the fake rig for every command."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(common, "make_rig", lambda config: transition_rig(config=config))
    return tmp_path


# --- item 3: default and explicit output folders are created, and the command says so --------


def test_search_in_an_empty_folder_creates_gaits_and_logs(empty: Path) -> None:
    result = run("search", "--reward", "forward", *FAST)
    assert result.exit_code == 0, result.output
    assert (empty / "gaits" / "forward.yaml").is_file()
    assert len(list((empty / "logs").glob("search-forward-*.jsonl"))) == 1
    assert "created folder gaits" in result.stderr and "created folder logs" in result.stderr


def test_an_explicit_missing_output_folder_is_created_and_said(empty: Path) -> None:
    result = run("search", "--reward", "forward", *FAST, "--out", "new/deep/f.yaml")
    assert result.exit_code == 0, result.output
    assert (empty / "new" / "deep" / "f.yaml").is_file()
    assert "created folder new" in result.stderr


def test_reward_all_problems_name_no_flag_that_was_not_given(empty: Path) -> None:
    (empty / "gaits").write_text("a file where the folder should be\n")
    text = one_line_error(run("search", "--reward", "all", *FAST), r"gaits is a file")
    assert "--out" not in text and text.startswith("error: output file gaits/forward.yaml")


# --- item 2: unique logs, the resume hint names this run's own log, a lock on the output -----


def test_default_log_names_are_unique_within_a_second(
    empty: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    class Frozen:  # every call in the same millisecond
        @staticmethod
        def now(tz=None):  # type: ignore[no-untyped-def]
            import datetime as dt

            return dt.datetime(2026, 1, 2, 3, 4, 5, 6000, tzinfo=tz)

    monkeypatch.setattr(plan_module, "datetime", Frozen)
    for _ in range(2):
        assert run("search", "--reward", "forward", *FAST, "--replace").exit_code == 0
    logs = sorted(p.name for p in (empty / "logs").glob("*.jsonl"))  # beside them, their plots
    assert logs == [
        "search-forward-20260102-030405-006-1.jsonl",
        "search-forward-20260102-030405-006.jsonl",
    ]


def test_a_taken_default_log_name_gets_a_suffix(tmp_path: Path, config: RobotConfig) -> None:
    path = header_only_log(tmp_path / "search-forward-x.jsonl")
    header = LogHeader.from_json(
        __import__("json").loads(path.read_text().splitlines()[0]), str(path)
    )
    with LogWriter.create(path, header, unique=True) as writer:
        assert writer.path == tmp_path / "search-forward-x-1.jsonl"
    with pytest.raises(Exception, match="already exists"):
        LogWriter.create(path, header)


def test_a_search_that_cannot_open_its_log_prints_no_resume_hint_for_another_log(
    empty: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The log name was taken after planning (another search started in the same moment):
    refused, and no resume command for the other search's log."""
    (empty / "logs").mkdir()
    other = empty / "logs" / "s.jsonl"
    real_check = plan_module.check_log_path

    def check_then_taken(log, label=None):  # type: ignore[no-untyped-def]
        made = real_check(log, label)
        header_only_log(other)  # the other search creates it now
        return made

    monkeypatch.setattr(plan_module, "check_log_path", check_then_taken)
    result = run("search", "--reward", "forward", *FAST, "--log", str(other))
    assert result.exit_code == 1
    assert "already exists" in result.stderr
    assert "resume with" not in result.stderr


def test_a_second_search_on_the_same_output_is_refused_before_the_rig_opens(
    empty: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    (empty / "gaits").mkdir()
    opened: list[object] = []
    monkeypatch.setattr(common, "make_rig", lambda config: opened.append(1))
    with OutputLock.acquire(empty / "gaits" / "forward.yaml", "test", RuntimeError):  # type: ignore[arg-type]
        result = run("search", "--reward", "forward", *FAST)
    one_line_error(result, rf"gaits/forward.yaml is being written by process {os.getpid()}")
    assert not opened
    assert not (empty / "gaits" / "forward.yaml.lock").exists()  # released with its holder


def test_a_lock_left_by_a_killed_search_does_not_block(empty: Path) -> None:
    (empty / "gaits").mkdir()
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys, time; from hsagait.fileio import OutputLock; "
            "OutputLock.acquire(sys.argv[1], 'x', RuntimeError); print('held', flush=True); "
            "time.sleep(60)",
            str(empty / "gaits" / "forward.yaml"),
        ],
        stdout=subprocess.PIPE,
        env={**os.environ, "PYTHONPATH": str(REPO)},
    )
    try:
        assert holder.stdout is not None and holder.stdout.readline().strip() == b"held"
        result = run("search", "--reward", "forward", *FAST)
        assert result.exit_code == 1 and f"process {holder.pid}" in result.stderr
    finally:
        holder.kill()  # as kill -9 would: the lock file stays, its lock goes
        holder.wait()
    assert (empty / "gaits" / "forward.yaml.lock").exists()
    assert run("search", "--reward", "forward", *FAST).exit_code == 0


# --- item 10: a search never silently replaces a better gait --------------------------------


def _search(*args: str) -> str:
    result = run("search", "--reward", "forward", *FAST, *args)
    assert result.exit_code == 0, result.output
    return result.stdout


def test_a_worse_new_gait_does_not_replace_the_better_one(empty: Path, config) -> None:  # type: ignore[no-untyped-def]
    _search()  # a whole search: the champion
    out = empty / "gaits" / "forward.yaml"
    champion = load_gait(out, config)
    # Three evaluations from scratch find a worse gait; the champion is measured again beside
    # it (not judged by its stored velocity) and stays.
    second = run("search", "--reward", "forward", *FAST, "--budget", "3", "--no-hint")
    assert second.exit_code == 0, second.output
    text = second.stdout
    assert "not replaced: the gait already in gaits/forward.yaml scores" in text
    assert "(measured now, beside the new one, same reward)" in text
    assert "the better one stays active" in text and "--replace" in text
    stayed = load_gait(out, config)
    assert stayed.with_(online=champion.online) == champion  # its searched fields untouched
    # The runs it was measured with beside the new gait went into its online estimate.
    assert champion.online is not None and champion.online.interleaved is not None
    assert stayed.online is not None and stayed.online.interleaved is not None
    assert stayed.online.interleaved.cycles == champion.online.interleaved.cycles + 2
    assert "online velocities updated (steady/all cycles added): forward +1/2" in second.stderr
    candidate = re.search(r"New gait written to (\S+) ", text)
    assert candidate and Path(candidate.group(1)).parent == Path("gaits/.history")
    assert load_gait(Path(candidate.group(1)), config).legs != champion.legs
    # --replace makes the new one active (the old one kept in .history/).
    text = _search("--budget", "3", "--no-hint", "--replace")
    assert "gait written to gaits/forward.yaml" in text and "previous version kept" in text
    assert load_gait(out, config) != champion


def test_a_better_new_gait_replaces_the_old_one(empty: Path, config) -> None:  # type: ignore[no-untyped-def]
    _search("--budget", "3", "--no-hint")
    out = empty / "gaits" / "forward.yaml"
    old = load_gait(out, config)
    assert old.velocity is not None
    # A stored velocity better than the gait walks does not save it: it is measured again.
    x, y, th = old.velocity.mean
    save_gait(old.with_(velocity=old.velocity.__class__((x + 0.01, y, th), None, 1)), out)
    text = _search("--no-hint")
    assert "gait written to gaits/forward.yaml (it scores" in text
    assert "measured now, beside the new one)" in text
    assert load_gait(out, config).legs != old.legs


# --- items 27 and 28: interrupts follow one rule; the summary explains its terms -------------


@pytest.mark.parametrize(
    ("sigterm", "code", "word"),
    [(False, 130, "interrupted"), (True, 143, "interrupted by SIGTERM")],
)
def test_search_interrupts_exit_like_every_command(
    empty: Path, monkeypatch: pytest.MonkeyPatch, sigterm: bool, code: int, word: str
) -> None:
    def stop(config):  # type: ignore[no-untyped-def]
        rig = transition_rig(config=config)
        robot = rig.robot
        count = {"n": 0}

        class Stopping:
            def apply(self, states):  # type: ignore[no-untyped-def]
                count["n"] += 1
                if count["n"] == 50:
                    if sigterm:
                        os.kill(os.getpid(), signal.SIGTERM)
                    raise KeyboardInterrupt
                robot.apply(states)

            def __getattr__(self, name):  # type: ignore[no-untyped-def]
                return getattr(robot, name)

        return rig.with_(robot=Stopping())

    monkeypatch.setattr(common, "make_rig", stop)
    previous = signal.signal(signal.SIGTERM, app_module._terminate)
    try:
        result = run("search", "--reward", "forward", *FAST)
    finally:
        signal.signal(signal.SIGTERM, previous)
        common.reset_interrupt()
    assert result.exit_code == code, result.output
    assert re.search(rf"^{word}: robot sent to neutral; log kept: logs/", result.stderr, re.M)
    assert "resume with: hsagait search --resume logs/" in result.stderr


def test_the_summary_explains_ratio_and_workspace_pauses(empty: Path) -> None:
    text = _search()
    assert "ratio" in text and "wall time per second of gait playing" in text
    assert "times the robot was brought back from near a wall or a lost tag" in text
    docs = (REPO / "docs" / "search.md").read_text()
    assert "**ratio**" in docs and "**workspace pauses**" in docs


def test_the_library_table_marks_the_kept_gaits_with_the_measurement_that_kept_them(
    empty: Path,
) -> None:
    first = run("search", "--reward", "all", *FAST)
    assert first.exit_code == 0, first.output
    again = run("search", "--reward", "all", *FAST, "--budget", "3", "--no-hint")
    assert again.exit_code == 0, again.output
    kept = [ln for ln in again.stdout.splitlines() if "(kept)" in ln and ".yaml" in ln]
    assert kept, again.stdout  # three evaluations from scratch lose to a whole search
    assert "measured beside it, and stays active (that measurement shown)" in again.stdout
    # The kept row's reward is the one the old gait scored beside the new one.
    pattern = r"gait already in gaits/(\S+)\.yaml scores ([+-][\d.]+)"
    scored = dict(re.findall(pattern, again.stdout))
    for row in kept:
        preset, *_, reward, _file, _mark = row.split()
        assert scored[preset] == reward, (row, scored)


def test_a_model_search_that_settles_says_so_and_stops_there(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A noiseless robot: the refinement settles before the budget; the heading said "at
    most", the summary says where it stopped and what robot time that left, the log holds
    exactly the evaluations run and is finished (a budget under two rounds: one attempt)."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(
        common, "make_rig", lambda config: transition_rig(config=config, noise=0.0, wear=0.0)
    )
    result = run("search", "--reward", "forward", *FAST, "--budget", "391", "--no-hint")
    assert result.exit_code == 0, result.output
    assert "at most 391 evaluations" in result.stdout
    pattern = r"settled after (\d+) of 391 evaluations: .* \((\d+) evaluations, (\d+) s"
    found = re.search(pattern, result.stdout)
    assert found, result.stdout
    done, left, seconds = (int(g) for g in found.groups())
    assert done < 391 and left == 391 - done and seconds == round(left * 0.3)
    (log,) = (tmp_path / "logs").glob("*.jsonl")
    logged = read_log(log)
    assert len(logged.evaluations) == done and logged.finished
    again = run("search", "--resume", str(log))
    assert again.exit_code == 1 and "already finished" in again.stderr
