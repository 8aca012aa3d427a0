"""The firmware sources: a portable core, and a sketch that type-checks against the Teensy API."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

from hsagait.hardware import protocol as p
from hsagait.hardware.virtual import FIRMWARE_DIR

CORE = FIRMWARE_DIR / "hsagait_servo" / "src" / "core"
SHIM = Path(__file__).parent / "arduino_shim"


def test_core_is_portable():
    for source in sorted(CORE.iterdir()):
        includes = re.findall(r'#include [<"]([^>"]+)[>"]', source.read_text())
        for name in includes:
            assert name in ("stddef.h", "stdint.h") or (CORE / name).exists(), (source, name)


def test_python_and_firmware_constants_agree():
    header = (CORE / "protocol.h").read_text()

    def const(name: str) -> int:
        match = re.search(rf"\b{name} = (0x[0-9A-Fa-f]+|\d+)[;,]", header)
        assert match, name
        return int(match.group(1), 0)

    assert const("kProtocolVersion") == p.PROTOCOL_VERSION
    assert const("kHardMinUs") == p.HARD_MIN_US and const("kHardMaxUs") == p.HARD_MAX_US
    assert const("kWatchdogMinMs") == p.WATCHDOG_MIN_MS
    assert const("kMaxDecoded") == p.MAX_DECODED
    version = ".".join(str(const(f"kFirmware{part}")) for part in ("Major", "Minor", "Patch"))
    assert f"hsagait-servo {version}" == p.FIRMWARE
    for command in p.Command:
        name = "k" + "".join(w.capitalize() for w in command.name.split("_"))
        assert const(name) == command.value, name


@pytest.mark.skipif(shutil.which("c++") is None, reason="needs a C++ compiler")
def test_sketch_type_checks_against_the_teensy_api():
    sketch = FIRMWARE_DIR / "hsagait_servo" / "hsagait_servo.ino"
    result = subprocess.run(
        [
            "c++",
            "-std=c++17",
            "-fsyntax-only",
            "-Wall",
            "-Wextra",
            "-Werror",
            f"-I{SHIM}",
            "-x",
            "c++",
            str(sketch),
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0, result.stderr
