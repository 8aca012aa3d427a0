"""Serial port discovery and opening: device paths, ``auto`` (the Teensy) and pyserial URLs.

Every failure names the port and what went wrong, and lists the ports that do exist.
"""

from __future__ import annotations

import errno
from dataclasses import dataclass
from typing import Any

from hsagait.errors import HardwareError

TEENSY_VID = 0x16C0  # PJRC (Van Ooijen Technische Informatica)
# True for every command that opens the servos: play, search and trace take no port, so the
# hint names the commands that do (the CLI shows ``{port}`` as doctor's flag).
PORT_HINT = (
    "set serial.port in hsagait.yaml (or give it to `hsagait doctor {port} PORT` or a "
    "`hsagait servo` command)"
)


@dataclass(frozen=True)
class PortInfo:
    device: str
    description: str
    vid: int | None
    pid: int | None
    serial_number: str | None
    manufacturer: str | None

    @property
    def is_teensy(self) -> bool:
        return self.vid == TEENSY_VID

    @property
    def usb_id(self) -> str:
        if self.vid is None:
            return "-"
        return f"{self.vid:04x}:{self.pid or 0:04x}"


def list_ports() -> list[PortInfo]:
    """Serial ports on this machine, Teensys first."""
    from serial.tools import list_ports as lp

    ports = [
        PortInfo(
            device=p.device,
            description=p.description or "",
            vid=p.vid,
            pid=p.pid,
            serial_number=p.serial_number,
            manufacturer=p.manufacturer,
        )
        for p in lp.comports()
    ]
    return sorted(ports, key=lambda p: (not p.is_teensy, p.device))


def describe_ports(ports: list[PortInfo] | None = None) -> str:
    """One-line list of ports for error messages."""
    ports = list_ports() if ports is None else ports
    if not ports:
        return "no serial ports found (is the Teensy plugged in? `hsagait ports` lists them)"
    names = [f"{p.device} (Teensy)" if p.is_teensy else p.device for p in ports]
    return "ports: " + ", ".join(names)


def is_url(spec: str) -> bool:
    return "://" in spec


def resolve_port(spec: str) -> str:
    """A concrete port for ``spec``: a path or URL as given, or the one Teensy for ``auto``."""
    if spec != "auto":
        return spec
    ports = list_ports()
    teensys = [p for p in ports if p.is_teensy]
    if not teensys:
        raise HardwareError(
            f"serial.port 'auto': no Teensy found (USB vendor id {TEENSY_VID:04x}); plug it in, "
            f"or {PORT_HINT}; {describe_ports(ports)}",
            fields=("port",),
        )
    if len(teensys) > 1:
        names = ", ".join(p.device for p in teensys)
        raise HardwareError(
            f"serial.port 'auto': {len(teensys)} Teensys found ({names}); pick one: {PORT_HINT}",
            fields=("port",),
        )
    return teensys[0].device


def open_port(spec: str, *, baudrate: int, timeout: float) -> Any:
    """Open a pyserial port (exclusively, for a device path); raise HardwareError saying why."""
    import serial

    port = resolve_port(spec)
    try:
        if is_url(port):
            return serial.serial_for_url(
                port, baudrate=baudrate, timeout=timeout, write_timeout=max(1.0, timeout)
            )
        return serial.Serial(
            port,
            baudrate=baudrate,
            timeout=timeout,
            write_timeout=max(1.0, timeout),
            exclusive=True,
        )
    except (serial.SerialException, OSError, ValueError) as exc:
        raise HardwareError(_open_failure(port, exc)) from None


def _open_failure(port: str, exc: BaseException) -> str:
    code = getattr(exc, "errno", None)
    text = str(exc)
    if code == errno.ENOENT or "No such file" in text:
        why = "does not exist"
        fix = describe_ports()
    elif code in (errno.EACCES, errno.EPERM) or "Permission denied" in text:
        why = "is not permitted for this user"
        fix = (
            "add yourself to the serial group (`sudo usermod -aG dialout $USER`, then log in "
            f"again) or install the Teensy udev rules; {describe_ports()}"
        )
    elif code in (errno.EBUSY, errno.EAGAIN) or "exclusively lock" in text or "busy" in text:
        why = "is busy (another program has it open)"
        fix = f"close the serial monitor or other hsagait command using it; {describe_ports()}"
    elif is_url(port):
        why = f"cannot be opened ({text})"
        fix = "check the URL (pyserial URLs: loop://, socket://HOST:PORT, rfc2217://HOST:PORT)"
    else:
        why = f"cannot be opened ({text})"
        fix = describe_ports()
    return f"serial port {port} {why}; {fix}"
