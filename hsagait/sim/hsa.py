"""The HSA geometry of one leg: four servo states -> leg extension and tilt.

A leg is four handed-shearing-auxetic actuators in a square: 0 front-left, 1 front-right,
2 back-right, 3 back-left. Neighbours have opposite handedness, so the same servo rotation
lengthens one and shortens the next: actuator i's normalised length change is
``h_i * (2 * state_i - 1)`` with handedness ``h = (+1, -1, +1, -1)``; ``[1, 0, 1, 0]``
lengthens all four. HSAs extend further than they contract (``CONTRACTION_GAIN``), and each
actuator's stroke is scaled by its strength (robot-to-robot variation and wear).

The leg extends with the mean length and bends toward its shorter side: if the front pair is
shorter than the back pair the leg tilts forward (the foot moves to +x, body frame), if the
left pair is shorter it tilts left. For a leg mounted at 0 this makes the config's primitive
names true: ``tilt_front = [0, 1, 1, 0]`` shortens actuators 0 and 1 (the front pair).
"""

from __future__ import annotations

import numpy as np

HANDEDNESS = np.array([1.0, -1.0, 1.0, -1.0])
# An HSA driven to contract shortens less than it lengthens when driven to extend.
CONTRACTION_GAIN = 0.7
# Full-stroke leg extension (m) and tilt (rad) of a nominal leg (stroke 1 on every actuator).
EXTENSION_STROKE = 0.005
TILT_STROKE = 0.035


def actuator_lengths(states: np.ndarray, strength: np.ndarray) -> np.ndarray:
    """Normalised length change of each actuator, shape (..., 4), from its servo state."""
    stroke = HANDEDNESS * (2.0 * np.asarray(states, dtype=float) - 1.0)
    stroke = np.where(stroke < 0.0, CONTRACTION_GAIN * stroke, stroke)
    return stroke * strength


def leg_pose(lengths: np.ndarray) -> np.ndarray:
    """(extension, tilt_front, tilt_left) in units of full stroke, from actuator lengths (..., 4).

    Extension is the mean length; a tilt is half the difference between the opposing pairs,
    positive toward the side whose pair is *shorter*.
    """
    lengths = np.asarray(lengths, dtype=float)
    a0, a1, a2, a3 = lengths[..., 0], lengths[..., 1], lengths[..., 2], lengths[..., 3]
    extension = (a0 + a1 + a2 + a3) / 4.0
    tilt_front = ((a2 + a3) - (a0 + a1)) / 4.0
    tilt_left = ((a1 + a2) - (a0 + a3)) / 4.0
    return np.stack([extension, tilt_front, tilt_left], axis=-1)


def joint_targets(states: np.ndarray, strength: np.ndarray, mount_yaw: np.ndarray) -> np.ndarray:
    """Joint targets per leg, shape (legs, 3): extension (m), pitch (rad, +front), roll (+left).

    ``states`` and ``strength`` are (legs, 4); ``mount_yaw`` (legs,) rotates each leg's tilt
    plane a little (assembly error), so the named tilts are only nearly true on a real leg.
    """
    pose = leg_pose(actuator_lengths(states, strength))
    c, s = np.cos(mount_yaw), np.sin(mount_yaw)
    front = c * pose[:, 1] - s * pose[:, 2]
    left = s * pose[:, 1] + c * pose[:, 2]
    return np.stack(
        [EXTENSION_STROKE * pose[:, 0], TILT_STROKE * front, TILT_STROKE * left], axis=-1
    )
