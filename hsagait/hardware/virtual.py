"""The virtual servo device: the firmware's protocol core built for the host with a fake PCA9685.

:func:`build_virtual_device` compiles ``firmware/host`` with the system C++ compiler;
:class:`VirtualDevice` runs it behind a pseudo-terminal, so the driver opens its path with
pyserial exactly as it opens the Teensy. The device's log records every I2C transaction and
every change of the outputs the fake chip drives. Needs a source checkout (firmware/ beside
hsagait/).
"""

from __future__ import annotations

import ctypes
import os
import select
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from hsagait.errors import HardwareError

FIRMWARE_DIR = Path(__file__).resolve().parents[2] / "firmware"
CORE_SOURCES = ("codec.cpp", "pca9685.cpp", "servo_link.cpp")
BINARY_NAME = "hsagait-virtual-servo"


def host_sources(firmware: Path = FIRMWARE_DIR) -> list[Path]:
    """The C++ sources of the host build (the same core files the Teensy sketch compiles)."""
    core = firmware / "hsagait_servo" / "src" / "core"
    sources = [firmware / "host" / "host_main.cpp", *(core / name for name in CORE_SOURCES)]
    missing = [str(s) for s in sources if not s.is_file()]
    if missing:
        raise HardwareError(
            f"firmware sources not found ({', '.join(missing)}); the virtual device needs a "
            f"source checkout of hsagait"
        )
    return sources


def build_virtual_device(
    out_dir: Path, *, sanitize: bool = False, firmware: Path = FIRMWARE_DIR
) -> Path:
    """Compile the virtual device into ``out_dir``; return the binary's path."""
    compiler = os.environ.get("CXX") or shutil.which("c++") or shutil.which("g++")
    if compiler is None:
        raise HardwareError("no C++ compiler found (install g++) to build the virtual device")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    binary = out_dir / (BINARY_NAME + ("-san" if sanitize else ""))
    flags = ["-std=c++17", "-Wall", "-Wextra", "-Werror"]
    if sanitize:
        flags += ["-O1", "-g", "-fsanitize=address,undefined", "-fno-sanitize-recover=all"]
    else:
        flags += ["-O2"]
    cmd = [compiler, *flags, "-o", str(binary), *map(str, host_sources(firmware))]
    result = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if result.returncode != 0:
        first = (result.stderr or result.stdout).strip().splitlines()[:1]
        raise HardwareError(f"building the virtual device failed: {' '.join(first)}")
    return binary


PR_SET_PDEATHSIG = 1  # prctl(2): the signal a child gets when the thread that made it ends
_SPAWNER = ThreadPoolExecutor(max_workers=1, thread_name_prefix="hsagait-spawn")


def _tie_to(parent: int) -> Callable[[], None] | None:
    """The ``preexec_fn`` that makes a child die with this process (Linux: SIGTERM when the
    parent dies, ``kill -9`` included); None elsewhere."""
    if not sys.platform.startswith("linux"):
        return None
    libc = ctypes.CDLL(None, use_errno=True)  # loaded before the fork, only called after it

    def tie() -> None:
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
        if os.getppid() != parent:  # the parent died before the tie was made
            os._exit(1)

    return tie


def spawn_tied(args: Sequence[str], **popen: object) -> subprocess.Popen[bytes]:
    """``subprocess.Popen(args, **popen)`` for a child that must not outlive this process.

    The kernel ties a child to the *thread* that forked it, so every child is forked by one
    thread that lives as long as the process (an unplug fault re-plugs the board from a
    short-lived thread: its device must not die with that thread)."""
    tie = _tie_to(os.getpid())

    def start() -> subprocess.Popen[bytes]:
        return subprocess.Popen(list(args), preexec_fn=tie, **popen)  # type: ignore[call-overload]

    return _SPAWNER.submit(start).result()


@dataclass(frozen=True)
class Outputs:
    """One ``out`` line of the device log: time (ms) and each channel's pulse (µs) or None."""

    t_ms: int
    pulses: tuple[float | None, ...]


class VirtualDevice:
    """A running virtual device on a pty. Use as a context manager; ``port`` is its path."""

    def __init__(
        self,
        binary: Path,
        *,
        log_path: Path | None = None,
        watchdog_ms: int | None = None,
        protocol_version: int | None = None,
        oscillator_hz: int | None = None,
        no_pca: bool = False,
    ) -> None:
        self.binary = Path(binary)
        self.log_path = Path(log_path) if log_path is not None else None
        self.args = ["--pty"]
        if self.log_path is not None:
            self.args += ["--log", str(self.log_path)]
        if watchdog_ms is not None:
            self.args += ["--watchdog-ms", str(watchdog_ms)]
        if protocol_version is not None:
            self.args += ["--protocol-version", str(protocol_version)]
        if oscillator_hz is not None:
            self.args += ["--osc", str(oscillator_hz)]
        if no_pca:
            self.args.append("--no-pca")
        self.process: subprocess.Popen[bytes] | None = None
        self.port = ""

    def start(self, timeout: float = 5.0) -> VirtualDevice:
        env = dict(os.environ, ASAN_OPTIONS="detect_leaks=0:abort_on_error=0")
        self.process = spawn_tied(
            [str(self.binary), *self.args],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            env=env,
        )
        stdout = self.process.stdout
        ready = select.select([stdout], [], [], timeout)[0] if stdout is not None else []
        line = stdout.readline().decode().strip() if ready and stdout is not None else ""
        if not line.startswith("/"):
            self.stop()
            raise HardwareError(f"virtual device did not start (printed {line!r})")
        self.port = line
        return self

    def pause(self) -> None:
        """Freeze the device (it stops answering, like a hung board)."""
        if self.process is not None:
            self.process.send_signal(signal.SIGSTOP)

    def resume(self) -> None:
        if self.process is not None:
            self.process.send_signal(signal.SIGCONT)

    def stop(self) -> str:
        """Stop the device; return what it wrote on stderr (sanitizer reports, if any)."""
        if self.process is None:
            return ""
        proc, self.process = self.process, None
        proc.send_signal(signal.SIGCONT)
        proc.terminate()
        try:
            _, err = proc.communicate(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
            _, err = proc.communicate()
        return err.decode(errors="replace")

    def __enter__(self) -> VirtualDevice:
        return self.start() if self.process is None else self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # -- the log --------------------------------------------------------------------------

    def log_lines(self) -> list[str]:
        if self.log_path is None or not self.log_path.exists():
            return []
        return self.log_path.read_text().splitlines()

    def i2c_writes(self) -> list[bytes]:
        """Every I2C write transaction (register pointer first), in order."""
        out = []
        for line in self.log_lines():
            if line.startswith("i2c "):
                parts = line.split()
                out.append(bytes(int(b, 16) for b in parts[3:]))
        return out

    def outputs(self) -> list[Outputs]:
        """Every change of the fake chip's outputs, in order."""
        out = []
        for line in self.log_lines():
            if line.startswith("out "):
                parts = line.split()
                pulses = tuple(None if v == "off" else float(v) for v in parts[2:])
                out.append(Outputs(int(parts[1]), pulses))
        return out

    def current_outputs(self) -> tuple[float | None, ...]:
        outs = self.outputs()
        return outs[-1].pulses if outs else (None,) * 16

    def wait_for_outputs(
        self, predicate: Callable[[Outputs], bool], *, since: int = 0, timeout: float = 2.0
    ) -> Outputs:
        """Poll the log for an output line (after the first ``since``) satisfying ``predicate``."""
        deadline = time.monotonic() + timeout
        while True:
            for o in self.outputs()[since:]:
                if predicate(o):
                    return o
            if time.monotonic() > deadline:
                raise HardwareError("virtual device: expected outputs did not appear in time")
            time.sleep(0.01)


class CoreCodec:
    """The firmware core's COBS and CRC-16, run by the host build's ``--codec`` mode.

    One process answers one line per request, so property tests can cross-check the host's
    codec against the device's byte for byte. Use as a context manager.
    """

    def __init__(self, binary: Path) -> None:
        env = dict(os.environ, ASAN_OPTIONS="detect_leaks=0")
        self._proc = subprocess.Popen(
            [str(binary), "--codec"],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            env=env,
            text=True,
            bufsize=1,
        )

    def _ask(self, op: str, data: bytes) -> str:
        stdin, stdout = self._proc.stdin, self._proc.stdout
        if stdin is None or stdout is None:
            raise HardwareError("the codec process is not running")
        stdin.write(f"{op} {data.hex()}\n")
        stdin.flush()
        answer = stdout.readline()
        if not answer:
            raise HardwareError("the codec process ended")
        return answer.strip()

    def cobs_encode(self, data: bytes) -> bytes:
        return bytes.fromhex(self._ask("e", data))

    def cobs_decode(self, data: bytes) -> bytes | None:
        """The device's decoding (at most 64 bytes out), or None if it refuses the input."""
        answer = self._ask("d", data)
        return None if answer == "-" else bytes.fromhex(answer)

    def cobs_decode_prefix(self, data: bytes) -> bytes:
        """What the device decodes of the beginning of ``data`` (for a NAK's sequence byte)."""
        return bytes.fromhex(self._ask("p", data))

    def crc16(self, data: bytes) -> int:
        return int(self._ask("c", data), 16)

    def close(self) -> None:
        if self._proc.stdin is not None:
            self._proc.stdin.close()
        try:
            self._proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            self._proc.kill()
            self._proc.wait()
        if self._proc.stdout is not None:
            self._proc.stdout.close()

    def __enter__(self) -> CoreCodec:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def run_fuzz(
    binary: Path, data: bytes, *, timeout: float = 60.0, extra: tuple[str, ...] = ()
) -> tuple[int, str]:
    """Feed ``data`` through the device's fuzz mode; return (exit code, its output)."""
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=0")
    result = subprocess.run(
        [str(binary), "--fuzz", *extra],
        input=data,
        capture_output=True,
        timeout=timeout,
        env=env,
        check=False,
    )
    return result.returncode, (result.stdout + result.stderr).decode(errors="replace")
