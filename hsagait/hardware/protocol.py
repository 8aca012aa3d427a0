"""The servo link's wire format (docs/protocol.md): COBS framing, CRC-16/CCITT-FALSE, codes.

A command frame before COBS is ``[command][sequence][payload...][crc lo][crc hi]``; a reply is
``[command | 0x80][sequence][status][payload...][crc lo][crc hi]``, or a NAK (``0xFF``) for a
frame that was not dispatched to a command; multi-byte fields are little-endian; each frame
goes on the wire as ``0x00 COBS(frame) 0x00`` in both directions, so garbage on the line never
glues onto a frame. Mirrors ``firmware/hsagait_servo/src/core/protocol.h``.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from enum import IntEnum

PROTOCOL_VERSION = 2  # docs/protocol.md "Changes" says what each version changed
FIRMWARE = "hsagait-servo 0.2.0"  # the firmware in firmware/ that speaks this protocol
CHANNELS = 16
MAX_DECODED = 64
REPLY_BIT = 0x80
NAK = 0xFF
UNKNOWN_SEQUENCE = 0  # the device's: in a NAK for a frame whose sequence byte it could not read
HARD_MIN_US = 400
HARD_MAX_US = 2800
MIN_SPAN_US = 5  # LIMITS needs max - min >= 5 µs, so a whole PCA9685 tick fits inside
WATCHDOG_MIN_MS = 50
WATCHDOG_MAX_MS = 60000
SERVO_FREQUENCY_HZ = 50


class Command(IntEnum):
    IDENTIFY = 0x01
    SET_ALL = 0x02
    SET_ONE = 0x03
    RELAX = 0x04
    STATUS = 0x05
    WATCHDOG = 0x06
    LIMITS = 0x07
    PWM = 0x08
    NEUTRAL = 0x09


class Status(IntEnum):
    OK = 0
    CRC = 1
    FRAME = 2
    COMMAND = 3
    LENGTH = 4
    ARGUMENT = 5
    I2C = 6
    SEQUENCE = 7


STATUS_TEXT = {
    Status.OK: "ok",
    Status.CRC: "checksum mismatch (corrupted on the line)",
    Status.FRAME: "malformed frame (corrupted or truncated on the line)",
    Status.COMMAND: "unknown command",
    Status.LENGTH: "wrong payload length for the command",
    Status.ARGUMENT: "value out of the allowed range",
    Status.I2C: "the PCA9685 did not answer on I2C",
    Status.SEQUENCE: "sequence number 0 is reserved",
}

# Errors worth a retransmission: the frame or the chip may do better next time.
TRANSIENT = frozenset({Status.CRC, Status.FRAME, Status.I2C})


class Flag(IntEnum):
    OUTPUTS_ON = 1 << 0
    PARKED = 1 << 1
    CLAMPED = 1 << 2
    CRC_ERROR = 1 << 3
    FRAME_ERROR = 1 << 4
    I2C_ERROR = 1 << 5
    COMMAND_ERROR = 1 << 6
    WATCHDOG_TRIPPED = 1 << 7
    PWM_PENDING = 1 << 8


def crc16(data: bytes) -> int:
    """CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, no reflection, no final XOR."""
    crc = 0xFFFF
    for byte in data:
        crc ^= byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return crc


def cobs_encode(data: bytes) -> bytes:
    """COBS-encode ``data`` (no delimiter appended)."""
    out = bytearray([0])
    code_at, code = 0, 1
    for byte in data:
        if byte == 0:
            out[code_at] = code
            code_at, code = len(out), 1
            out.append(0)
        else:
            out.append(byte)
            code += 1
            if code == 0xFF:
                out[code_at] = code
                code_at, code = len(out), 1
                out.append(0)
    out[code_at] = code
    return bytes(out)


def cobs_decode(data: bytes) -> bytes | None:
    """COBS-decode one frame (delimiter excluded); None if it is not valid COBS."""
    out = bytearray()
    i = 0
    while i < len(data):
        code = data[i]
        i += 1
        if code == 0 or i + code - 1 > len(data):
            return None
        block = data[i : i + code - 1]
        if 0 in block:
            return None
        out += block
        i += code - 1
        if code != 0xFF and i < len(data):
            out.append(0)
    return bytes(out)


# Payload layout of each command (struct format, little-endian), as in the command table.
PAYLOAD_FORMATS: dict[Command, str] = {
    Command.IDENTIFY: "<",
    Command.SET_ALL: f"<{CHANNELS}H",
    Command.SET_ONE: "<BH",
    Command.RELAX: "<",
    Command.STATUS: "<B",
    Command.WATCHDOG: "<HB",
    Command.LIMITS: "<BHHH",
    Command.PWM: "<I",
    Command.NEUTRAL: "<",
}


def pack_payload(command: Command, *values: int) -> bytes:
    """A command's payload from its fields; ``struct.error`` if they do not fit."""
    return struct.pack(PAYLOAD_FORMATS[command], *values)


def unpack_payload(command: Command, payload: bytes) -> tuple[int, ...]:
    """A command's fields from its payload; ``ValueError`` if the length is wrong."""
    fmt = PAYLOAD_FORMATS[command]
    if len(payload) != struct.calcsize(fmt):
        raise ValueError(
            f"{command.name} payload has {len(payload)} bytes, expected {struct.calcsize(fmt)}"
        )
    return struct.unpack(fmt, payload)


def _frame(body: bytes) -> bytes:
    return b"\x00" + cobs_encode(body + struct.pack("<H", crc16(body))) + b"\x00"


def encode_command(command: int, seq: int, payload: bytes = b"") -> bytes:
    """A command as it goes on the wire: delimiter, COBS(frame + CRC), delimiter."""
    return _frame(bytes([command & 0xFF, seq & 0xFF]) + payload)


@dataclass(frozen=True)
class CommandFrame:
    """A checked command frame, as the device sees it."""

    command: int
    seq: int
    payload: bytes


def _checked_body(frame: bytes, shortest: int) -> bytes | None:
    """The decoded body of a delimited frame (without its 0x00s), CRC included: None unless it
    decodes, is ``shortest`` to MAX_DECODED bytes long and its CRC matches."""
    body = cobs_decode(frame)
    if body is None or len(body) < shortest or len(body) > MAX_DECODED:
        return None
    if crc16(body[:-2]) != struct.unpack("<H", body[-2:])[0]:
        return None
    return body


def decode_command(frame: bytes) -> CommandFrame | None:
    """Check one delimited command frame (without its 0x00s); None if corrupt or a reply."""
    body = _checked_body(frame, 4)
    if body is None or body[0] & REPLY_BIT:
        return None  # corrupt, or a reply (or a NAK), not a command
    return CommandFrame(command=body[0], seq=body[1], payload=bytes(body[2:-2]))


@dataclass(frozen=True)
class Reply:
    """A checked reply frame from the device."""

    kind: int  # command | 0x80, or NAK
    seq: int
    status: int
    payload: bytes

    @property
    def command(self) -> int:
        return self.kind & ~REPLY_BIT if self.kind != NAK else NAK


def encode_reply(kind: int, seq: int, status: int, payload: bytes = b"") -> bytes:
    """A reply as the device sends it: delimiter, COBS(frame + CRC), delimiter."""
    return _frame(bytes([kind & 0xFF, seq & 0xFF, status & 0xFF]) + payload)


def decode_reply(frame: bytes) -> Reply | None:
    """Check one delimited frame (without its 0x00s); None if it is corrupt or not a reply."""
    body = _checked_body(frame, 5)
    if body is None or not body[0] & REPLY_BIT:
        return None  # corrupt, or a command (our own echo on a loopback line)
    return Reply(kind=body[0], seq=body[1], status=body[2], payload=bytes(body[3:-2]))


class FrameSplitter:
    """Cuts a byte stream into frames at 0x00 delimiters; drops runaway garbage."""

    def __init__(self, max_len: int = 2 * MAX_DECODED) -> None:
        self._buffer = bytearray()
        self._max_len = max_len
        self.dropped = 0

    def feed(self, data: bytes) -> list[bytes]:
        frames = []
        for byte in data:
            if byte == 0:
                if self._buffer:
                    frames.append(bytes(self._buffer))
                    self._buffer.clear()
            elif len(self._buffer) < self._max_len:
                self._buffer.append(byte)
            else:
                self.dropped += 1
        return frames


@dataclass(frozen=True)
class Identity:
    """What IDENTIFY reports."""

    protocol: int
    firmware: str
    channels: int
    hard_min_us: int
    hard_max_us: int
    name: str


def parse_identity(payload: bytes) -> Identity:
    if len(payload) < 9:
        raise ValueError(f"IDENTIFY reply too short ({len(payload)} bytes)")
    proto, major, minor, patch, channels, lo, hi = struct.unpack("<5BHH", payload[:9])
    name = payload[9:].decode("ascii", errors="replace")
    return Identity(proto, f"{major}.{minor}.{patch}", channels, lo, hi, name)


_STATUS_FORMAT = "<HHH8IHBBI"
STATUS_SIZE = struct.calcsize(_STATUS_FORMAT)


@dataclass(frozen=True)
class DeviceStatus:
    """What STATUS reports: flags, outputs, counters and settings."""

    flags: int
    outputs: int
    last_clamped: int
    frames_ok: int
    crc_errors: int
    frame_errors: int
    command_errors: int
    watchdog_trips: int
    clamp_events: int
    i2c_errors: int
    uptime_ms: int
    watchdog_ms: int
    watchdog_action: str
    prescale: int
    oscillator_hz: int

    def has(self, flag: Flag) -> bool:
        return bool(self.flags & flag)

    def flag_names(self) -> list[str]:
        return [f.name.lower() for f in Flag if self.flags & f]


def parse_status(payload: bytes) -> DeviceStatus:
    if len(payload) != STATUS_SIZE:
        raise ValueError(f"STATUS reply has {len(payload)} bytes, expected {STATUS_SIZE}")
    v = struct.unpack(_STATUS_FORMAT, payload)
    return DeviceStatus(
        flags=v[0],
        outputs=v[1],
        last_clamped=v[2],
        frames_ok=v[3],
        crc_errors=v[4],
        frame_errors=v[5],
        command_errors=v[6],
        watchdog_trips=v[7],
        clamp_events=v[8],
        i2c_errors=v[9],
        uptime_ms=v[10],
        watchdog_ms=v[11],
        watchdog_action="relax" if v[12] == 1 else "neutral",
        prescale=v[13],
        oscillator_hz=v[14],
    )


def prescale_for(oscillator_hz: int, rate_hz: int = SERVO_FREQUENCY_HZ) -> int:
    """PCA9685 PRE_SCALE for ``rate_hz``: round(osc / (4096 * rate)) - 1, halves rounded up."""
    den = 4096 * rate_hz
    return max(3, min(255, (oscillator_hz + den // 2) // den - 1))


def mask_channels(mask: int) -> list[int]:
    """Channel numbers set in a 16-bit mask."""
    return [ch for ch in range(CHANNELS) if mask & (1 << ch)]
