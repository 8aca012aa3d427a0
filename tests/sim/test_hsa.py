"""The HSA leg geometry: servo states -> actuator lengths -> leg extension and tilt."""

from __future__ import annotations

import numpy as np
import pytest

from hsagait.sim import hsa

ONES = np.ones(4)


def pose_of(states: tuple[float, ...]) -> np.ndarray:
    return hsa.leg_pose(hsa.actuator_lengths(np.array(states), ONES))


def test_neighbours_have_opposite_handedness(config):
    lengths = hsa.actuator_lengths(np.array(config.primitive("A", "extend")), ONES)
    assert np.all(lengths > 0), "[1, 0, 1, 0] lengthens all four actuators"
    lengths = hsa.actuator_lengths(np.array(config.primitive("A", "contract")), ONES)
    assert np.all(lengths < 0)
    # The same servo rotation on two neighbours: one lengthens, the other shortens.
    lengths = hsa.actuator_lengths(np.array([1.0, 1.0, 0.5, 0.5]), ONES)
    assert lengths[0] > 0 > lengths[1]


def test_neutral_is_the_rest_shape(config):
    np.testing.assert_array_equal(pose_of(config.primitive("A", "neutral")), [0.0, 0.0, 0.0])


def test_extend_and_contract_change_length_only(config):
    ext, front, left = pose_of(config.primitive("A", "extend"))
    assert ext == pytest.approx(1.0) and front == 0 and left == 0
    ext, front, left = pose_of(config.primitive("A", "contract"))
    assert ext == pytest.approx(-hsa.CONTRACTION_GAIN) and front == 0 and left == 0


@pytest.mark.parametrize(
    ("name", "axis", "sign"),
    [("tilt_front", 1, 1), ("tilt_back", 1, -1), ("tilt_left", 2, 1), ("tilt_right", 2, -1)],
)
def test_tilts_point_the_way_their_names_say(config, name, axis, sign):
    pose = pose_of(config.primitive("A", name))
    assert sign * pose[axis] > 0.5
    other = 3 - axis
    assert pose[other] == pytest.approx(0.0)


def test_strength_scales_each_actuator_stroke():
    weak_front = np.array([0.5, 0.5, 1.0, 1.0])
    pose = hsa.leg_pose(hsa.actuator_lengths(np.array([1.0, 0.0, 1.0, 0.0]), weak_front))
    # Extending with weaker front actuators also tilts the leg forward (toward the short side).
    assert pose[0] > 0 and pose[1] > 0


def test_joint_targets_rotate_with_the_mount():
    states = np.array([[0.0, 1.0, 1.0, 0.0]])  # tilt_front
    straight = hsa.joint_targets(states, np.ones((1, 4)), np.array([0.0]))
    assert straight[0, 1] > 0 and straight[0, 2] == pytest.approx(0.0)
    turned = hsa.joint_targets(states, np.ones((1, 4)), np.array([np.pi / 2]))
    assert turned[0, 1] == pytest.approx(0.0, abs=1e-12) and turned[0, 2] > 0
