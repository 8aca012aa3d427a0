"""Faults on the line and at the ends of it, each one provoked (issue 5, "Bad input and faults")."""

from __future__ import annotations

import dataclasses
import os
import random
import struct
import subprocess
import sys
import time
from typing import Any

import pytest

from hsagait.errors import HardwareError
from hsagait.hardware import ports
from hsagait.hardware import protocol as p
from hsagait.hardware.link import ServoLink
from hsagait.hardware.ports import PortInfo
from hsagait.hardware.robot import SerialRobot
from hsagait.hardware.virtual import run_fuzz
from tests.conftest import REPO


def open_link(dev: Any, timeout: float = 0.3, retries: int = 2) -> ServoLink:
    return ServoLink.open(dev.port, timeout=timeout, retries=retries)


def set_one_frame(seq: int, channel: int, pulse: int) -> bytes:
    return p.encode_command(p.Command.SET_ONE, seq, struct.pack("<BH", channel, pulse))


def all_off(dev: Any) -> bool:
    return all(v is None for v in dev.current_outputs())


class FlakyPort:
    """A pyserial port that corrupts the first ``bad_writes`` writes / ``bad_reads`` reads."""

    def __init__(self, port: Any, *, bad_writes: int = 0, bad_reads: int = 0) -> None:
        self.port = port
        self.bad_writes = bad_writes
        self.bad_reads = bad_reads

    def write(self, data: bytes) -> int:
        if self.bad_writes:
            self.bad_writes -= 1
            data = bytearray(data)
            data[5] ^= 0x04  # inside the payload: stays non-zero here, so the CRC must catch it
            data = bytes(data)
        return self.port.write(data)

    def read(self, n: int) -> bytes:
        data = self.port.read(n)
        if self.bad_reads and data and data[0] != 0:
            self.bad_reads -= 1
            data = bytes([data[0] ^ 0x01]) + data[1:]
        return data

    def __getattr__(self, name: str) -> Any:
        return getattr(self.port, name)

    def __setattr__(self, name: str, value: Any) -> None:
        if name == "timeout":
            self.port.timeout = value
        else:
            super().__setattr__(name, value)


def test_flipped_bits_never_move_a_servo(device):
    frame = set_one_frame(9, 3, 1700)
    with open_link(device) as link:
        flips = 0
        for i in range(1, len(frame) - 1):
            for bit in range(8):
                bad = bytearray(frame)
                bad[i] ^= 1 << bit
                link.send_raw(bytes(bad))
                flips += 1
        st = link.status()
        assert all_off(device)  # not one of the corrupted frames was executed
        assert st.frames_ok == 1  # only the STATUS itself
        assert st.crc_errors + st.frame_errors >= flips  # a new zero may split one into two
        assert st.has(p.Flag.CRC_ERROR) and st.has(p.Flag.FRAME_ERROR)


def test_driver_retransmits_a_corrupted_command(device):
    with open_link(device) as clean:
        link = ServoLink(FlakyPort(clean._port, bad_writes=1), name="flaky", timeout=0.3)
        assert link.set_one(3, 1700) == 0
        assert link.retransmissions == 1
        assert device.current_outputs()[3] == pytest.approx(1700, abs=3)
        assert link.status().crc_errors == 1


def test_driver_survives_corrupted_replies(device):
    with open_link(device) as clean:
        flaky = FlakyPort(clean._port, bad_reads=2)
        link = ServoLink(flaky, name="flaky", timeout=0.1)
        ident = link.identify()
        assert ident.channels == 16
        assert flaky.bad_reads == 0  # both corruptions happened, and were rejected
        assert link.retransmissions >= 1


def test_truncated_frames_are_dropped(device):
    frame = set_one_frame(4, 2, 1800)
    with open_link(device) as link:
        link.send_raw(frame[: len(frame) // 2])  # cut short; the next delimiter ends it
        time.sleep(0.05)
        assert all_off(device)
        assert link.set_one(7, 1200) == 0  # the next frame's leading zero resyncs
        st = link.status()
        assert st.crc_errors + st.frame_errors == 1
        outputs = device.current_outputs()
        assert outputs[2] is None and outputs[7] == pytest.approx(1200, abs=3)


def test_garbage_between_frames(device):
    rng = random.Random(11)
    with open_link(device) as link:
        for ch in range(16):
            garbage = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 200)))
            link.send_raw(garbage)
            assert link.set_one(ch, 1000 + 50 * ch) == 0
        outputs = device.current_outputs()
        for ch in range(16):
            assert outputs[ch] == pytest.approx(1000 + 50 * ch, abs=3)
        assert link.status().frames_ok == 17


def test_unknown_command_and_bad_length_are_refused_without_retry(device):
    with open_link(device) as link:
        with pytest.raises(HardwareError, match=r"refused command 0x55: unknown command"):
            link.transact(0x55)
        with pytest.raises(HardwareError, match=r"refused SET_ALL: wrong payload length"):
            link.transact(p.Command.SET_ALL, bytes(31))
        assert link.retransmissions == 0
        st = link.status()
        assert st.command_errors == 2 and st.has(p.Flag.COMMAND_ERROR)
        assert all_off(device)


def test_out_of_range_pulses_are_clamped_and_reported(device):
    with open_link(device) as link:
        link.set_limits(0, 900, 1500, 2100)
        pulses = [1500] * 16
        pulses[0], pulses[1], pulses[2] = 100, 3000, 65535
        mask = link.set_all(pulses)
        assert p.mask_channels(mask) == [0, 1, 2]
        outputs = device.current_outputs()
        assert 900 <= outputs[0] <= 900 + 4.9  # never below the limit, within one tick
        assert 2000 - 4.9 <= outputs[1] <= 2000  # power-up default max 2000 µs
        assert outputs[2] <= 2000
        st = link.status()
        assert st.has(p.Flag.CLAMPED) and st.last_clamped == mask
        assert st.clamp_events == 3  # one per clamped channel


def test_device_that_stops_answering(make_device):
    dev = make_device()
    link = open_link(dev, timeout=0.05, retries=2)
    with link:
        link.identify()
        dev.pause()
        start = time.monotonic()
        with pytest.raises(HardwareError, match=r"IDENTIFY failed after 3 attempt\(s\): no reply"):
            link.identify()
        assert time.monotonic() - start < 1.0
        dev.resume()
        time.sleep(0.05)
        # The late answers to the three attempts are skipped: the next reply matches.
        assert link.status().frames_ok >= 4


def test_watchdog_parks_servos_when_the_host_goes_silent(make_device, config):
    dev = make_device()
    cfg = dataclasses.replace(
        config, serial=dataclasses.replace(config.serial, watchdog=0.05, watchdog_action="neutral")
    )
    bus = SerialRobot.open(cfg, port=dev.port)
    bus.apply([1.0] * 16)
    since = len(dev.outputs())
    parked = dev.wait_for_outputs(lambda o: (o.pulses[0] or 0) < 2000, since=since)
    assert parked.pulses == pytest.approx([1610.4] * 16, abs=0.5)  # calibrated centres
    assert bus.status().watchdog_trips == 1
    bus.close()


def test_watchdog_parks_servos_when_the_host_dies(make_device, tmp_path):
    dev = make_device()
    (tmp_path / "hsagait.yaml").write_text("serial: {watchdog: 0.1, watchdog_action: relax}\n")
    script = (
        "import os, sys\n"
        "from hsagait.config import load_config\n"
        "from hsagait.hardware.robot import SerialRobot\n"
        "bus = SerialRobot.open(load_config(), port=sys.argv[1])\n"
        "bus.apply([0.8] * 16)\n"
        "os._exit(0)  # dies without closing anything\n"
    )
    env = dict(os.environ, PYTHONPATH=str(REPO))
    subprocess.run(
        [sys.executable, "-c", script, dev.port], cwd=tmp_path, env=env, check=True, timeout=20
    )
    driven = [i for i, o in enumerate(dev.outputs()) if (o.pulses[0] or 0) > 2000]
    assert driven, "the dead host's apply never reached the device"
    dev.wait_for_outputs(lambda o: all(v is None for v in o.pulses), since=driven[-1])
    assert ServoLink.open(dev.port).status().watchdog_trips == 1


def test_wrong_protocol_version(make_device, config):
    dev = make_device(protocol_version=9)
    expected = rf"speaks protocol 9.*speaks protocol {p.PROTOCOL_VERSION}: flash the"
    with pytest.raises(HardwareError, match=expected):
        SerialRobot.open(config, port=dev.port)
    assert all_off(dev)
    ServoLink.open(dev.port).close()  # the failed open released the port


def test_missing_pca9685(make_device, fast_config):
    dev = make_device(no_pca=True)
    with SerialRobot.open(fast_config, port=dev.port) as bus:
        with pytest.raises(HardwareError, match=r"did not answer on I2C"):
            bus.apply([0.5] * 16)
        st = bus.status()
        assert st.has(p.Flag.I2C_ERROR) and st.i2c_errors >= 3


def test_port_that_does_not_exist(monkeypatch):
    monkeypatch.setattr(
        ports, "list_ports", lambda: [PortInfo("/dev/ttyACM7", "x", 0x16C0, 0x483, None, None)]
    )
    with pytest.raises(HardwareError) as info:
        ServoLink.open("/dev/ttyNOPE0")
    assert str(info.value) == (
        "serial port /dev/ttyNOPE0 does not exist; ports: /dev/ttyACM7 (Teensy)"
    )


def test_port_that_is_busy(device):
    with (
        open_link(device),
        pytest.raises(HardwareError, match=rf"serial port {device.port} is busy .*ports"),
    ):
        ServoLink.open(device.port)


def test_port_that_is_not_permitted(device, monkeypatch):
    real_open = os.open

    def refuse(path: Any, *args: Any, **kwargs: Any) -> int:
        if str(path) == device.port:
            raise PermissionError(13, "Permission denied", str(path))
        return real_open(path, *args, **kwargs)

    monkeypatch.setattr(os, "open", refuse)
    with pytest.raises(HardwareError, match=rf"{device.port} is not permitted.*dialout.*ports"):
        ServoLink.open(device.port)


def test_auto_finds_the_one_teensy(device, monkeypatch):
    teensy = PortInfo(device.port, "Teensy USB Serial", 0x16C0, 0x0483, "123", "PJRC")
    other = PortInfo("/dev/ttyS0", "n/a", None, None, None, None)
    monkeypatch.setattr(ports, "list_ports", lambda: [teensy, other])
    with ServoLink.open("auto") as link:
        assert link.name == device.port and link.identify().channels == 16
    monkeypatch.setattr(ports, "list_ports", lambda: [other])
    with pytest.raises(HardwareError, match=r"'auto': no Teensy found .*ports: /dev/ttyS0"):
        ServoLink.open("auto")
    monkeypatch.setattr(
        ports, "list_ports", lambda: [teensy, dataclasses.replace(teensy, device="/dev/ttyACM9")]
    )
    with pytest.raises(
        HardwareError,
        match=r"2 Teensys found .*give it to `hsagait doctor port PORT` or a `hsagait servo`",
    ):
        ServoLink.open("auto")


def test_pyserial_urls_are_accepted():
    # loop:// echoes our own frames back; they are not replies, so the link times out cleanly.
    link = ServoLink.open("loop://", timeout=0.02, retries=1)
    with link, pytest.raises(HardwareError, match=r"loop://: IDENTIFY failed after 2"):
        link.identify()
    with pytest.raises(HardwareError, match=r"serial port nope://x cannot be opened"):
        ServoLink.open("nope://x")


def fuzz_stream(rng: random.Random, size: int) -> bytes:
    """Random bytes, plausible frames of every command, and mutations of valid frames."""
    extremes = [0, 1, 399, 400, 401, 999, 1500, 2000, 2799, 2800, 2801, 4095, 65535]

    def u16() -> int:
        return rng.choice(extremes) if rng.random() < 0.5 else rng.randrange(65536)

    def payload(cmd: int) -> bytes:
        if cmd == p.Command.SET_ALL:
            return struct.pack("<16H", *(u16() for _ in range(16)))
        if cmd == p.Command.SET_ONE:
            return struct.pack("<BH", rng.randrange(18), u16())
        if cmd == p.Command.LIMITS:
            lo = rng.randrange(350, 2850)
            mid = rng.randrange(lo - 20, 2900)
            return struct.pack("<BHHH", rng.randrange(18), lo, mid, rng.randrange(mid - 20, 2900))
        if cmd == p.Command.WATCHDOG:
            return struct.pack(
                "<HB", rng.choice([10, 50, 60, 200, 1000, 70000 % 65536]), rng.randrange(3)
            )
        if cmd == p.Command.PWM:
            return struct.pack("<I", rng.randrange(19_000_000, 31_000_000))
        if cmd == p.Command.STATUS:
            return bytes([rng.randrange(3)])
        return b""

    out = bytearray()
    commands = [int(c) for c in p.Command] + [0x00, 0x55, 0x82, 0xFF]
    while len(out) < size:
        r = rng.random()
        if r < 0.15:
            out += bytes(rng.randrange(256) for _ in range(rng.randrange(1, 100)))
            continue
        cmd = rng.choice(commands)
        body = payload(cmd)
        if rng.random() < 0.1 and body:
            body = body[: rng.randrange(len(body))]  # wrong length
        frame = bytearray(p.encode_command(cmd, rng.randrange(256), body))
        if r > 0.7:  # mutate a valid frame
            for _ in range(rng.randrange(1, 4)):
                if not frame:
                    break
                kind = rng.randrange(4)
                i = rng.randrange(len(frame))
                if kind == 0:
                    frame[i] ^= 1 << rng.randrange(8)
                elif kind == 1 and len(frame) > 2:
                    del frame[i]
                elif kind == 2:
                    frame.insert(i, rng.randrange(256))
                else:
                    frame = frame[:i]
        out += frame
    return bytes(out)


def test_parser_fuzz_never_crashes_nor_leaves_the_limits(device_binary):
    rng = random.Random(2024)
    data = fuzz_stream(rng, 2_000_000)  # about 1 s through the sanitized build
    code, output = run_fuzz(device_binary, data, timeout=60)
    assert code == 0, output
    fields = dict(kv.split("=") for kv in output.split()[1:])
    assert fields["violations"] == "0"
    assert int(fields["bytes"]) == len(data)
    # The run reached every part it is meant to exercise.
    for name in (
        "frames_ok",
        "crc_errors",
        "frame_errors",
        "command_errors",
        "watchdog_trips",
        "clamp_events",
        "pulses_seen",
    ):
        assert int(fields[name]) > 0, (name, output)


def test_fuzz_checker_catches_a_violation(device_binary):
    # The checker itself: valid traffic at 1900 µs passes the core's limits (default max
    # 2000 µs), and is reported when the checker is told the max is 1800 µs.
    frames = b"".join(
        p.encode_command(p.Command.SET_ONE, i % 255 + 1, struct.pack("<BH", i % 16, 1900))
        for i in range(100)
    )
    code, output = run_fuzz(device_binary, frames)
    assert code == 0 and "frames_ok=100 " in output and "violations=0" in output
    code, output = run_fuzz(device_binary, frames, extra=("--check-max-us", "1800"))
    assert code == 3
    assert "violation at byte" in output and "pulse outside the channel's limits" in output


def test_socket_url_reaches_the_device(device):
    """socket://127.0.0.1:PORT through a relay thread to the virtual device's pty."""
    import select
    import socket
    import threading
    import tty

    server = socket.create_server(("127.0.0.1", 0))
    port = server.getsockname()[1]
    stop = threading.Event()

    def relay() -> None:
        conn, _ = server.accept()
        fd = os.open(device.port, os.O_RDWR | os.O_NOCTTY)
        tty.setraw(fd)
        try:
            while not stop.is_set():
                ready, _, _ = select.select([conn, fd], [], [], 0.05)
                if conn in ready:
                    data = conn.recv(4096)
                    if not data:
                        return
                    os.write(fd, data)
                if fd in ready:
                    conn.sendall(os.read(fd, 4096))
        finally:
            os.close(fd)
            conn.close()

    thread = threading.Thread(target=relay, daemon=True)
    thread.start()
    try:
        with ServoLink.open(f"socket://127.0.0.1:{port}", timeout=0.5) as link:
            assert link.identify().channels == 16
            assert link.set_one(1, 1300) == 0
        assert device.current_outputs()[1] == pytest.approx(1300, abs=3)
    finally:
        stop.set()
        thread.join(timeout=2)
        server.close()
