"""A lab session end to end on the virtual HSABot: the real serial driver, frame-grab thread
and tracker, against the firmware core, MuJoCo and rendered frames; and `hsagait virtual`
itself (its printout, its config, Ctrl-C)."""

from __future__ import annotations

import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time

import pytest
import yaml

from hsagait.config import load_config
from tests.cli import run
from tests.conftest import REPO, SHIPPED

NEUTRAL_US = 1610.4  # the packaged centre, 1611 µs, on the fake chip's ticks


@pytest.mark.slow
def test_doctor_servo_play_and_measure_through_the_virtual_robot(start_robot, tmp_path):
    v = start_robot()
    cfg = str(v.config)
    config = load_config(v.config)
    assert config.robot == "hsabot" and config.serial.port == str(v.robot.link)

    ports = run("-c", cfg, "ports")
    assert ports.exit_code == 0, ports.output
    assert f"serial.port {v.robot.link} -> a pseudo-terminal (e.g. `hsagait virtual`)" in (
        ports.stdout
    )
    doctor = run("-c", cfg, "doctor")
    assert doctor.exit_code == 0, doctor.output
    for check in ("port", "firmware", "servo link", "camera", "origin tag", "robot tag"):
        assert re.search(rf"^ok   {check}: ", doctor.stdout, re.M), doctor.stdout
    assert f"ok   camera: {v.robot.camera_url} gives frames" in doctor.stdout

    mark = len(v.events)
    shown = run("-c", cfg, "servo", "primitive", "A", "extend", "--hold", "0.4")
    assert shown.exit_code == 0, shown.output
    assert "sent  A: 1.00 0.00 1.00 0.00 (extend) on channels 0 1 2 3" in shown.stdout
    assert "A: 1.00 0.00 1.00 0.00 (extend) | B: 0.50 0.50 0.50 0.50 (neutral)" in v.wait_for(
        r"\(extend\)", after=mark
    )

    gait = tmp_path / "forward.yaml"
    shutil.copy(SHIPPED / "forward.yaml", gait)
    start = v.robot.truth()
    played = run("-c", cfg, "play", str(gait), "--cycles", "6")
    assert played.exit_code == 0, played.output
    end = v.robot.truth()
    forward = (end.x - start.x) * math.cos(start.theta) + (end.y - start.y) * math.sin(start.theta)
    assert forward > 0.004, (start, end)  # the simulator walks it ~3 mm per cycle

    measured = run("-c", cfg, "measure", str(gait), "--cycles", "3", "--repeats", "2")
    assert measured.exit_code == 0, measured.output
    row = next(ln for ln in measured.stdout.splitlines() if ln.startswith("│ forward"))
    x_bl = float(row.split("│")[2].split("±")[0])
    assert 0.005 < x_bl < 0.04, row  # the simulator's ~0.022 BL/cycle
    stored = yaml.safe_load(gait.read_text())["velocity"]
    assert stored["repeats"] == 2 and stored["mean"][0] > 0
    # Every command parked the servos on exit (neutral): the board drives neutral now.
    last = v.robot.logs[-1].read_text().splitlines()
    outs = [ln for ln in last if ln.startswith("out ")]
    assert all(float(p) == pytest.approx(NEUTRAL_US, abs=0.5) for p in outs[-1].split()[2:])


@pytest.mark.slow
def test_hsagait_virtual_prints_where_it_is_writes_its_config_and_stops_on_ctrl_c(
    device_binary, tmp_path
):
    link = tmp_path / "run" / "tty"
    cfg = tmp_path / "virtual.yaml"
    cfg.write_text("format: 1\ntags: {lost_tag_timeout: 2.0}\n")  # an earlier file: kept
    env = dict(os.environ, HSAGAIT_VIRTUAL_SERVO=str(device_binary), PYTHONPATH=str(REPO))
    proc = subprocess.Popen(
        [
            *(sys.executable, "-m", "hsagait", "-c", str(cfg), "virtual", "--link", str(link)),
            *("--camera-port", "0", "--write-config", str(cfg), "--reverse", "A1"),
        ],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        cwd=tmp_path,
    )
    lines = []
    try:
        assert proc.stdout is not None
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            line = proc.stdout.readline()
            lines.append(line)
            if line.startswith("Ctrl-C stops") or not line:
                break
        text = "".join(lines)
        assert f"serial port  {link}  (-> /dev/pts/" in text, text
        assert re.search(r"camera       http://127\.0\.0\.1:\d+/stream\.mjpg  \(1280x720", text)
        assert "servo 1 (A1): mounted reversed" in text
        assert f"wrote {cfg} (previous version kept as " in text
        written = load_config(cfg)
        assert written.robot == "hsabot" and written.serial.port == str(link)
        assert written.tags.lost_tag_timeout == 2.0  # the lab's own settings are kept
        assert written.camera.fx == 1000.0 and str(written.camera.device).startswith("http://")
        assert written.servos[1].direction == 1  # an injected fault is not written down
        assert os.path.realpath(link).startswith("/dev/pts/")
        proc.stdin.write("status\n")  # type: ignore[union-attr]
        proc.stdin.flush()  # type: ignore[union-attr]
        time.sleep(0.5)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 130, err  # Ctrl-C exits 130 from every command (issue 33)
    assert "cable in;" in out and "stopping" in out and "servo logs kept: " in out, out
    assert "A: off off off off (off)" in out
    assert not link.exists(), err
    assert err == "interrupted: virtual robot stopped, its serial port and camera closed\n", err


@pytest.mark.slow
def test_calibrate_camera_and_tags_through_the_virtual_camera(start_robot):
    v = start_robot()  # older frames allowed on a loaded machine (conftest.LOADED)
    cfg = str(v.config)
    v.robot.set_board(True)  # someone holds the printed ChArUco board under the camera
    calibrated = run("-c", cfg, "calibrate", "camera", "--views", "6", "--interval", "0.5")
    assert calibrated.exit_code == 0, calibrated.output
    assert f"wrote camera intrinsics and distortion to {cfg}" in calibrated.stdout
    camera = load_config(v.config).camera
    assert camera.fx == pytest.approx(1000.0, rel=0.01) and camera.cy == pytest.approx(360, abs=5)
    v.robot.set_board(False)
    tags = run("-c", cfg, "calibrate", "tags", "--frames", "10")
    assert tags.exit_code == 0, tags.output
    assert "both tags seen" in tags.stdout
    height = re.search(r"camera (\d+\.\d) mm above the table", tags.stdout)
    assert height is not None and float(height.group(1)) == pytest.approx(1200, abs=15)
