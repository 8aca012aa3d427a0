"""The device tools through Typer's test runner, against the virtual device."""

from __future__ import annotations

import re
from pathlib import Path

import cv2
import numpy as np
import pytest
import yaml

from hsagait.hardware import ports
from hsagait.hardware import protocol as p
from hsagait.hardware.ports import PortInfo
from hsagait.library import shipped_folder
from tests.cli import one_line_error, run

GAITS = shipped_folder()


@pytest.fixture(autouse=True)
def _clean_cwd(tmp_path, monkeypatch):
    """Run each command in an empty folder: no developer's ./hsagait.yaml leaks in."""
    monkeypatch.chdir(tmp_path)


def test_ports_marks_teensys(monkeypatch):
    monkeypatch.setattr(
        ports,
        "list_ports",
        lambda: [
            PortInfo("/dev/ttyACM0", "USB Serial", 0x16C0, 0x0483, "9876", "Teensyduino"),
            PortInfo("/dev/ttyS0", "n/a", None, None, None, None),
        ],
    )
    result = run("ports")
    assert result.exit_code == 0, result.output
    rows = {ln.split()[1]: ln for ln in result.stdout.splitlines() if "/dev/" in ln}
    assert "16c0:0483" in rows["/dev/ttyACM0"] and "yes" in rows["/dev/ttyACM0"]
    assert "yes" not in rows["/dev/ttyS0"]
    monkeypatch.setattr(ports, "list_ports", lambda: [])
    assert "no serial ports found" in run("ports").stdout


def test_servo_set_holds_then_parks(device):
    result = run("servo", "set", "3", "0.75", "--hold", "0.1", "--port", device.port)
    assert result.exit_code == 0, result.output
    assert "channel 3 = servo 3 (leg A, actuator 3): state 0.75 -> 2041 µs" in result.stdout
    assert "servos parked (neutral)" in result.stdout
    held = [o.pulses[3] for o in device.outputs() if o.pulses[3] is not None]
    assert held[0] == pytest.approx(2041, abs=3)  # 1611 + 0.8 * 0.5 * 1075
    assert device.current_outputs() == pytest.approx([1610.4] * 16, abs=0.5)


def test_servo_neutral_and_relax(device):
    result = run("servo", "neutral", "-p", device.port)
    assert result.exit_code == 0 and "at neutral" in result.stdout
    assert device.current_outputs() == pytest.approx([1610.4] * 16, abs=0.5)
    result = run("servo", "relax", "-p", device.port)
    assert result.exit_code == 0 and "relaxed" in result.stdout
    assert all(v is None for v in device.current_outputs())


def test_servo_primitive_shows_one_leg(device):
    result = run("servo", "primitive", "B", "extend", "--hold", "0", "-p", device.port)
    assert result.exit_code == 0, result.output
    shown = [o for o in device.outputs() if (o.pulses[4] or 0) > 2000]
    assert shown, result.output
    pulses = shown[0].pulses
    assert pulses[4] == pytest.approx(2471, abs=3) and pulses[5] == pytest.approx(752, abs=5)
    assert pulses[0] == pytest.approx(1610.4, abs=0.5)  # other legs at neutral
    assert re.search(r"│\s+4 │\s+4 │\s+1 │\s+2471 │", result.stdout)


def test_servo_status(device):
    result = run("servo", "status", "-p", device.port)
    assert result.exit_code == 0, result.output
    assert p.FIRMWARE in result.stdout and "1000 ms, then neutral" in result.stdout


def test_jog_saves_calibration_into_the_user_config(device, tmp_path):
    user = tmp_path / "hsagait.yaml"
    user.write_text("step_delay: 0.25\nservos:\n  2: {direction: -1}\n")
    keys = "aaaaa1" + "dddd2" + "DDDDD3" + "s"  # min 1561, centre 1601, max 1851
    result = run("servo", "jog", "5", "-p", device.port, input=keys)
    assert result.exit_code == 0, result.output
    assert "saved servos.5: pulse_us [1561, 1601, 1851], direction +1" in result.stdout
    saved = yaml.safe_load(user.read_text())
    assert saved["step_delay"] == 0.25 and saved["servos"][2] == {"direction": -1}
    assert saved["servos"][5] == {"pulse_us": [1561, 1601, 1851], "direction": 1}
    jogged = [o.pulses[5] for o in device.outputs() if o.pulses[5] is not None]
    assert min(jogged) == pytest.approx(1561, abs=5) and max(jogged) == pytest.approx(1851, abs=5)
    # The saved calibration is what the next command uses.
    result = run("servo", "set", "5", "0.5", "--hold", "0", "-p", device.port)
    assert "state 0.5 -> 1601 µs" in result.stdout


def test_jog_refuses_bad_marks_and_quits_without_saving(device, tmp_path):
    result = run("servo", "jog", "5", "-p", device.port, input="D" * 30 + "1sq")
    assert result.exit_code == 0, result.output
    assert "not saved: min 3111" not in result.stdout  # clamped to the hard limit of 2800
    assert "not saved: min 2800 < centre 1611 < max 2686 µs must hold" in result.stdout
    assert "quit without saving" in result.stdout
    assert not (tmp_path / "hsagait.yaml").exists()


def test_doctor_all_good(device):
    result = run("doctor", "--no-camera", "-p", device.port)
    assert result.exit_code == 0, result.output
    assert f"ok   firmware: {p.FIRMWARE}, protocol {p.PROTOCOL_VERSION}" in result.stdout
    assert "all checks passed (3 not checked)" in result.stdout
    assert all(v is None for v in device.current_outputs())  # the doctor moves nothing


def test_doctor_reports_each_problem_with_its_fix(make_device, tmp_path):
    dev = make_device(no_pca=True)
    result = run("doctor", "--no-camera", "-p", dev.port)
    assert result.exit_code == 1
    assert re.search(r"FAIL servo link: the PCA9685 does not answer on I2C .*SDA", result.stdout)
    dev = make_device(protocol_version=3)
    result = run("doctor", "--no-camera", "-p", dev.port)
    assert f"FAIL firmware: {p.FIRMWARE} speaks protocol 3" in result.stdout
    assert "flash the firmware in firmware/" in result.stdout
    result = run("doctor", "--no-camera", "-p", "/dev/ttyNOPE3")
    assert "FAIL port: serial port /dev/ttyNOPE3 does not exist" in result.stdout
    assert "1 problem(s) found" in result.stdout


def lab_yaml(config, frames: Path) -> str:
    """A user config whose camera is a folder of frames, calibrated to the simulated lens."""
    from tests.tracking.synth import lab_camera_yaml

    return yaml.safe_dump(lab_camera_yaml(config, device=str(frames)))


def test_doctor_checks_camera_and_both_tags(device, config, tmp_path):
    frames = tmp_path / "frames"
    frames.mkdir()
    for i in range(3):
        cv2.imwrite(str(frames / f"f{i}.png"), np.full((720, 1280), 200, np.uint8))
    (tmp_path / "hsagait.yaml").write_text(lab_yaml(config, frames))
    result = run("doctor", "-p", device.port)
    assert result.exit_code == 1, result.output
    assert "ok   camera:" in result.stdout
    assert "ok   camera calibration: fx 1000, fy 1000, cx 640, cy 360 px" in result.stdout
    origin = r"FAIL origin tag: origin tag \(id 0, tag36h11\) never seen in 3 frames: put"
    assert re.search(origin, result.stdout), result.stdout
    robot = r"FAIL robot tag: robot tag \(id 1, tag36h11\) never seen in 3 frames: put"
    assert re.search(robot, result.stdout), result.stdout
    assert "2 problem(s) found" in result.stdout


@pytest.mark.parametrize(
    ("args", "pattern"),
    [
        (("servo", "set", "16", "0.5"), r"CHANNEL: value 16 is outside 0-15"),
        (("servo", "set", "0", "1.5"), r"STATE: value 1.5 is outside \[0, 1\]"),
        (("servo", "primitive", "E", "extend"), r"unknown leg 'E'"),
        (("servo", "primitive", "A", "extnd"), r"did you mean 'extend'"),
        (("servo", "jog", "0", "--step", "0"), r"--step: value 0 is outside 1-200"),
        (("servo", "neutral", "--port", "/dev/ttyNOPE1"), r"/dev/ttyNOPE1 does not exist"),
    ],
)
def test_bad_input_gives_one_line(args, pattern):
    one_line_error(run(*args), pattern)


def test_doctor_all_good_with_camera_frames(device, config, tmp_path):
    from hsagait.interfaces import Pose
    from hsagait.sim.camera import SimCamera

    camera = SimCamera(config, None, None)  # type: ignore[arg-type]
    frames = tmp_path / "frames"
    frames.mkdir()
    for i in range(3):
        cv2.imwrite(str(frames / f"{i:03d}.png"), camera.render(Pose(0.2, 0.05, 0.3, 0), i))
    (tmp_path / "hsagait.yaml").write_text(lab_yaml(config, frames))
    result = run("doctor", "-p", device.port)
    assert result.exit_code == 0, result.output
    assert "ok   origin tag: id 0 (tag36h11) seen" in result.stdout
    assert "ok   robot tag: id 1 (tag36h11) seen" in result.stdout
    assert "all checks passed" in result.stdout


def test_no_teensy_hint_is_true_for_commands_without_port(monkeypatch, tmp_path):
    monkeypatch.setattr(
        ports, "list_ports", lambda: [PortInfo("/dev/ttyS0", "n/a", None, None, None, None)]
    )
    (tmp_path / "g.yaml").write_text((GAITS / "forward.yaml").read_text())
    result = run("play", "g.yaml", "--robot", "hsabot")
    assert result.exit_code == 1, result.output
    lines = [ln for ln in result.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, result.stderr
    assert "no Teensy found" in lines[0], lines[0]
    assert (
        "set serial.port in hsagait.yaml (or give it to `hsagait doctor --port PORT` or a "
        in lines[0]
    )
    assert "ports: /dev/ttyS0" in lines[0] and "pass --port PATH" not in lines[0]


def test_doctor_firmware_fix_is_not_run_doctor(tmp_path):
    (tmp_path / "hsagait.yaml").write_text("serial: {timeout: 0.02, retries: 1}\n")
    result = run("doctor", "--no-camera", "-p", "loop://")  # echoes: nothing ever answers
    assert result.exit_code == 1, result.output
    line = next(ln for ln in result.stdout.splitlines() if "firmware:" in ln)
    assert line.startswith("FAIL firmware: no valid answer on loop:// (IDENTIFY failed after 2")
    assert "`hsagait ports`" in line and "flash the firmware in firmware/" in line
    assert "hsagait doctor" not in line


def test_doctor_reports_every_check_without_a_camera(device, tmp_path):
    (tmp_path / "hsagait.yaml").write_text("camera: {device: /dev/video99}\n")
    result = run("doctor", "-p", device.port)
    assert result.exit_code == 1, result.output
    out = result.stdout
    assert "FAIL camera: no camera at /dev/video99; cameras found:" in out
    assert "set camera.device in hsagait.yaml" in out and "--source" not in out
    assert "skip tags: not checked: no camera" in out
    assert "FAIL camera calibration: the camera is not calibrated" in out
    assert "2 problem(s) found" in out
    result = run("doctor", "--no-camera", "-p", device.port)
    assert "skip camera: not checked: --no-camera" in result.stdout
    assert "skip tags: not checked: --no-camera" in result.stdout


@pytest.mark.parametrize(
    "args",
    [
        ("servo", "set", "0", "0.5", "--hold", "-1"),
        ("servo", "primitive", "A", "extend", "--hold", "-1"),
    ],
)
def test_hold_is_checked_before_the_port_opens(args):
    result = run(*args, "--port", "/dev/ttyNOPE2")
    assert result.exit_code == 1
    assert result.stderr.strip() == "error: --hold: value -1 is outside [0, 3600] seconds"


def test_servo_help_gives_the_channel_range():
    result = run("servo", "set", "--help")
    assert result.exit_code == 0 and "PCA9685 output, 0-15" in result.stdout


def test_doctor_fails_a_hardware_config_without_calibrated_intrinsics(device, config, tmp_path):
    """Issue 12 item 11: `robot: hsabot` must not inherit the simulator's lens: with no
    intrinsics of its own the camera is uncalibrated, and the doctor names the fix."""
    from hsagait.interfaces import Pose
    from hsagait.sim.camera import SimCamera

    camera = SimCamera(config, None, None)  # type: ignore[arg-type]
    frames = tmp_path / "frames"
    frames.mkdir()
    for i in range(2):
        cv2.imwrite(str(frames / f"{i:03d}.png"), camera.render(Pose(0.2, 0.05, 0.3, 0), i))
    (tmp_path / "hsagait.yaml").write_text(f"robot: hsabot\ncamera: {{device: {frames}}}\n")
    result = run("doctor", "-p", device.port)
    assert result.exit_code == 1, result.output
    out = result.stdout
    assert "ok   camera: " in out  # the camera itself works
    line = next(ln for ln in out.splitlines() if "camera calibration:" in ln)
    assert line.startswith("FAIL camera calibration: the camera is not calibrated: ")
    assert "hsagait.yaml sets no camera.fx" in line
    assert "run `hsagait calibrate camera`" in line and "--" not in line
    assert "skip tags: not checked: the camera is not calibrated" in out
    assert "1 problem(s) found" in out


def test_doctor_link_check_never_says_run_the_doctor():
    from hsagait.cli.devices import _link_checks
    from hsagait.hardware.link import NoAnswerError

    class Silent:
        def handshake(self) -> None:
            raise NoAnswerError(
                "servo device on X: HELLO failed after 4 attempt(s): no reply within 0.2 s; "
                "check the USB cable and that the hsagait firmware runs (`hsagait doctor`)",
                "HELLO failed after 4 attempt(s): no reply within 0.2 s",
            )

    [check] = _link_checks(Silent())  # type: ignore[arg-type]
    assert not check.ok and "hsagait doctor" not in check.detail
    assert check.detail.startswith("the firmware stopped answering (HELLO failed after 4")
