"""Open-loop planning from stored velocities, and open-loop playing without feedback."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from hsagait.config import RobotConfig
from hsagait.errors import TraceError
from hsagait.rig import NEUTRAL, Pose
from hsagait.trace import load_library, plan_open_loop, trace_open_loop
from hsagait.trace.segments import decompose
from tests.trace.fakerig import CLEAN, fake_rig, write_library


def test_plan_from_stored_velocities(tmp_path: Path, config: RobotConfig):
    stored = {"forward": (0.004, 0.0003, 0.001), "turn-left": (0.0, 0.0, 0.1)}
    library = load_library(write_library(tmp_path, stored), config)
    # 0.2 m forward, a 90 degree left turn, 0.1 m forward.
    segments = decompose(((0.0, 0.0), (0.2, 0.0), (0.2, 0.1)), (0.0, 0.0), 0.0)
    moves = plan_open_loop(segments, library)
    assert [(m.gait, m.cycles) for m in moves] == [
        ("forward", 50),  # 0.2 / 0.004
        ("turn-left", 16),  # (pi / 2) / 0.1 = 15.7
        ("forward", 25),  # 0.1 / 0.004
    ]
    assert moves[1].amount == pytest.approx(math.pi / 2)


def test_plan_refuses_a_gait_with_no_stored_velocity(tmp_path: Path, config: RobotConfig):
    library = load_library(write_library(tmp_path, {"backward": None}), config)
    segments = decompose(((0.0, 0.0), (-0.1, 0.0)), (0.0, 0.0), 0.0)
    with pytest.raises(TraceError) as info:
        plan_open_loop(segments, library)
    message = str(info.value)
    assert "gait 'backward'" in message and "no stored velocity" in message
    assert "hsagait measure" in message
    # A path that does not need the gait plans fine.
    plan_open_loop(decompose(((0.0, 0.0), (0.1, 0.0)), (0.0, 0.0), 0.0), library)


def test_plan_refuses_a_velocity_of_the_wrong_sign(tmp_path: Path, config: RobotConfig):
    library = load_library(write_library(tmp_path, {"forward": (-0.001, 0.0, 0.0)}), config)
    with pytest.raises(TraceError, match="does not move it forward"):
        plan_open_loop(decompose(((0.0, 0.0), (0.1, 0.0)), (0.0, 0.0), 0.0), library)


def test_open_loop_plays_the_plan_without_feedback(tmp_path: Path, config: RobotConfig):
    library = load_library(write_library(tmp_path), config)
    # The real forward gait drifts left; open loop plays the planned 75 cycles regardless.
    motions = dict(CLEAN, forward=(0.002, 0.0004, 0.0))
    rig, motion = fake_rig(config, motions)
    result = trace_open_loop(rig, ((0.0, 0.0), (0.15, 0.0)), library, log_every=5)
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
