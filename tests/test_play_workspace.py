"""`play` and `measure` keep to the cage as the search does (issue 33.3): a long run pauses
near a wall (the simulator carries the robot back, a rig that cannot stops and says so), the
cycles played into the wall's margin never enter a velocity or an online estimate, and a
measure run that reaches the wall is repeated. On the kinematic fake robot, held back by the
cage walls (so that cycles against a wall would show as a slower gait)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import pytest

from hsagait.cli import common
from hsagait.config import RobotConfig
from hsagait.gait import load_gait
from hsagait.interfaces import Pose
from hsagait.measure import measure_gait, play_gait
from hsagait.rig import Rig
from hsagait.workspace import RunCut, WorkspaceGuard
from tests.cli import run
from tests.fakes import KinematicRobot
from tests.trace.fakerig import CLEAN, fake_rig, write_library

FAST = dict(CLEAN, forward=(0.02, 0.0, 0.0))  # 2 cm per cycle: the wall in 14 cycles
BODY = 0.05  # m from a wall to the body centre of a robot pressed against it


def walled(config: RobotConfig, *, recenter: bool) -> Rig:
    """The fake rig at the cage centre, its robot stopped by the walls; with ``recenter``
    the rig carries it back to the centre as the simulator does."""
    cx, cy = config.workspace.center
    rig, _ = fake_rig(config, FAST, start=Pose(cx, cy, 0.0, 0.0))
    robot = rig.robot
    assert isinstance(robot, KinematicRobot)
    reach = config.workspace.size / 2 - BODY
    apply = robot.apply

    def against_the_walls(states: Sequence[float]) -> None:
        apply(states)
        robot.x = min(max(robot.x, cx - reach), cx + reach)
        robot.y = min(max(robot.y, cy - reach), cy + reach)

    robot.apply = against_the_walls  # type: ignore[method-assign]
    if not recenter:
        return rig

    def back_to_the_centre() -> None:
        robot.x, robot.y = cx, cy

    return rig.with_(recenter=back_to_the_centre)


def _forward(tmp_path: Path, config: RobotConfig):  # type: ignore[no-untyped-def]
    write_library(tmp_path, FAST)
    return load_gait(tmp_path / "forward.yaml", config)


def test_walk_stops_at_the_margin_and_measures_the_cycles_before(
    tmp_path: Path, config: RobotConfig
) -> None:
    rig = walled(config, recenter=False)
    guard = WorkspaceGuard(rig)
    with pytest.raises(RunCut) as cut:
        guard.walk(_forward(tmp_path, config), 100, 0.1, guard.ready())
    # 0.275 m of room: the 14th cycle ends 0.28 m out, within the 0.1 m margin.
    assert cut.value.played == 14
    assert cut.value.kept is not None and cut.value.kept.cycles == 13
    assert cut.value.kept.per_cycle == pytest.approx((0.02, 0.0, 0.0))
    assert cut.value.pause.distance == pytest.approx(0.095)
    assert "came within 0.095 m of the cage wall" in str(cut.value)


def test_walk_far_from_the_walls_reads_no_pose_until_its_end(
    tmp_path: Path, config: RobotConfig
) -> None:
    """A run of 10 cycles at the centre is played as before: start and end poses only."""
    rig = walled(config, recenter=False)
    reads = []
    poses = rig.poses

    class Counted:
        def pose(self) -> Pose:
            reads.append(1)
            return poses.pose()

        def close(self) -> None:
            poses.close()

    rig = rig.with_(poses=Counted())
    guard = WorkspaceGuard(rig)
    gait = load_gait(write_library(tmp_path, FAST) / "left.yaml", config)
    start = guard.ready()
    m = guard.walk(gait, 10, 0.1, start)
    assert len(reads) == 2 and m.per_cycle == pytest.approx((0.0, 0.002, 0.0))


def test_play_on_the_simulator_recentres_and_keeps_the_wall_out(
    tmp_path: Path, config: RobotConfig
) -> None:
    rig = walled(config, recenter=True)
    pauses = []
    played = play_gait(
        rig, _forward(tmp_path, config), 100, 0.1, on_pause=lambda p, a: pauses.append(a)
    )
    assert played.stopped is None and played.cycles == 100
    assert pauses and set(pauses) == {"recenter"}
    assert played.cut == len(pauses)  # one cycle into the margin before each pause
    assert played.measured + played.cut == 100
    # Every cycle counted moved the full 2 cm: none was against the wall.
    assert all(r.per_cycle == pytest.approx((0.02, 0.0, 0.0)) for r in played.runs)
    assert played.per_cycle == pytest.approx((0.02, 0.0, 0.0))
    # Runs as long as the measured ones (4 cycles), back to back; fresh after each pause.
    assert max(r.cycles for r in played.runs) == 4
    assert sum(played.fresh) == len(pauses) + 1


def test_measure_repeats_a_run_that_reaches_the_wall(tmp_path: Path, config: RobotConfig) -> None:
    rig = walled(config, recenter=True)
    pauses = []
    velocity, runs = measure_gait(
        rig, _forward(tmp_path, config), cycles=10, repeats=5, step_delay=0.1,
        on_pause=lambda p, a: pauses.append(p.reason),
    )  # fmt: skip
    assert len(runs) == 5 and all(r.cycles == 10 for r in runs)
    assert velocity.mean == pytest.approx((0.02, 0.0, 0.0))
    assert velocity.std == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)
    assert pauses and all("run repeated" in reason for reason in pauses)


@pytest.fixture
def walled_commands(monkeypatch: pytest.MonkeyPatch, tmp_path: Path):  # type: ignore[no-untyped-def]
    """Commands in tmp_path on walled fake rigs (``recenter`` switched by the test)."""
    monkeypatch.chdir(tmp_path)
    write_library(tmp_path / "gaits", FAST)
    settings = {"recenter": True}
    monkeypatch.setattr(
        common, "make_rig", lambda config: walled(config, recenter=settings["recenter"])
    )
    return settings


def test_play_command_pauses_at_the_wall_and_stores_no_wall_cycle(
    walled_commands, tmp_path: Path, config: RobotConfig
) -> None:
    gait = tmp_path / "gaits" / "forward.yaml"
    result = run("play", str(gait), "--cycles", "100")
    assert result.exit_code == 0, result.output
    paused = [ln for ln in result.stderr.splitlines() if ln.startswith("play paused: ")]
    assert paused and all("the simulator carried it back to the centre" in ln for ln in paused)
    assert "m from the wall (margin 0.1 m)" in paused[0]
    assert f"{len(paused)} cycle(s) played into the cage wall's margin were not measured" in (
        result.stderr
    )
    online = load_gait(gait, config).online
    assert online is not None and online.steady is not None
    assert online.steady.mean == pytest.approx((0.02, 0.0, 0.0))  # not slowed by the wall
    assert online.steady.cycles == 100 - len(paused) - (len(paused) + 1)  # cut, fresh firsts


def test_play_command_on_a_rig_that_cannot_recentre_stops_and_says_so(
    walled_commands, tmp_path: Path, config: RobotConfig
) -> None:
    walled_commands["recenter"] = False
    gait = tmp_path / "gaits" / "forward.yaml"
    result = run("play", str(gait), "--cycles", "100")
    assert result.exit_code == 1, result.output
    errors = [ln for ln in result.stderr.splitlines() if ln.startswith("error: ")]
    assert len(errors) == 1, result.stderr
    assert errors[0].startswith(
        "error: play stopped after 14 of 100 cycles: robot at (+0.730, +0.000) m came within "
        "0.095 m of the cage wall"
    )
    assert errors[0].endswith("move it to the cage centre and play again for the rest")
    assert "13 of 14 cycles played clear of the walls" in result.stdout
    online = load_gait(gait, config).online
    assert online is not None and online.steady is not None
    assert online.steady.cycles == 12 and online.steady.mean == pytest.approx((0.02, 0.0, 0.0))


def test_measure_command_with_runs_longer_than_the_cage_says_to_use_fewer_cycles(
    walled_commands, tmp_path: Path
) -> None:
    gait = tmp_path / "gaits" / "forward.yaml"
    before = gait.read_bytes()
    result = run("measure", str(gait), "--cycles", "30", "-r", "2")
    lines = [ln for ln in result.stderr.splitlines() if ln.startswith("error")]
    assert result.exit_code == 1 and len(lines) == 1, result.stderr
    assert "Traceback" not in result.output
    assert lines[0].startswith("error: a run of 30 cycles came near the cage wall 6 times")
    assert lines[0].endswith("measure with fewer --cycles")
    assert gait.read_bytes() == before


def test_measure_no_store_of_a_shipped_gait_makes_no_copy(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(common, "make_rig", lambda config: walled(config, recenter=True))
    result = run("measure", "forward", "-n", "2", "-r", "2", "--no-store")
    assert result.exit_code == 0, result.output
    assert list(tmp_path.iterdir()) == []  # no gaits folder, no copy, no online estimate


def test_runs_too_long_for_the_cage_name_the_setting_of_the_caller(
    tmp_path: Path, config: RobotConfig
) -> None:
    """maintain re-measures with --measure-cycles: the refusal names that setting."""
    from hsagait.workspace import WorkspaceError

    rig = walled(config, recenter=True)
    with pytest.raises(WorkspaceError) as refused:
        measure_gait(
            rig, _forward(tmp_path, config), cycles=30, repeats=2, step_delay=0.1,
            cycles_field="measure_cycles",
        )  # fmt: skip
    assert refused.value.fields == ("measure_cycles",)
    assert str(refused.value).endswith("measure with fewer measure_cycles")
