"""The live view (hsagait.view, docs/view.md): runs recorded to .rrd, read back with Rerun's
own query API, and checked against the run's own log."""

from __future__ import annotations

import json
import sys
import threading
from pathlib import Path

import pytest

from hsagait.cli.app import bare_view_flag
from hsagait.interfaces import Pose
from tests.cli import one_line_error, run
from tests.conftest import SHIPPED

rr = pytest.importorskip("rerun")
FAST = ["--cycles", "1", "--measure-cycles", "1", "--measure-repeats", "1"]


def recording(path: Path, index: str):  # type: ignore[no-untyped-def]
    """The recording at ``path`` as one Arrow table on timeline ``index`` (Rerun's catalog
    server, on the loopback interface, reads the .rrd)."""
    with rr.server.Server(datasets={"run": [str(path)]}) as server:
        dataset = server.client().get_dataset("run")
        return dataset.reader(index=index).to_arrow_table()


def column(table, entity: str, component: str) -> list:  # type: ignore[no-untyped-def]
    return table.column(f"{entity}:{component}").to_pylist()


@pytest.fixture
def work(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "gaits").mkdir()
    return tmp_path


@pytest.fixture(scope="module")
def searched(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A short search on the simulator, watched: its log s.jsonl and recording s.rrd."""
    folder = tmp_path_factory.mktemp("viewed")
    (folder / "gaits").mkdir()
    with pytest.MonkeyPatch.context() as patch:
        patch.chdir(folder)
        result = run("search", "--reward", "forward", *FAST, "--log", "s.jsonl", "--view", "s.rrd")
    assert result.exit_code == 0, result.output
    assert "records sent to s.rrd" in result.stderr
    return folder


def test_a_search_recording_holds_the_logged_rewards_poses_and_frames(searched: Path) -> None:
    logged = [json.loads(x) for x in (searched / "s.jsonl").read_text().splitlines()]
    evaluations = [r for r in logged if r["type"] == "evaluation"]

    by_evaluation = recording(searched / "s.rrd", "evaluation")
    rewards = [v[0] for v in column(by_evaluation, "/search/forward/reward", "Scalars:scalars")]
    assert rewards == [e["reward"] for e in evaluations]  # every one, in order, exactly
    best = [v[0] for v in column(by_evaluation, "/search/forward/best", "Scalars:scalars")]
    assert best[-1] == evaluations[-1]["best_reward"]

    by_time = recording(searched / "s.rrd", "rig_time")
    names = set(by_time.column_names)
    for entity in ("/camera/image", "/camera/tags", "/table/robot", "/table/trail", "/table/cage"):
        assert any(n.startswith(entity + ":") for n in names), entity
    # A pose the search logged (the end of evaluation 10) is a robot position on the table.
    x, y, _, t = evaluations[10]["end"]
    times = [d.total_seconds() for d in by_time.column("rig_time").to_pylist()]
    positions = column(by_time, "/table/robot", "Points2D:positions")
    shown = [p[0] for tt, p in zip(times, positions, strict=True) if p and abs(tt - t) < 1e-6]
    assert shown and shown[0] == pytest.approx([x, y], abs=1e-6)  # float32 in Rerun


def test_play_shows_the_servo_states_it_applies(work: Path, repo_gaits: Path) -> None:
    gait = repo_gaits / "handcrafted.yaml"
    result = run("play", str(gait), "--cycles", "1", "--view", "p.rrd")
    assert result.exit_code == 0, result.output
    table = recording(work / "p.rrd", "rig_time")
    steps = [v for v in column(table, "/robot/servos", "Scalars:scalars") if v]
    assert len(steps) >= 11 and all(len(v) == 16 for v in steps)  # the gait's 11 steps
    assert {round(s, 6) for v in steps for s in v} <= {0.0, 0.1, 0.5, 0.9, 1.0}


def test_view_replays_a_search_log(work: Path, searched: Path) -> None:
    result = run("view", str(searched / "s.jsonl"), "--save", "again.rrd")
    assert result.exit_code == 0, result.output
    assert "replayed 196 evaluations from" in result.stdout
    logged = [json.loads(x) for x in (searched / "s.jsonl").read_text().splitlines()]
    table = recording(work / "again.rrd", "evaluation")
    rewards = [v[0] for v in column(table, "/search/forward/reward", "Scalars:scalars")]
    assert rewards == [r["reward"] for r in logged if r["type"] == "evaluation"]


def test_without_rerun_the_view_is_a_one_line_error_naming_the_extra(
    work: Path, repo: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, "rerun", None)  # import rerun now fails
    result = run("play", str(SHIPPED / "handcrafted.yaml"), "--view", "p.rrd")
    one_line_error(
        result, r"needs rerun-sdk: install the 'view' extra \(pip install -e '\.\[view\]'\)"
    )


def test_a_view_target_must_be_an_rrd_file(work: Path, repo: Path) -> None:
    gait = str(SHIPPED / "handcrafted.yaml")
    one_line_error(run("view", "nothing.txt"), r"expected a search log \(.jsonl\) or a pose log")
    one_line_error(run("view", "s.jsonl", "--save", "x.png"), r"must end in \.rrd")
    (work / "afile").write_text("")
    one_line_error(
        run("play", gait, "--view", "afile/p.rrd"), r"--view afile/p.rrd: afile is a file, not a"
    )


def test_bare_view_means_spawn_and_a_recording_name_is_kept() -> None:
    assert bare_view_flag(["play", "g.yaml", "--view"]) == ["play", "g.yaml", "--view=spawn"]
    assert bare_view_flag(["play", "--view", "g.yaml"]) == ["play", "--view=spawn", "g.yaml"]
    assert bare_view_flag(["search", "--view", "run.rrd"]) == ["search", "--view", "run.rrd"]
    assert bare_view_flag(["x", "--", "--view"]) == ["x", "--", "--view"]


def test_a_stalled_viewer_drops_records_and_never_blocks_the_run(work: Path, config) -> None:  # type: ignore[no-untyped-def]
    from hsagait.view import View, ViewSettings

    view = View("stall.rrd", config, settings=ViewSettings(queue_size=2))
    gate = threading.Event()
    original = view._log_pose

    def stalled(*args: object) -> None:
        gate.wait(10.0)  # the viewer (here: the worker) is stuck
        original(*args)  # type: ignore[arg-type]

    view._log_pose = stalled  # type: ignore[method-assign]
    for k in range(50):  # put_nowait: each returns at once, whatever the worker does
        view.pose(Pose(0.45, 0.0, 0.0, float(k)))
    assert view.dropped >= 47  # at most one being handled and two queued
    gate.set()
    view.close()
    assert view.sent <= 3
