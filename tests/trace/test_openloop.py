"""Open-loop planning from stored velocities, and open-loop playing without feedback."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from hsagait.config import RobotConfig
from hsagait.errors import TraceError
from hsagait.interfaces import NEUTRAL, Pose
from hsagait.trace import load_library, plan_open_loop, trace_open_loop
from hsagait.trace.segments import decompose
from tests.trace.fakerig import CLEAN, fake_rig, write_library


def test_plan_from_stored_velocities(tmp_path: Path, config: RobotConfig):
    stored = {"forward": (0.004, 0.0003, 0.001), "turn-left": (0.0, 0.0, 0.1)}
    library = load_library(write_library(tmp_path, stored), config)
    # 0.2 m forward, a 90 degree left turn, 0.1 m forward.
    segments = decompose(((0.0, 0.0), (0.2, 0.0), (0.2, 0.1)), (0.0, 0.0), 0.0)
    moves = plan_open_loop(segments, library, plan="primary")
    assert [(m.gait, m.cycles) for m in moves] == [
        ("forward", 50),  # 0.2 / 0.004
        ("turn-left", 16),  # (pi / 2) / 0.1 = 15.7
        ("forward", 25),  # 0.1 / 0.004
    ]
    assert {m.event for m in moves} == {"primary"}


def test_model_plan_includes_the_corrections_the_stored_drift_predicts(
    tmp_path: Path, config: RobotConfig
):
    # Stored: forward drifts left 0.4 mm and turns 0.004 rad per cycle.
    stored = {"forward": (0.002, 0.0004, 0.004)}
    library = load_library(write_library(tmp_path, stored), config)
    path = ((0.0, 0.0), (0.25, 0.0))
    segments = decompose(path, (0.0, 0.0), 0.0)
    moves = plan_open_loop(segments, library, Pose(0.0, 0.0, 0.0, 0.0), plan="model")
    gaits = {m.gait for m in moves if m.event == "correction"}
    assert gaits == {"right", "turn-right"}
    assert sum(m.cycles for m in moves if m.gait == "forward") == pytest.approx(125, abs=3)
    # On a robot that moves exactly as stored, the blind plan tracks like the closed loop.
    rig, motion = fake_rig(config, dict(CLEAN, forward=stored["forward"]))
    result = trace_open_loop(rig, path, library, plan="model")
    assert result.summary.max_cross_track <= 0.05
    assert result.summary.final_error <= 0.01
    played = [m.gait for m in moves for _ in range(m.cycles)]
    assert motion.played == played


def test_plan_refuses_a_gait_with_no_stored_velocity(tmp_path: Path, config: RobotConfig):
    library = load_library(write_library(tmp_path, {"backward": None}), config)
    segments = decompose(((0.0, 0.0), (-0.1, 0.0)), (0.0, 0.0), 0.0)
    with pytest.raises(TraceError) as info:
        plan_open_loop(segments, library, plan="primary")
    message = str(info.value)
    assert "gait 'backward'" in message and "no stored velocity" in message
    assert "hsagait measure" in message
    # The primary-only plan of a path that does not need the gait is fine; the model plan,
    # which may schedule any gait, is not.
    forward_only = decompose(((0.0, 0.0), (0.1, 0.0)), (0.0, 0.0), 0.0)
    plan_open_loop(forward_only, library, plan="primary")
    with pytest.raises(TraceError, match="gait 'backward'"):
        plan_open_loop(forward_only, library, plan="model")


def test_plan_refuses_a_velocity_of_the_wrong_sign(tmp_path: Path, config: RobotConfig):
    # load_library refuses such a file (tests/trace/test_cli_hardening.py); the planner
    # still checks the library it is given.
    library = load_library(write_library(tmp_path), config)
    forward = library.gaits["forward"]
    assert forward.velocity is not None
    library.gaits["forward"] = forward.with_(
        velocity=dataclasses.replace(forward.velocity, mean=(-0.001, 0.0, 0.0))
    )
    segments = decompose(((0.0, 0.0), (0.1, 0.0)), (0.0, 0.0), 0.0)
    for plan in ("model", "primary"):
        with pytest.raises(TraceError, match="does not move it forward"):
            plan_open_loop(segments, library, plan=plan)


def test_open_loop_plays_the_plan_without_feedback(tmp_path: Path, config: RobotConfig):
    library = load_library(write_library(tmp_path), config)
    # The real forward gait drifts left; open loop plays the planned 75 cycles regardless.
    motions = dict(CLEAN, forward=(0.002, 0.0004, 0.0))
    rig, motion = fake_rig(config, motions)
    result = trace_open_loop(rig, ((0.0, 0.0), (0.15, 0.0)), library, check_every=5)
    assert motion.played == ["forward"] * 75
    assert result.summary.corrections == 0
    end = result.log.rows[-1].pose
    assert (end.x, end.y) == pytest.approx((0.15, 0.03))
    assert result.summary.max_cross_track == pytest.approx(0.03)
    assert len(result.log.rows) == 1 + 15  # start + one reading every 5 cycles
    assert rig.robot.applied[-1] == NEUTRAL


def test_open_loop_still_stops_at_the_wall(tmp_path: Path, config: RobotConfig):
    from hsagait.trace import TraceStopped

    library = load_library(write_library(tmp_path), config)
    rig, _ = fake_rig(config, dict(CLEAN, forward=(0.002, 0.004, 0.0)), start=Pose(0, 0.2, 0, 0))
    with pytest.raises(TraceStopped, match="cage wall"):
        trace_open_loop(rig, ((0.0, 0.2), (0.2, 0.2)), library, log_path=tmp_path / "o.csv")
    assert rig.robot.applied[-1] == NEUTRAL
    assert (tmp_path / "o.csv").is_file()


def test_aimed_plan_points_each_stroke_so_that_its_drifting_arc_ends_on_target(
    tmp_path: Path, config: RobotConfig
):
    # Stored (and true): forward drifts left 0.4 mm and turns 0.004 rad per cycle.
    stored = {"forward": (0.002, 0.0004, 0.004)}
    library = load_library(write_library(tmp_path, stored), config)
    cx, cy = config.workspace.center
    path = ((cx - 0.12, cy - 0.05), (cx + 0.13, cy - 0.05), (cx + 0.13, cy + 0.1))
    start = Pose(*path[0], 0.0, 0.0)
    primary_rig, _ = fake_rig(config, dict(CLEAN, forward=stored["forward"]), start=start)
    primary = trace_open_loop(primary_rig, path, library, plan="primary")
    rig, motion = fake_rig(config, dict(CLEAN, forward=stored["forward"]), start=start)
    aimed = trace_open_loop(rig, path, library, plan="aimed")
    assert set(motion.played) <= {"forward", "turn-left", "turn-right"}  # no corrections
    assert aimed.summary.final_error <= 0.01 < 0.05 < primary.summary.final_error
    # The arc bulges off the stroke (about L x turn / 8), far less than the primary plan strays.
    assert aimed.summary.max_cross_track <= 0.03 < primary.summary.max_cross_track
    assert aimed.log.mode == "open loop, aimed plan"


def test_aimed_plan_splits_a_stroke_its_tightly_turning_gait_cannot_do_in_one_arc(
    tmp_path: Path, config: RobotConfig
):
    # Forward turns 0.03 rad per cycle at 2 mm: a circle of 67 mm radius, shorter across
    # than the 0.25 m stroke. Arcs of at most MAX_ARC_TURN (0.6 rad: 20 cycles, 40 mm),
    # each aimed anew, get there.
    stored = {"forward": (0.002, 0.0, 0.03)}
    library = load_library(write_library(tmp_path, stored), config)
    cx, cy = config.workspace.center
    path = ((cx - 0.12, cy), (cx + 0.13, cy))
    rig, motion = fake_rig(
        config, dict(CLEAN, forward=stored["forward"]), start=Pose(*path[0], 0.0, 0.0)
    )
    result = trace_open_loop(rig, path, library, plan="aimed")
    assert result.summary.final_error <= 0.01
    switches = sum(1 for a, b in zip(motion.played, motion.played[1:], strict=False) if a != b)
    before = [None, *motion.played[:-1]]
    arcs = sum(1 for a, b in zip(before, motion.played, strict=True) if b == "forward" != a)
    assert 5 <= arcs <= 9  # 0.25 m in 40 mm arcs, each after its aiming turn
    assert switches <= 2 * arcs + 1
    assert result.summary.max_cross_track <= 0.03
