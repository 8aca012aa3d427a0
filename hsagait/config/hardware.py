"""The settings hsagait/hardware reads: the body, each servo's calibration and the serial link.

(They live here, not in hsagait/hardware, because the config layer sits below the devices:
the method layers read the config but may not import a device package.)
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import AfterValidator, Field
from pydantic.dataclasses import dataclass

from hsagait.config.validation import SECTION, Invalid, Number, Positive, Text, Whole, invalid

N_SERVOS = 16
SERVOS_PER_LEG = 4


@dataclass(frozen=True, config=SECTION)
class BodyConfig:
    length: Positive  # m, along body x (1 BL)
    width: Positive  # m, along body y


def _increasing(pulses: tuple[float, float, float]) -> tuple[float, float, float]:
    # Hand-written: an order between the items is no Field constraint.
    if not pulses[0] < pulses[1] < pulses[2]:
        raise invalid(f"pulses {list(pulses)} must increase (states 0 < 0.5 < 1)")
    return pulses


Pulse = Annotated[Number, Field(ge=400.0, le=2800.0)]
Pulses = Annotated[tuple[Pulse, Pulse, Pulse], AfterValidator(_increasing)]
Direction = Literal[1, -1]
Channel = Annotated[Whole, Field(ge=0, le=N_SERVOS - 1)]


@dataclass(frozen=True, config=SECTION)
class ServoCalibration:
    """One servo: PCA9685 channel, pulse widths (µs) at states 0 / 0.5 / 1, direction."""

    channel: Channel
    pulse_us: Pulses
    direction: Direction


@dataclass(frozen=True, config=SECTION)
class ServoDefaults:
    """``servo_defaults``: every servo's calibration but its channel."""

    pulse_us: Pulses
    direction: Direction


@dataclass(frozen=True, config=SECTION)
class ServoOverride:
    """One entry of ``servos``: the fields that differ from ``servo_defaults``."""

    channel: Channel | None = None
    pulse_us: Pulses | None = None
    direction: Direction | None = None


def resolve_servos(
    defaults: ServoDefaults, overrides: dict[int, ServoOverride | None] | None
) -> tuple[ServoCalibration, ...]:
    """Each servo's calibration: ``servo_defaults`` overridden per servo index by ``servos``.
    Hand-written: the index range and distinct channels are rules across the entries."""
    overrides = overrides or {}
    for key in overrides:
        if not 0 <= key < N_SERVOS:
            raise Invalid(f"servos.{key}", f"servo index must be 0-{N_SERVOS - 1}")
    servos = []
    for index in range(N_SERVOS):
        mine = overrides.get(index) or ServoOverride()
        servos.append(
            ServoCalibration(
                channel=index if mine.channel is None else mine.channel,
                pulse_us=mine.pulse_us or defaults.pulse_us,
                direction=mine.direction or defaults.direction,
            )
        )
    channels = [s.channel for s in servos]
    if len(set(channels)) != N_SERVOS:
        raise Invalid("servos", f"two servos share a channel: {channels}")
    return tuple(servos)


@dataclass(frozen=True, config=SECTION)
class SerialConfig:
    port: Text
    baudrate: Annotated[Whole, Field(ge=1)]
    timeout: Positive
    retries: Annotated[Whole, Field(ge=0, le=100)]
    watchdog: Annotated[Number, Field(ge=0.05, le=60.0)]
    watchdog_action: Literal["neutral", "relax"]
    pca9685_oscillator_hz: Annotated[Whole, Field(ge=20_000_000, le=30_000_000)]
