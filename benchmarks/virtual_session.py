"""A lab session on the virtual HSABot, end to end: a full search and a trace of the N through
the real serial driver, frame-grab thread and tracker, against the firmware core's host build,
MuJoCo paced to wall time and the rendered camera served as MJPEG.

The virtual robot runs in this process (so that it can carry the robot back when the search
asks, as a person would); every command runs as its own ``hsagait`` process against the
config the robot writes, as in a lab. Reported:

- ``search --reward forward`` (196 evaluations, 3 cycles each): evaluations, wall time over
  pure motion time (the search's own figure; the simulator's real-time search gives 1.037),
  workspace pauses, the gait found and its re-measured velocity, against the same seed's
  search on the simulator (``--robot sim --seed 0``, the tracked camera, as fast as it runs);
- ``trace letter N``: RMS and maximum cross-track error, final error, duration, corrections
  (docs/benchmarks.md, Trace: 17.8 / 43.1 mm on the simulator, fresh robot, closed loop);
- with ``--faults``: each injected fault and what the commands printed.

    python benchmarks/virtual_session.py [--skip-search] [--skip-trace] [--faults]

About 3.5 minutes for the search, 5 for the trace, 1.5 for the faults (wall time: the robot
runs in real time).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import yaml

from hsagait.config import load_config
from hsagait.library import shipped_folder
from hsagait.virtual import Event, Faults, VirtualRobot
from hsagait.virtual.board import cached_binary
from hsagait.virtual.robot import write_client_config

REPO = Path(__file__).resolve().parents[1]


def hsagait(
    *args: str,
    cwd: Path,
    robot: VirtualRobot | None = None,
    timeout: float = 900,
    stop_when: Callable[[], bool] | None = None,
) -> dict:
    """Run one command; carry the robot back whenever it asks (the hardware workspace pause);
    press Ctrl-C once ``stop_when()`` holds."""
    env = dict(os.environ, PYTHONPATH=str(REPO), HSAGAIT_WIDTH="200")
    started = time.monotonic()
    proc = subprocess.Popen(
        [sys.executable, "-m", "hsagait", *args],
        cwd=cwd,
        env=env,
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    err: list[bytes] = []
    pauses = {"n": 0}

    def watch_stderr() -> None:
        assert proc.stderr is not None and proc.stdin is not None
        seen = b""
        while True:
            chunk = os.read(proc.stderr.fileno(), 4096)
            if not chunk:
                return
            err.append(chunk)
            seen = (seen + chunk)[-400:]
            if b"then press Enter" in seen:
                seen = b""
                pauses["n"] += 1
                if robot is not None:
                    robot.recenter()
                with contextlib.suppress(BrokenPipeError):
                    proc.stdin.write(b"\n")
                    proc.stdin.flush()

    def interrupt() -> None:
        while proc.poll() is None:
            if stop_when is not None and stop_when():
                proc.send_signal(signal.SIGINT)
                return
            time.sleep(0.1)

    watcher = threading.Thread(target=watch_stderr, daemon=True)
    watcher.start()
    if stop_when is not None:
        threading.Thread(target=interrupt, daemon=True).start()
    assert proc.stdout is not None
    out = proc.stdout.read()
    try:
        proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
    watcher.join(timeout=5)
    return {
        "code": proc.returncode,
        "out": out.decode(errors="replace"),
        "err": b"".join(err).decode(errors="replace"),
        "wall": time.monotonic() - started,
        "prompts": pauses["n"],
    }


def _search_figures(result: dict, gait_path: Path) -> dict[str, Any]:
    m = re.search(
        r"evaluations: (\d+) run now.*wall time ([\d.]+) s against pure motion ([\d.]+) s "
        r"\(ratio ([\d.]+)[^)]*\); workspace pauses: (\d+)",
        result["out"],
    )
    gait = yaml.safe_load(gait_path.read_text()) if gait_path.exists() else {}
    legs = gait.get("legs") or {}
    velocity = (gait.get("velocity") or {}).get("mean")
    return {
        "code": result["code"],
        "evaluations": int(m.group(1)) if m else None,
        "wall": float(m.group(2)) if m else None,
        "motion": float(m.group(3)) if m else None,
        "ratio": float(m.group(4)) if m else None,
        "pauses": int(m.group(5)) if m else None,
        "pairs": "  ".join(f"{leg}: {a}>{b}" for leg, (a, b) in legs.items()),
        "velocity_mm_s": None
        if velocity is None
        else (1000 * velocity[0] / 0.3, 1000 * velocity[1] / 0.3, 57.29578 * velocity[2] / 0.3),
        "command_wall": result["wall"],
    }


def _trace_figures(result: dict) -> dict[str, Any]:
    out = result["out"]

    def number(pattern: str) -> float | None:
        m = re.search(pattern, out)
        return float(m.group(1)) if m else None

    return {
        "code": result["code"],
        "rms": number(r"cross-track error: RMS ([\d.]+) mm"),
        "max": number(r"cross-track error: RMS [\d.]+ mm, max ([\d.]+) mm"),
        "final": number(r"final position error: ([\d.]+) mm"),
        "duration": number(r"duration: ([\d.]+) s"),
        "corrections": number(r"corrective gaits: (\d+)"),
        "wall": result["wall"],
        "tail": out.strip().splitlines()[-8:] + result["err"].strip().splitlines()[-3:],
    }


def start_robot(
    work: Path, name: str, faults: Faults | None = None, user: dict | None = None
) -> tuple[VirtualRobot, Path, list[Event]]:
    """A virtual robot in this process, and the config that reaches it."""
    events: list[Event] = []
    robot = VirtualRobot(
        load_config(search_cwd=False),
        faults=faults,
        link=work / name / "tty",
        camera_port=0,
        on_event=events.append,
    )
    robot.start()
    cfg = work / f"{name}.yaml"
    write_client_config(cfg, robot.client_config(user))
    return robot, cfg, events


def session(work: Path, skip_search: bool, skip_trace: bool) -> None:
    robot, cfg, _ = start_robot(work, "virtual")
    try:
        doctor = hsagait("-c", str(cfg), "doctor", cwd=work)
        print(f"doctor (exit {doctor['code']}, {doctor['wall']:.1f} s):")
        print("  " + "\n  ".join(doctor["out"].strip().splitlines()))
        if not skip_search:
            log, gait = work / "search-virtual.jsonl", work / "forward-virtual.yaml"
            found = hsagait(
                "-c", str(cfg), "search", "--reward", "forward", "--log", str(log),
                "--out", str(gait), cwd=work, robot=robot,
            )  # fmt: skip
            v = _search_figures(found, gait)
            print(f"virtual search stats: {robot.status_text()}")
            sim_log, sim_gait = work / "search-sim.jsonl", work / "forward-sim.yaml"
            sim = _search_figures(
                hsagait(
                    "search", "--reward", "forward", "--robot", "sim", "--seed", "0",
                    "--log", str(sim_log), "--out", str(sim_gait), cwd=work,
                ),
                sim_gait,
            )  # fmt: skip
            print()
            print(
                "| search --reward forward | exit | evaluations | motion s | wall s | "
                "wall / motion | pauses | gait (step 1>step 2) | re-measured x, y mm/s, θ °/s |"
            )
            print("|---|---|---|---|---|---|---|---|---|")
            for label, f in (("virtual HSABot (seed 0)", v), ("simulator, seed 0 (fast)", sim)):
                vel = f["velocity_mm_s"]
                vel_text = "-" if vel is None else f"{vel[0]:+.2f}, {vel[1]:+.2f}, {vel[2]:+.2f}"
                print(
                    f"| {label} | {f['code']} | {f['evaluations']} | {f['motion']} | "
                    f"{f['wall']} | **{f['ratio']}** | {f['pauses']} | {f['pairs']} | {vel_text} |"
                )
            print(f"(whole search command on the virtual robot: {v['command_wall']:.1f} s)")
            if found["code"] != 0:
                print(found["err"][-2000:])
        if not skip_trace:
            robot.recenter()  # a fresh start in the cage centre, as for the simulator's figure
            # A copy of the shipped library: the trace folds its cycles into the gait files'
            # online estimates (a shipped gait is never written: a command would copy it).
            library = work / "library"
            shutil.copytree(shipped_folder(), library, ignore=shutil.ignore_patterns(".*"))
            t = _trace_figures(
                hsagait(
                    "-c", str(cfg), "trace", "letter", "N", "--gaits", str(library),
                    "--log", str(work / "trace-n.csv"), "--plot", str(work / "trace-n.png"),
                    cwd=work, robot=robot,
                )
            )  # fmt: skip
            print()
            print(
                "| trace letter N | exit | RMS xtrack mm | max xtrack mm | final err mm | "
                "duration s | corrections | wall s |"
            )
            print("|---|---|---|---|---|---|---|---|")
            print(
                f"| virtual HSABot, closed loop | {t['code']} | {t['rms']} | {t['max']} | "
                f"{t['final']} | {t['duration']} | {t['corrections']:.0f} | {t['wall']:.0f} |"
                if t["corrections"] is not None
                else f"| virtual HSABot | {t['code']} | - | - | - | - | - | {t['wall']:.0f} |"
            )
            print("  " + "\n  ".join(t["tail"]))
    finally:
        robot.stop()


def faults(work: Path) -> None:
    """Each fault once, and what the commands printed (first lines)."""

    def show(title: str, lines: list[str]) -> None:
        print(f"\n### {title}")
        for line in lines:
            print(f"    {line}")

    def servo_lines(result: dict, events: list[Event], mark: int) -> list[str]:
        sent = [ln for ln in result["out"].splitlines() if ln.startswith("sent ")]
        reports = [e.text for e in events[mark:] if e.kind == "servos"]
        return [f"servo primitive: {s}" for s in sent] + [f"virtual robot:   {r}" for r in reports]

    for title, fault, leg in (
        ("reversed servo A1 (--reverse A1)", Faults(reverse=(1,)), "A"),
        ("swapped channels 0 and 5 (--swap 0,5)", Faults(swap=((0, 5),)), "A"),
        ("dead servo D3 (--dead D3)", Faults(dead=(15,)), "D"),
    ):
        robot, cfg, events = start_robot(work, "fault", fault)
        try:
            doctor = hsagait("-c", str(cfg), "doctor", "--no-camera", cwd=work)
            mark = len(events)
            shown = hsagait(
                "-c", str(cfg), "servo", "primitive", leg, "extend", "--hold", "0.5", cwd=work
            )
            time.sleep(0.5)
            lines = [f"doctor: {doctor['out'].strip().splitlines()[-1]}"]
            show(title, lines + servo_lines(shown, events, mark))
            if fault.reverse:
                jog = subprocess.run(
                    [sys.executable, "-m", "hsagait", "-c", str(cfg), "servo", "jog", "1"],
                    input="rs", text=True, capture_output=True, cwd=work,
                    env=dict(os.environ, PYTHONPATH=str(REPO), HSAGAIT_WIDTH="200"),
                )  # fmt: skip
                mark = len(events)
                again = hsagait(
                    "-c", str(cfg), "servo", "primitive", leg, "extend", "--hold", "0.5", cwd=work
                )
                time.sleep(0.5)
                saved = [ln for ln in jog.stdout.splitlines() if ln.startswith("saved")]
                show(
                    "... after `servo jog 1` (keys r, s)", saved + servo_lines(again, events, mark)
                )
        finally:
            robot.stop()

    # The loose cable during a search (3-cycle evaluations), then the resumed search.
    robot, cfg, events = start_robot(work, "cable", Faults(unplug_after=8.0, unplug_for=2.0))
    try:
        log = work / "search-cable.jsonl"
        cut = hsagait(
            "-c", str(cfg), "search", "--reward", "forward", "--log", str(log),
            "--out", str(work / "cable.yaml"), cwd=work, robot=robot,
        )  # fmt: skip
        logged = count_evaluations(log)
        cable = [e.text for e in events if e.kind == "cable"]
        show(
            "loose USB cable 8 s into a search (--unplug-after 8 --unplug-for 2)",
            [f"exit {cut['code']}", *cut["err"].strip().splitlines()[-3:], *cable,
             f"evaluations in the log: {logged}"],
        )  # fmt: skip
        time.sleep(2.5)
        resumed = _interrupted_resume(cfg, log, work, robot, logged + 2)
        after = count_evaluations(log)
        show(
            "... search --resume after the cable is back (Ctrl-C after 2 more)",
            [ln for ln in resumed.splitlines() if ln.startswith(("resuming", "interrupted"))]
            + [f"evaluations in the log: {after}"],
        )
    finally:
        robot.stop()

    # The covered tag during a search (lost_tag_timeout 1 s), the pause and the prompt.
    user = {"tags": {"lost_tag_timeout": 1.0}}
    robot, cfg, events = start_robot(work, "cover", user=user)
    try:
        log = work / "search-cover.jsonl"
        threading.Timer(5.0, lambda: robot.cover("robot", 3.0)).start()
        out = _interrupted_search(cfg, log, work, robot, 8)
        logged = [yaml.safe_load(ln) for ln in log.read_text().splitlines()]
        pauses = [r["reason"] for r in logged if r.get("type") == "workspace"]
        n = sum(r.get("type") == "evaluation" for r in logged)
        show(
            "robot tag covered for 3 s during a search (tags.lost_tag_timeout 1 s)",
            [
                *[ln for ln in out.splitlines() if "paused" in ln][:3],
                f"workspace records: {pauses}",
                f"evaluations in the log: {n}, numbered 0..{n - 1}",
            ],
        )
    finally:
        robot.stop()

    flaky = {"camera": {"max_frame_age": 0.5}}
    for title, fault, user in (
        (
            "20 % of frames dropped, all 150 ms late (camera.max_frame_age 0.5 s)",
            Faults(drop_frames=0.2, frame_delay=0.15),
            flaky,
        ),
        ("camera stalls (97 % of frames dropped)", Faults(drop_frames=0.97), None),
        ("origin tag covered (--cover-tag origin)", Faults(cover_tag="origin"), None),
    ):
        robot, cfg, events = start_robot(work, "camera", fault, user)
        try:
            doctor = hsagait("-c", str(cfg), "doctor", cwd=work)
            lines = [ln for ln in doctor["out"].splitlines() if "camera" in ln or "tag" in ln]
            if fault.drop_frames < 0.9 and fault.cover_tag is None:
                gait = work / "forward.yaml"
                gait.write_text((shipped_folder() / "forward.yaml").read_text())
                m = hsagait("-c", str(cfg), "measure", str(gait), "-n", "5", "-r", "3", cwd=work)
                lines += [ln for ln in m["out"].splitlines() if "forward" in ln][:2]
                lines += [ln for ln in m["err"].splitlines() if ln.startswith("error")]
                lines.append(f"frames dropped {robot.stats.frames_dropped}, sent "
                             f"{robot.stats.frames_sent}, latency max "
                             f"{1000 * robot.stats.latency_max:.0f} ms")  # fmt: skip
            show(title, lines)
        finally:
            robot.stop()


def count_evaluations(log: Path) -> int:
    """Evaluation records in a search log (0 before it exists)."""
    if not log.exists():
        return 0
    return sum(ln.startswith('{"type":"evaluation"') for ln in log.read_text().splitlines())


def _interrupted_search(cfg: Path, log: Path, work: Path, robot: VirtualRobot, n: int) -> str:
    result = hsagait(
        "-c", str(cfg), "search", "--reward", "forward", "--cycles", "1", "--log", str(log),
        "--out", str(work / "cover.yaml"), cwd=work, robot=robot, timeout=180,
        stop_when=lambda: count_evaluations(log) >= n,
    )  # fmt: skip
    return result["out"] + result["err"]


def _interrupted_resume(cfg: Path, log: Path, work: Path, robot: VirtualRobot, n: int) -> str:
    result = hsagait(
        "-c", str(cfg), "search", "--resume", str(log), cwd=work, robot=robot, timeout=180,
        stop_when=lambda: count_evaluations(log) >= n,
    )  # fmt: skip
    return result["out"] + result["err"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--skip-search", action="store_true")
    parser.add_argument("--skip-trace", action="store_true")
    parser.add_argument("--faults", action="store_true", help="also inject each fault once")
    parser.add_argument("--only-faults", action="store_true")
    args = parser.parse_args()
    t = time.monotonic()
    binary = cached_binary()
    print(f"virtual servo board: {binary} ({time.monotonic() - t:.1f} s to build or find)")
    print(f"machine: {os.uname().machine}, load average {os.getloadavg()[0]:.1f} at the start")
    with tempfile.TemporaryDirectory(prefix="hsagait-virtual-bench-") as tmp:
        work = Path(tmp)
        if not args.only_faults:
            session(work, args.skip_search, args.skip_trace)
        if args.faults or args.only_faults:
            faults(work)
    print(
        f"\n(total {time.monotonic() - t:.0f} s; load average {os.getloadavg()[0]:.1f} at the end)"
    )


if __name__ == "__main__":
    main()
