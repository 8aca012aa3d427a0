from __future__ import annotations

import math

import numpy as np
import pytest

from hsagait.errors import RigError
from hsagait.interfaces import Pose, check_states, wrap_angle
from hsagait.rig import WallClock


def test_relative_to_expresses_motion_in_the_start_body_frame():
    start = Pose(1.0, 2.0, math.pi / 2, 0.0)  # facing +y
    end = Pose(1.0, 2.1, math.pi / 2 + 0.2, 1.0)  # moved 10 cm along +y
    dx, dy, dth = end.relative_to(start)
    assert (dx, dy, dth) == pytest.approx((0.1, 0.0, 0.2))
    left = Pose(0.9, 2.0, math.pi / 2, 1.0)  # moved along -x: the robot's left
    assert left.relative_to(start) == pytest.approx((0.0, 0.1, 0.0))


def test_wrap_angle():
    assert wrap_angle(math.pi + 0.1) == pytest.approx(-math.pi + 0.1)
    assert wrap_angle(-math.pi - 0.1) == pytest.approx(math.pi - 0.1)
    assert wrap_angle(0.3) == pytest.approx(0.3)


def test_check_states():
    assert check_states([0, 1] * 8) == [0.0, 1.0] * 8
    with pytest.raises(RigError, match="expected 16 servo states, got 15"):
        check_states([0.5] * 15)
    with pytest.raises(RigError, match=r"servo 3: state 1.2 is outside \[0, 1\]"):
        check_states([0.5] * 3 + [1.2] + [0.5] * 12)
    with pytest.raises(RigError, match=r"servo 2: expected a number, got nan"):
        check_states([0.5] * 2 + [math.nan] + [0.5] * 13)
    assert check_states(np.full(16, 0.25, dtype=np.float32)) == [0.25] * 16


def test_wall_clock_sleeps_until_deadline():
    clock = WallClock()
    t = clock.now() + 0.02
    clock.sleep_until(t)
    assert clock.now() >= t


def test_wrap_angle_wraps_arrays_like_floats():
    angles = np.array([3.5, -3.5, 7.0, math.pi, -math.pi])
    assert wrap_angle(angles).tolist() == [wrap_angle(float(a)) for a in angles]
