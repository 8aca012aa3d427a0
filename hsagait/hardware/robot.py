"""The hardware :class:`~hsagait.interfaces.Robot`: 16 servo states over the serial servo link.

Opening performs the handshake: IDENTIFY (protocol version must match, 16 channels), the
PCA9685 oscillator calibration, the watchdog (timeout, action) and each channel's safe limits
(the travel-limited ends of its calibration, neutral at its calibrated centre). Opening never
moves a servo: outputs stay off until the first command.

Safety: ``close()`` (also on ``with`` exit, exceptions and Ctrl-C) leaves the servos parked —
at neutral or relaxed, as ``serial.watchdog_action`` says — unless they already are; if the
host dies instead, the firmware's watchdog does the same after ``serial.watchdog`` seconds.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from typing import Any

from hsagait.config import RobotConfig, ServoCalibration
from hsagait.errors import HardwareError
from hsagait.hardware import protocol as p
from hsagait.hardware.calibration import servo_limits, state_to_pulse, states_to_pulses
from hsagait.hardware.link import ServoLink

log = logging.getLogger(__name__)

FIRMWARE_HINT = (
    f"flash the firmware in firmware/ ({p.FIRMWARE}, protocol {p.PROTOCOL_VERSION}; "
    f"see firmware/README.md)"
)


class SerialRobot:
    """16 servos on the Teensy + PCA9685, driven by states in [0, 1]."""

    def __init__(self, link: ServoLink, config: RobotConfig) -> None:
        self.link = link
        self.config = config
        self.servos: tuple[ServoCalibration, ...] = config.servos
        self.travel_limit = config.travel_limit
        self.safe_action = config.serial.watchdog_action
        self.identity: p.Identity | None = None
        self.clamped = 0  # channels the device clamped since opening (mask)
        self._safe = True  # outputs are off or parked: nothing to undo on close
        self._closed = False

    @classmethod
    def open(
        cls, config: RobotConfig, *, port: str | None = None, link: ServoLink | None = None
    ) -> SerialRobot:
        """Open the port (``port`` overrides ``serial.port``) and run the handshake."""
        s = config.serial
        if link is None:
            link = ServoLink.open(
                port or s.port, baudrate=s.baudrate, timeout=s.timeout, retries=s.retries
            )
        bus = cls(link, config)
        try:
            bus.handshake()
        except BaseException:
            bus.close()
            raise
        return bus

    def handshake(self) -> p.Identity:
        """Check the firmware and configure oscillator, watchdog and limits."""
        s = self.config.serial
        identity = self.link.identify()
        if identity.protocol != p.PROTOCOL_VERSION:
            raise HardwareError(
                f"servo device on {self.link.name} speaks protocol {identity.protocol} "
                f"(firmware {identity.name} {identity.firmware}); this hsagait speaks protocol "
                f"{p.PROTOCOL_VERSION}: {FIRMWARE_HINT}"
            )
        if identity.channels != p.CHANNELS:
            raise HardwareError(
                f"servo device on {self.link.name} reports {identity.channels} channels, "
                f"expected {p.CHANNELS}: {FIRMWARE_HINT}"
            )
        self.identity = identity
        self.link.configure_pwm(s.pca9685_oscillator_hz)
        self.link.configure_watchdog(s.watchdog, s.watchdog_action)
        for servo in self.servos:
            self.link.set_limits(servo.channel, *servo_limits(servo, self.travel_limit))
        return identity

    # -- Robot ----------------------------------------------------------------------------

    def apply(self, states: Sequence[float]) -> None:
        """Set all 16 servo states in one frame."""
        self._send(self.link.set_all, states_to_pulses(states, self.servos, self.travel_limit))

    def set_state(self, index: int, state: float) -> int:
        """Set one servo (by servo index) to a state; returns the pulse sent (µs)."""
        servo = self.servos[index]
        pulse = state_to_pulse(state, servo, self.travel_limit)
        self._send(self.link.set_one, servo.channel, pulse)
        return pulse

    def set_pulse(self, channel: int, pulse_us: int) -> bool:
        """Set one channel to a raw pulse (µs); True if the device clamped it."""
        return bool(self._send(self.link.set_one, channel, pulse_us) & (1 << channel))

    def neutral(self) -> None:
        """Every servo to its calibrated centre."""
        self._check_open()
        self._note_clamps(self.link.neutral())
        self._safe = True

    def relax(self) -> None:
        """Every output off."""
        self._check_open()
        self.link.relax()
        self._safe = True

    def park(self) -> None:
        """The configured safe state: neutral or relaxed."""
        if self.safe_action == "relax":
            self.relax()
        else:
            self.neutral()

    @property
    def parked(self) -> bool:
        """True when the outputs are off or at neutral (nothing to undo on close)."""
        return self._safe

    def status(self, *, clear: bool = False) -> p.DeviceStatus:
        self._check_open()
        return self.link.status(clear=clear)

    def close(self) -> None:
        """Park the servos (unless they already are) and close the port; safe to call twice."""
        if self._closed:
            return
        try:
            if not self._safe and not self.link.closed:
                self.park()
        except HardwareError as exc:
            # The port is going away anyway; the firmware watchdog parks the servos.
            log.warning("could not park the servos on close (%s); the watchdog will", exc)
        finally:
            self._closed = True
            self.link.close()

    def __enter__(self) -> SerialRobot:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- internals ------------------------------------------------------------------------

    def _check_open(self) -> None:
        if self._closed:
            raise HardwareError(f"servo bus on {self.link.name} is closed")

    def _send(self, command: Any, *args: Any) -> int:
        self._check_open()
        self._safe = False
        mask = command(*args)
        self._note_clamps(mask)
        return mask

    def _note_clamps(self, mask: int) -> None:
        if mask:
            self.clamped |= mask
            log.warning(
                "servo device clamped channel(s) %s to their safe limits",
                ", ".join(str(c) for c in p.mask_channels(mask)),
            )
