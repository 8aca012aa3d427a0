"""`hsagait trace` and `hsagait measure` refusals and reports (issue 12): outputs checked before
the robot moves, path headers, letter sizes, library roles, no nan, one interrupt rule,
measure's per-gait store failures and a single run's unknown spread."""

from __future__ import annotations

import os
import shutil
import signal
from pathlib import Path

import pytest

from hsagait import measure as measure_module
from hsagait.cli import app as app_module
from hsagait.cli import common
from hsagait.config import RobotConfig, load_config
from hsagait.errors import GaitError, TraceError
from hsagait.gait import load_gait, save_gait
from hsagait.interfaces import Pose
from hsagait.trace.library import load_library
from hsagait.trace.log import PoseLog
from hsagait.trace.paths import letter_size_range, parse_csv
from hsagait.trace.scheduler import trace_closed_loop
from tests.cli import one_line_error, run
from tests.conftest import SHIPPED
from tests.trace.fakerig import CLEAN, fake_command_rigs, fake_rig, write_library

UNWRITABLE = "/proc" if os.geteuid() == 0 else None  # root writes through permission bits


@pytest.fixture
def fake(monkeypatch, tmp_path: Path):
    """Commands in tmp_path on a fake rig at the cage centre; ``fake`` lists the rigs built."""
    return fake_command_rigs(monkeypatch, tmp_path)


def _readonly(tmp_path: Path) -> str:
    if UNWRITABLE is not None:
        return UNWRITABLE
    folder = tmp_path / "ro"
    folder.mkdir(mode=0o555)
    return str(folder)


# --- item 1: trace outputs are checked before the robot moves --------------------------------


def test_trace_log_that_is_a_folder_is_refused_before_moving(fake, tmp_path: Path) -> None:
    (tmp_path / "adir").mkdir()
    one_line_error(
        run("trace", "letter", "N", "--size", "0.2", "--log", "adir"),
        r"^error: --log adir: adir is a folder; give a file name",
    )
    assert fake == []  # no rig was opened


def test_trace_log_in_an_unwritable_folder_is_refused_before_moving(fake, tmp_path: Path) -> None:
    folder = _readonly(tmp_path)
    one_line_error(
        run("trace", "letter", "N", "--size", "0.2", "--log", f"{folder}/t.csv"),
        rf"--log {folder}/t.csv: folder {folder} is not writable",
    )
    one_line_error(
        run("trace", "letter", "N", "--size", "0.2", "--plot", f"{folder}/t.png"),
        rf"--plot {folder}/t.png: folder {folder} is not writable",
    )
    assert fake == []


def test_trace_creates_a_missing_output_folder_and_says_so(fake, tmp_path: Path) -> None:
    result = run("trace", "letter", "N", "--size", "0.2", "--log", "out/n.csv")
    assert result.exit_code == 0, result.output
    assert "created folder out" in result.stderr and (tmp_path / "out" / "n.csv").is_file()


# --- item 4: only a header that is not numbers is skipped ------------------------------------


def test_a_malformed_first_row_is_not_taken_for_a_header() -> None:
    with pytest.raises(
        TraceError, match=r"p.csv: line 1: expected two numbers 'x,y', got '0.3;0.0'"
    ):
        parse_csv("0.3;0.0\n0.4,0\n0.5,0\n", "p.csv")
    with pytest.raises(TraceError, match=r"line 1: expected two numbers"):
        parse_csv("nan,y\n0.4,0\n0.5,0\n", "p.csv")
    assert parse_csv("x,y\n0.4,0\n0.5,0\n", "p.csv") == ((0.4, 0.0), (0.5, 0.0))
    assert parse_csv("# comment\nx_m, y_m\n0,0\n0.1,0\n", "p.csv") == ((0.0, 0.0), (0.1, 0.0))


def test_trace_path_with_a_malformed_first_row_is_refused(fake, tmp_path: Path) -> None:
    (tmp_path / "p.csv").write_text("0.3;0.0\n0.4,0\n0.5,0\n")
    one_line_error(run("trace", "path", "p.csv"), r"p.csv: line 1: expected two numbers")


# --- item 5: letter sizes that cannot work, and no nan -----------------------------------------


@pytest.mark.parametrize(
    ("size", "why"),
    [("0.001", "shorter than the drift tolerance"), ("0.55", "closer to the cage walls")],
)
def test_letter_sizes_that_cannot_work_are_refused_with_the_range(
    fake, size: str, why: str
) -> None:
    one_line_error(
        run("trace", "letter", "N", "--size", size),
        rf"--size: a letter N {size} m tall cannot be traced: .*{why}.*"
        r"use a height in \[0.050, 0.450\] m",
    )
    assert fake == []


def test_letter_size_range_follows_the_tolerance_and_the_cage(config: RobotConfig) -> None:
    low, high = letter_size_range("N", config.workspace, (0.05, 0.05, 0.05))
    assert (low, high) == pytest.approx((0.05, 0.45))
    low, high = letter_size_range("L", config.workspace, (0.02, 0.03, 0.05))
    assert low == pytest.approx(0.03 / 0.6) and high == pytest.approx(0.75 - 2 * 0.13)


def test_a_tolerance_that_leaves_no_letter_size_is_refused(fake) -> None:  # type: ignore[no-untyped-def]
    one_line_error(
        run("trace", "letter", "N", "--tolerance", "0.2", "0.2", "0.2"),
        r"--size: no letter N fits this cage with drift tolerance 0.2 m.*use a smaller --tolerance",
    )


def test_a_summary_without_poses_on_the_path_prints_no_nan() -> None:
    log = PoseLog(path=((0.0, 0.0), (0.1, 0.0)), mode="closed loop")
    text = "\n".join(log.summary().lines())
    assert "nan" not in text and "none measured" in text
    log.add(Pose(0.0, 0.0, 0.0, 0.0), "start", phase="approach", segment=0)
    text = "\n".join(log.summary().lines())
    assert "nan" not in text and "no pose on the path" in text


# --- item 6: each library gait is checked against its role -----------------------------------


def test_a_forward_gait_copied_to_turn_left_is_named(tmp_path: Path, config: RobotConfig) -> None:
    write_library(tmp_path)
    forward = load_gait(tmp_path / "forward.yaml", config)
    save_gait(forward.with_(reward={"preset": "forward"}), tmp_path / "turn-left.yaml")
    with pytest.raises(TraceError, match=r"turn-left.yaml: searched for reward 'forward'"):
        load_library(tmp_path, config)


def test_a_gait_moving_the_wrong_way_is_named(tmp_path: Path, config: RobotConfig) -> None:
    write_library(tmp_path)
    shutil.copy(tmp_path / "backward.yaml", tmp_path / "forward.yaml")
    with pytest.raises(
        TraceError, match=r"forward.yaml: its stored velocity moves -0.0020 m/cycle"
    ):
        load_library(tmp_path, config)
    write_library(tmp_path)
    shutil.copy(tmp_path / "forward.yaml", tmp_path / "turn-left.yaml")  # no preset: by motion
    with pytest.raises(TraceError, match=r"turn-left.yaml: its stored velocity moves"):
        load_library(tmp_path, config)


def test_the_shipped_library_passes_the_role_checks(repo: Path, config: RobotConfig) -> None:
    assert len(load_library(SHIPPED, config).gaits) == 6


# --- item 27: SIGTERM on a trace exits as on every command -----------------------------------


def test_sigterm_on_a_trace_exits_143(fake, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    from hsagait.trace import session as driver

    real = driver.play_steps
    count = {"n": 0}

    def play(*args, **kw):  # type: ignore[no-untyped-def]
        count["n"] += 1
        if count["n"] == 3:
            os.kill(os.getpid(), signal.SIGTERM)
        return real(*args, **kw)

    monkeypatch.setattr(driver, "play_steps", play)
    previous = signal.signal(signal.SIGTERM, app_module._terminate)
    try:
        result = run("trace", "letter", "N", "--size", "0.2")
    finally:
        signal.signal(signal.SIGTERM, previous)
        common.reset_interrupt()
    assert result.exit_code == 143, result.output
    assert "interrupted by SIGTERM: stopped, robot left safe" in result.stderr


# --- items 1 and 9: measure ------------------------------------------------------------------


def test_measure_into_an_unwritable_history_is_refused_before_moving(fake, tmp_path: Path) -> None:
    (tmp_path / "gaits" / ".history").write_text("not a folder\n")
    one_line_error(
        run("measure", "gaits/forward.yaml", "-n", "2", "-r", "2"),
        r"cannot keep the previous version of gaits/forward.yaml .*nothing was measured "
        r"\(to measure without storing, use --no-store\)",
    )
    assert fake == []


def test_measure_keeps_going_when_one_velocity_cannot_be_stored(
    fake, tmp_path: Path, monkeypatch
) -> None:
    real = measure_module.save_with_backup

    def fail_for_left(gait, out, keep=20):  # type: ignore[no-untyped-def]
        if Path(out).name == "left.yaml":
            raise GaitError(f"{out}: cannot write (No space left on device)")
        return real(gait, out, keep)

    monkeypatch.setattr(measure_module, "save_with_backup", fail_for_left)
    result = run("measure", "gaits/left.yaml", "gaits/right.yaml", "-n", "2", "-r", "2")
    assert result.exit_code == 1
    assert "left" in result.stdout and "right" in result.stdout  # both measured and printed
    assert "stored in gaits/right.yaml" in result.stdout
    assert (
        "error: gaits/left.yaml: velocity measured but not stored: gaits/left.yaml: cannot write"
        in result.stderr
    )
    assert "1 of 2 velocities not stored" in result.stderr


def test_one_run_has_no_spread(fake, tmp_path: Path) -> None:
    result = run("measure", "gaits/forward.yaml", "-n", "2", "-r", "1")
    assert result.exit_code == 0, result.output
    text = " ".join(result.stdout.split())  # the table title wraps
    assert "±" not in text and "(mean of one run: spread unknown)" in text
    assert "one run has no spread (none is stored)" in text
    gait = load_gait(tmp_path / "gaits" / "forward.yaml", load_config(search_cwd=False))
    assert gait.velocity is not None and gait.velocity.std is None
    assert "std" not in (tmp_path / "gaits" / "forward.yaml").read_text()


def test_closed_loop_still_traces_with_the_checked_library(tmp_path: Path, config) -> None:  # type: ignore[no-untyped-def]
    write_library(tmp_path)
    rig, _ = fake_rig(config, CLEAN, start=Pose(0.0, 0.0, 0.0, 0.0))
    result = trace_closed_loop(rig, ((0.0, 0.0), (0.1, 0.0)), load_library(tmp_path, config))
    assert result.summary.samples > 0
