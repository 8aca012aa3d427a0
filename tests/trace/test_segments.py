"""Path decomposition: rotate toward the next waypoint, then translate forward or backward."""

from __future__ import annotations

import math

import pytest

from hsagait.trace.segments import APPROACH, PATH, ROTATE, TRANSLATE, decompose


def test_straight_ahead_needs_no_rotation():
    segs = decompose(((0.0, 0.0), (0.2, 0.0)), (0.0, 0.0), 0.0)
    assert [(s.kind, s.direction) for s in segs] == [(TRANSLATE, 1)]
    assert segs[0].length == pytest.approx(0.2)
    assert segs[0].primary_gait == "forward"


def test_behind_is_driven_backward():
    segs = decompose(((0.0, 0.0), (-0.2, 0.0)), (0.0, 0.0), 0.0)
    assert [(s.kind, s.direction) for s in segs] == [(TRANSLATE, -1)]
    assert segs[0].primary_gait == "backward"


def test_n_from_facing_up():
    # N: up, diagonal down-right, up. Facing up (+y): forward, turn, backward, turn, forward.
    n = ((0.0, 0.0), (0.0, 0.3), (0.225, 0.0), (0.225, 0.3))
    segs = decompose(n, (0.0, 0.0), math.pi / 2)
    assert [s.kind for s in segs] == [TRANSLATE, ROTATE, TRANSLATE, ROTATE, TRANSLATE]
    assert [s.primary_gait for s in segs] == [
        "forward",
        "turn-left",
        "backward",
        "turn-right",
        "forward",
    ]
    diag = math.atan2(0.3, 0.225)  # the diagonal's angle from the x axis
    assert segs[1].turn == pytest.approx(math.pi / 2 - diag)
    assert segs[2].length == pytest.approx(0.375)
    assert segs[3].turn == pytest.approx(-(math.pi / 2 - diag))
    assert all(s.phase == PATH for s in segs)


def test_turns_never_exceed_a_quarter_turn():
    square = ((0, 0), (0.1, 0), (0.1, 0.1), (0, 0.1), (0, 0), (0.05, 0.08))
    for heading in (0.0, 1.0, 2.5, -2.0):
        for s in decompose(square, (0.0, 0.0), heading):
            assert abs(s.turn) <= math.pi / 2 + 1e-9
            if s.kind == TRANSLATE:
                # the robot's heading points along (or against) the direction of travel
                bearing = math.atan2(s.end[1] - s.start[1], s.end[0] - s.start[0])
                if s.direction < 0:
                    bearing += math.pi
                assert math.cos(bearing - s.heading) == pytest.approx(1.0)


def test_choice_is_the_smaller_turn():
    # Facing +x, the next point is up-left at 120 deg: backward needs -60, forward +120.
    segs = decompose(((0.0, 0.0), (-0.1, 0.1732)), (0.0, 0.0), 0.0)
    assert segs[0].kind == ROTATE and segs[0].turn == pytest.approx(-math.pi / 3, abs=1e-3)
    assert segs[1].direction == -1


def test_approach_from_elsewhere():
    segs = decompose(((0.1, 0.0), (0.2, 0.0)), (0.0, 0.1), 0.0)
    assert [s.phase for s in segs] == [APPROACH, APPROACH, PATH, PATH]
    assert segs[1].end == (0.1, 0.0)
    # Within the approach tolerance the robot starts tracing where it stands.
    near = decompose(((0.1, 0.0), (0.2, 0.0)), (0.105, 0.0), 0.0)
    assert [s.phase for s in near] == [PATH]
