"""`hsagait virtual`: a virtual HSABot in the foreground — a serial port and a camera URL that
every lab command uses unchanged; faults to inject; Ctrl-C stops it."""

from __future__ import annotations

import math
import queue
import sys
import threading
import time
from pathlib import Path
from typing import TYPE_CHECKING

import typer

from hsagait.cli import common
from hsagait.config import find_user_config, read_config_file
from hsagait.errors import RigError

if TYPE_CHECKING:  # imported when the command runs: the other commands start no slower
    from hsagait.virtual import Event, Faults, VirtualRobot

COMMANDS = (
    "commands (type, then Enter): recenter | unplug [S] | cover robot|origin [S] | uncover | "
    "board on|off | status | help | quit"
)


def virtual(
    ctx: typer.Context,
    write_config: Path | None = typer.Option(
        None,
        "--write-config",
        "-w",
        help="Write a config for this robot (robot, serial.port, camera URL and intrinsics, "
        "calibration) to FILE; a file there is kept in .history/.",
    ),
    wiring: Path | None = typer.Option(
        None,
        "--wiring",
        help="Wiring file: channel, pulses and mounting per actuator "
        "(default: the packaged HSABot).",
    ),
    link: Path | None = typer.Option(
        None, "--link", help="Stable path of the serial port (default: a runtime folder)."
    ),
    log_dir: Path | None = typer.Option(
        None, "--log-dir", help="Folder for the servo board's logs (default: beside the link)."
    ),
    camera_port: int | None = typer.Option(
        None, "--camera-port", help="TCP port of the camera stream (default: 8765; 0: any free)."
    ),
    reverse: list[str] = typer.Option(
        [], "--reverse", help="Fault: servo mounted reversed (index 0-15 or A0-D3); repeatable."
    ),
    swap: list[str] = typer.Option(
        [], "--swap", help="Fault: two channels' servos swapped, as C1,C2; repeatable."
    ),
    dead: list[str] = typer.Option(
        [], "--dead", help="Fault: a servo that never moves (index or A0-D3); repeatable."
    ),
    unplug_after: float | None = typer.Option(
        None, "--unplug-after", help="Fault: the USB cable comes loose S s after the first move."
    ),
    unplug_for: float = typer.Option(2.0, "--unplug-for", help="Seconds the cable stays out."),
    drop_frames: float = typer.Option(
        0.0, "--drop-frames", help="Fault: fraction of camera frames never sent (0-1)."
    ),
    frame_delay: float = typer.Option(
        0.0, "--frame-delay", help="Fault: seconds each camera frame arrives late."
    ),
    cover_tag: str | None = typer.Option(
        None, "--cover-tag", help="Fault: the 'robot' or 'origin' tag covered from the start."
    ),
    oscillator: int | None = typer.Option(
        None, "--oscillator", help="The PCA9685's real oscillator in Hz (default 25 MHz)."
    ),
    board: bool = typer.Option(
        False, "--board", help="Hold a ChArUco board under the camera (calibrate camera)."
    ),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No servo reports."),
    duration: float | None = typer.Option(
        None, "--duration", help="Stop by itself after this many seconds."
    ),
    seed: int | None = common.SEED_OPTION,
) -> None:
    """Run a virtual HSABot: the firmware's core on a serial port, the simulated robot behind
    it, its overhead camera as a stream; Ctrl-C stops it.

    Point a config at it (--write-config) and run doctor, servo, calibrate, play, search,
    refine, measure and trace as on the real robot.
    """
    from hsagait.virtual import (
        Faults,
        VirtualRobot,
        describe_wiring,
        load_wiring,
        parse_channel_pair,
        parse_servo,
    )
    from hsagait.virtual.robot import write_client_config

    faults = Faults(
        reverse=tuple(parse_servo(s, "reverse") for s in reverse),
        swap=tuple(parse_channel_pair(s, "swap") for s in swap),
        dead=tuple(parse_servo(s, "dead") for s in dead),
        unplug_after=unplug_after,
        unplug_for=unplug_for,
        drop_frames=drop_frames,
        frame_delay=frame_delay,
        cover_tag=cover_tag,
        oscillator_hz=oscillator,
        seed=seed or 0,
    )
    faults.check()
    if duration is not None and not 0 < duration <= 7 * 86400:
        raise RigError(f"--duration: value {duration:g} is outside (0, 604800] s")
    config = common.resolve_config(ctx, seed=seed)
    the_wiring = load_wiring(wiring)
    user = find_user_config(common.state(ctx).config_path)
    base = read_config_file(user) if user is not None else {}

    held: list[Event] | None = []  # events of the start-up, shown after the header

    def show(event: Event) -> None:
        if quiet and event.kind == "servos":
            return
        if held is not None:
            held.append(event)
            return
        common.console.print(f"[{event.t:7.2f} s] {event.text}", markup=False, soft_wrap=True)

    robot = VirtualRobot(
        config,
        wiring=the_wiring,
        faults=faults,
        link=link,
        log_dir=log_dir,
        camera_port=camera_port,
        on_event=show,
        board=board,
    )
    with robot:
        cam = robot.camera_model()
        say = common.console.print
        say(
            f"virtual HSABot running: simulated robot seed {config.sim.seed}, paced to wall time",
            markup=False,
        )
        say(f"  serial port  {robot.link}  (-> {robot.port})", markup=False, soft_wrap=True)
        say(
            f"  camera       {robot.camera_url}  ({cam['width']}x{cam['height']} at "
            f"{cam['fps']:g} fps)",
            markup=False,
            soft_wrap=True,
        )
        say(f"  servo logs   {robot.log_dir}", markup=False, soft_wrap=True)
        source = "the packaged HSABot" if wiring is None else str(wiring)
        say(f"  wiring       {source}", markup=False, soft_wrap=True)
        for line in describe_wiring(robot.wiring):
            say(f"    {line}", markup=False)
        for line in _fault_lines(faults):
            say(f"  fault        {line}", markup=False)
        data = robot.client_config(base)
        if write_config is not None:
            kept = write_client_config(write_config, data)
            previous = common.kept_note(kept)
            say(
                f"  config       wrote {write_config}{previous}: hsagait -c {write_config} doctor",
                markup=False,
                soft_wrap=True,
            )
        else:
            say(
                f"  config       robot: hsabot, serial.port: {robot.link}, camera.device: "
                f"{robot.camera_url} and the camera's intrinsics (--write-config FILE writes "
                f"them)",
                markup=False,
                soft_wrap=True,
            )
        say(f"Ctrl-C stops. {COMMANDS}", markup=False, soft_wrap=True)
        early, held = held, None
        for event in early or []:
            show(event)
        try:
            _serve(robot, duration)
        except KeyboardInterrupt:
            say("stopping", markup=False)
        status = robot.status_text()
    say(f"stopped: {status}", markup=False, soft_wrap=True)
    logs = ", ".join(str(p) for p in robot.logs)
    say(f"servo logs kept: {logs}", markup=False, soft_wrap=True)
    if robot.error is not None:
        raise robot.error


def _fault_lines(faults: Faults) -> list[str]:
    out = []
    if faults.unplug_after is not None:
        out.append(
            f"USB cable comes loose {faults.unplug_after:g} s after the first move, for "
            f"{faults.unplug_for:g} s"
        )
    if faults.drop_frames:
        out.append(f"{100 * faults.drop_frames:g} % of camera frames dropped")
    if faults.frame_delay:
        out.append(f"camera frames {1000 * faults.frame_delay:g} ms late")
    if faults.cover_tag:
        out.append(f"{faults.cover_tag} tag covered")
    if faults.oscillator_hz:
        out.append(f"PCA9685 oscillator runs at {faults.oscillator_hz} Hz")
    return out


def _serve(robot: VirtualRobot, duration: float | None) -> None:
    """Wait for Ctrl-C, the duration, a failure or 'quit', running typed commands."""
    commands: queue.Queue[str] = queue.Queue()
    if sys.stdin is not None and not sys.stdin.closed:
        threading.Thread(target=_read_commands, args=(commands,), daemon=True).start()
    end = math.inf if duration is None else time.monotonic() + duration
    while time.monotonic() < end:
        if robot.error is not None:
            return
        try:
            line = commands.get(timeout=min(0.2, max(0.0, end - time.monotonic())))
        except queue.Empty:
            continue
        if not _command(robot, line):
            return


def _read_commands(commands: queue.Queue[str]) -> None:
    try:
        for line in sys.stdin:
            commands.put(line)
    except (OSError, ValueError):
        return


def _command(robot: VirtualRobot, line: str) -> bool:
    """Run one typed command; False to stop."""
    words = line.split()
    if not words:
        return True
    say = common.console.print
    name, args = words[0].lower(), words[1:]
    try:
        seconds = float(args[-1]) if args and _is_number(args[-1]) else None
        if name in ("quit", "exit", "q"):
            return False
        if name in ("recenter", "r"):
            robot.recenter()
        elif name == "unplug":
            threading.Thread(target=robot.unplug, args=(seconds or 2.0,), daemon=True).start()
        elif name == "cover":
            role = args[0] if args and not _is_number(args[0]) else "robot"
            robot.cover(role, seconds if seconds is not None else math.inf)
        elif name == "uncover":
            robot.uncover()
        elif name == "board":
            robot.set_board(not args or args[0].lower() != "off")
        elif name == "status":
            say(robot.status_text(), markup=False, soft_wrap=True)
            for leg in robot.servo_report():
                say(f"  {leg.text()}", markup=False)
        else:
            say(COMMANDS, markup=False, soft_wrap=True)
    except RigError as exc:
        say(f"error: {common.message(exc)}", markup=False, soft_wrap=True)
    return True


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def register(app: typer.Typer) -> None:
    app.command()(virtual)
