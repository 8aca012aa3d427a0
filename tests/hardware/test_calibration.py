"""Servo states -> pulses: calibration points, direction and the travel limit."""

from __future__ import annotations

import dataclasses

import pytest

from hsagait.config import ServoCalibration
from hsagait.errors import HardwareError
from hsagait.hardware.calibration import (
    pulse_to_state,
    servo_limits,
    state_to_pulse,
    states_to_pulses,
)

CAL = ServoCalibration(channel=0, pulse_us=(600.0, 1500.0, 2300.0), direction=1)
REV = dataclasses.replace(CAL, direction=-1)


def test_calibrated_servo_full_travel():
    assert [state_to_pulse(s, CAL, 1.0) for s in (0.0, 0.25, 0.5, 0.75, 1.0)] == [
        600,
        1050,
        1500,
        1900,
        2300,
    ]


def test_travel_limit_scales_about_the_centre():
    # 0.8: state 0 -> 0.1 on the calibrated scale (600 + 0.2 * 900), state 1 -> 0.9.
    assert state_to_pulse(0.0, CAL, 0.8) == 780
    assert state_to_pulse(0.5, CAL, 0.8) == 1500
    assert state_to_pulse(1.0, CAL, 0.8) == 2140
    assert state_to_pulse(0.25, CAL, 0.8) == 1140  # 0.3 -> 600 + 0.6 * 900


def test_reversed_servo_mirrors_the_state():
    assert state_to_pulse(0.0, REV, 0.8) == 2140
    assert state_to_pulse(1.0, REV, 0.8) == 780
    assert state_to_pulse(0.5, REV, 0.8) == 1500
    assert state_to_pulse(0.25, REV, 0.8) == state_to_pulse(0.75, CAL, 0.8)


def test_limits_are_the_travel_limited_ends_for_either_direction():
    assert servo_limits(CAL, 0.8) == (780, 1500, 2140)
    assert servo_limits(REV, 0.8) == (780, 1500, 2140)


def test_pulse_to_state_inverts():
    for servo in (CAL, REV):
        for s in (0.0, 0.3, 0.5, 0.9, 1.0):
            assert pulse_to_state(state_to_pulse(s, servo, 0.8), servo, 0.8) == pytest.approx(
                s, abs=0.002
            )


def test_states_go_to_their_channels(config):
    servos = list(config.servos)
    servos[0], servos[1] = (
        dataclasses.replace(servos[0], channel=1),
        dataclasses.replace(servos[1], channel=0, direction=-1),
    )
    states = [0.5] * 16
    states[0] = 1.0
    pulses = states_to_pulses(states, servos, config.travel_limit)
    assert pulses[1] == state_to_pulse(1.0, servos[0], config.travel_limit)  # servo 0 on ch 1
    assert pulses[0] == round(servos[1].pulse_us[1])


def test_bad_state_is_refused():
    with pytest.raises(HardwareError, match=r"state 1.5 is outside \[0, 1\]"):
        state_to_pulse(1.5, CAL, 0.8)
