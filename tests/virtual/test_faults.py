"""Injected faults on the virtual HSABot and what the lab's commands make of them: wiring faults
show on `servo primitive` against the robot's servo report, a reversed servo is fixed by
`servo jog`; a loose cable stops the search with its log kept and the search resumes; a covered
tag pauses it; dropped and late frames are ridden out, a stalled camera is named."""

from __future__ import annotations

import re
import shutil
import threading

import pytest
import yaml

from hsagait.search.log import read_log
from hsagait.virtual import Faults
from tests.cli import run
from tests.conftest import SHIPPED
from tests.virtual.conftest import CtrlC, evaluations

SEARCH = ("search", "--reward", "forward", "--cycles", "1", "--out", "found.yaml")


def _x_speed(result) -> float:  # type: ignore[no-untyped-def]
    row = next(ln for ln in result.stdout.splitlines() if ln.startswith("│ forward"))
    return float(row.split("│")[2].split("±")[0])


@pytest.mark.slow
def test_a_reversed_servo_shows_on_servo_primitive_and_servo_jog_fixes_it(start_robot, tmp_path):
    v = start_robot(faults=Faults(reverse=(1,)))  # A1 mounted the other way round
    cfg = str(v.config)
    mark = len(v.events)
    shown = run("-c", cfg, "servo", "primitive", "A", "extend", "--hold", "0.4")
    assert "sent  A: 1.00 0.00 1.00 0.00 (extend) on channels 0 1 2 3" in shown.stdout
    report = v.wait_for(r"A: 1\.00 1\.00 1\.00 0\.00", after=mark)
    assert "A: 1.00 1.00 1.00 0.00 (no primitive)" in report  # actuator 1 went the other way

    jog = run("-c", cfg, "servo", "jog", "1", input="rs")  # r: reverse the direction, s: save
    assert jog.exit_code == 0, jog.output
    assert f"saved servos.1: pulse_us [537, 1611, 2686], direction -1 to {cfg}" in jog.stdout
    assert yaml.safe_load(v.config.read_text())["servos"][1]["direction"] == -1

    mark = len(v.events)
    shown = run("-c", cfg, "servo", "primitive", "A", "extend", "--hold", "0.4")
    assert shown.exit_code == 0, shown.output
    assert "A: 1.00 0.00 1.00 0.00 (extend)" in v.wait_for(r"\(extend\)", after=mark)

    log = tmp_path / "search.jsonl"
    with CtrlC(log, 4):
        searched = run("-c", cfg, *SEARCH, "--log", str(log))
    assert searched.exit_code == 130, searched.output
    assert f"log kept: {log}" in searched.stderr
    assert len(read_log(log).evaluations) >= 4


@pytest.mark.slow
def test_swapped_channels_and_a_dead_servo_show_on_servo_primitive(start_robot):
    v = start_robot(faults=Faults(swap=((0, 5),), dead=(15,)))
    cfg = str(v.config)
    doctor = run("-c", cfg, "doctor", "--no-camera")  # the link cannot see the wiring
    assert doctor.exit_code == 0 and "all checks passed" in doctor.stdout, doctor.output

    mark = len(v.events)
    run("-c", cfg, "servo", "primitive", "A", "extend", "--hold", "0.4")
    report = v.wait_for(r"\(no primitive\)", after=mark)
    # A0 took B1's neutral, B1 took A0's extension: leg B moved although only A was asked.
    assert "A: 0.50 0.00 1.00 0.00 (no primitive) | B: 0.50 1.00 0.50 0.50 (no primitive)" in (
        report
    )
    mark = len(v.events)
    shown = run("-c", cfg, "servo", "primitive", "D", "extend", "--hold", "0.4")
    assert "sent  D: 1.00 0.00 1.00 0.00 (extend) on channels 12 13 14 15" in shown.stdout
    assert "D: 1.00 0.00 1.00 0.50 (no primitive)" in v.wait_for(r"D: 1\.00", after=mark)


@pytest.mark.slow
def test_a_loose_cable_stops_the_search_with_its_log_kept_and_it_resumes(start_robot, tmp_path):
    v = start_robot()
    cfg = str(v.config)
    log = tmp_path / "search.jsonl"
    pulled: dict[str, int] = {}

    def pull_the_cable() -> None:
        while evaluations(log) < 3:
            threading.Event().wait(0.02)
        pulled["at"] = evaluations(log)
        v.robot.unplug(1.0)

    puller = threading.Thread(target=pull_the_cable, daemon=True)
    puller.start()
    stopped = run("-c", cfg, *SEARCH, "--log", str(log))
    puller.join(timeout=10)
    assert stopped.exit_code == 1, stopped.output
    error = stopped.stderr.splitlines()[0]
    assert re.match(
        rf"error: serial port {v.robot.link}: (read|write) failed .*is the device still plugged in",
        error,
    ), stopped.stderr
    assert f"robot sent to neutral; log kept: {log}; resume with: " in stopped.stderr
    kept = read_log(log).evaluations
    assert len(kept) in (pulled["at"], pulled["at"] + 1)  # the one under way is not logged
    assert [e.n for e in kept] == list(range(len(kept)))
    v.wait_for("USB cable unplugged")
    v.wait_for("plugged in again", timeout=10)
    v.wait_for(r"A: off off off off \(off\)")  # the board lost power: servos limp

    with CtrlC(log, len(kept) + 2):
        resumed = run("-c", cfg, "search", "--resume", str(log))
    assert resumed.exit_code == 130, resumed.output
    assert f"resuming {log}: {len(kept)} of 196 evaluations done" in resumed.stdout
    again = read_log(log).evaluations
    assert [e.n for e in again] == list(range(len(again))) and len(again) >= len(kept) + 2
    assert again[: len(kept)] == kept


@pytest.mark.slow
def test_a_covered_tag_pauses_the_search_until_the_user_says_go_on(start_robot, tmp_path):
    v = start_robot(user={"tags": {"lost_tag_timeout": 0.6}})
    cfg = str(v.config)
    log = tmp_path / "search.jsonl"

    def cover() -> None:
        while evaluations(log) < 2:
            threading.Event().wait(0.02)
        v.robot.cover("robot", 1.5)

    threading.Thread(target=cover, daemon=True).start()
    with CtrlC(log, 5):
        searched = run("-c", cfg, *SEARCH, "--log", str(log), input="\n" * 20)
    assert searched.exit_code == 130, searched.output
    assert "search paused: robot tag" in searched.stderr, searched.stderr
    assert "Move the robot back to the cage centre (tags visible), then press Enter" in (
        searched.stderr
    )
    logged = read_log(log)
    pauses = [r for r in logged.records if type(r).__name__ == "WorkspaceRecord"]
    assert pauses and all(p.action == "user" and "tag" in p.reason for p in pauses)
    assert [e.n for e in logged.evaluations] == list(range(len(logged.evaluations)))
    assert len(logged.evaluations) >= 5


@pytest.mark.slow
def test_dropped_and_late_frames_are_ridden_out_and_a_stalled_camera_is_named(
    start_robot, tmp_path
):
    # A flaky stream: one frame in five lost, all 150 ms late; the lab allows older frames.
    v = start_robot(
        faults=Faults(drop_frames=0.2, frame_delay=0.15, seed=1),
        user={"camera": {"max_frame_age": 0.5}},
    )
    gait = tmp_path / "forward.yaml"
    shutil.copy(SHIPPED / "forward.yaml", gait)
    doctor = run("-c", str(v.config), "doctor")
    assert doctor.exit_code == 0, doctor.output
    measured = run("-c", str(v.config), "measure", str(gait), "-n", "3", "-r", "2", "--no-store")
    assert measured.exit_code == 0, measured.output
    assert 0.005 < _x_speed(measured) < 0.04, measured.stdout  # the simulator's ~0.022 BL/cycle
    assert v.robot.stats.frames_dropped > 0 and v.robot.stats.latency_max >= 0.15

    stalled = start_robot(
        faults=Faults(drop_frames=0.97, seed=2), user={"camera": {"max_frame_age": 0.2}}
    )
    doctor = run("-c", str(stalled.config), "doctor")
    assert doctor.exit_code == 1
    assert re.search(
        r"^FAIL camera: camera http://127\.0\.0\.1:\d+/stream\.mjpg: (no new frame within|stale "
        r"frame refused)",
        doctor.stdout,
        re.M,
    ), doctor.stdout


@pytest.mark.slow
def test_a_loose_cable_stops_the_trace_with_its_pose_log_kept(start_robot, tmp_path, repo_gaits):
    v = start_robot()
    log, plot = tmp_path / "trace.csv", tmp_path / "trace.png"

    def pull_the_cable() -> None:
        while v.robot.stats.output_changes < 20:  # tracing under way: gait steps sent
            threading.Event().wait(0.02)
        v.robot.unplug(1.0)

    threading.Thread(target=pull_the_cable, daemon=True).start()
    traced = run(
        "-c", str(v.config), "trace", "letter", "I", "--size", "0.05", "--place", "robot",
        "--gaits", str(repo_gaits), "--log", str(log), "--plot", str(plot),
    )  # fmt: skip
    assert traced.exit_code == 1, traced.output
    error = next(ln for ln in traced.stderr.splitlines() if ln.startswith("error: "))
    assert error.startswith("error: trace stopped: serial port "), error
    assert error.endswith(
        f"robot not sent to neutral (the firmware's watchdog parks the servos); pose log saved "
        f"to {log}"
    ), error
    rows = log.read_text().splitlines()
    assert rows[0].startswith("t,") and len(rows) >= 2, rows  # the poses read before it came loose
