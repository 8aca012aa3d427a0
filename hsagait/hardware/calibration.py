"""Servo states -> pulse widths, by each servo's calibration and the travel limit.

A state is 0 (fully left), 0.5 (centred) or 1 (fully right). The travel limit scales the
travel about the centre (0.8: states 0 and 1 reach 80 % of the way to the calibrated ends);
direction -1 mirrors the state for a reversed servo; then the pulse is interpolated linearly
between the calibrated pulses at states 0 / 0.5 / 1.
"""

from __future__ import annotations

from collections.abc import Sequence

from hsagait.config import N_SERVOS, ServoCalibration
from hsagait.errors import HardwareError
from hsagait.interfaces import check_states, servo_fault


def effective_state(state: float, servo: ServoCalibration, travel_limit: float) -> float:
    """The state on the calibrated scale after travel limit and direction."""
    s = 0.5 + (state - 0.5) * travel_limit
    return 1.0 - s if servo.direction < 0 else s


def scale_pulse(s: float, pulse_us: tuple[float, float, float]) -> float:
    """Pulse (µs) at calibrated-scale state ``s`` in [0, 1]: linear between the three points."""
    p0, p1, p2 = pulse_us
    if s <= 0.5:
        return p0 + (p1 - p0) * (s / 0.5)
    return p1 + (p2 - p1) * ((s - 0.5) / 0.5)


def state_to_pulse(state: float, servo: ServoCalibration, travel_limit: float) -> int:
    """Pulse width (whole µs) for one servo state."""
    if not 0.0 <= state <= 1.0:
        raise HardwareError(f"servo state {state:g} is outside [0, 1]")
    return round(scale_pulse(effective_state(state, servo, travel_limit), servo.pulse_us))


def pulse_to_state(pulse_us: float, servo: ServoCalibration, travel_limit: float) -> float:
    """The state that gives ``pulse_us`` (may fall outside [0, 1] beyond the travel limit)."""
    p0, p1, p2 = servo.pulse_us
    s = (
        0.5 * (pulse_us - p0) / (p1 - p0)
        if pulse_us <= p1
        else 0.5 + 0.5 * (pulse_us - p1) / (p2 - p1)
    )
    if servo.direction < 0:
        s = 1.0 - s
    return 0.5 + (s - 0.5) / travel_limit


def servo_limits(servo: ServoCalibration, travel_limit: float) -> tuple[int, int, int]:
    """(min, neutral, max) pulse the device should allow for this servo: the travel-limited ends."""
    a = state_to_pulse(0.0, servo, travel_limit)
    b = state_to_pulse(1.0, servo, travel_limit)
    return min(a, b), round(servo.pulse_us[1]), max(a, b)


def states_to_pulses(
    states: Sequence[float], servos: Sequence[ServoCalibration], travel_limit: float
) -> list[int]:
    """16 servo states (checked by :func:`~hsagait.interfaces.check_states`, errors as
    HardwareError) -> 16 pulses indexed by PCA9685 channel."""
    values = check_states(states, servo_fault(HardwareError))
    if len(servos) != N_SERVOS:
        raise HardwareError(f"expected {N_SERVOS} servo calibrations, got {len(servos)}")
    pulses = [0] * N_SERVOS
    for state, servo in zip(values, servos, strict=True):
        pulses[servo.channel] = state_to_pulse(state, servo, travel_limit)
    return pulses
