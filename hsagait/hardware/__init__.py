"""The servo link: protocol framing, the serial servo bus, port discovery, the hardware rig.

Nothing here imports pyserial or the tracker until a device is opened.
"""

from __future__ import annotations

from hsagait.hardware.calibration import servo_limits, state_to_pulse, states_to_pulses
from hsagait.hardware.factory import make_hardware_rig
from hsagait.hardware.link import ServoLink
from hsagait.hardware.ports import PortInfo, list_ports, resolve_port
from hsagait.hardware.robot import ServoBus

__all__ = [
    "PortInfo",
    "ServoBus",
    "ServoLink",
    "list_ports",
    "make_hardware_rig",
    "resolve_port",
    "servo_limits",
    "state_to_pulse",
    "states_to_pulses",
]
