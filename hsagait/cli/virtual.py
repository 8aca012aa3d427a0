"""`hsagait virtual`: a virtual HSABot in the foreground — a serial port and a camera URL that
every lab command uses unchanged; faults to inject; Ctrl-C stops it."""

from __future__ import annotations

import math
import queue
import sys
import threading
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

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
    from hsagait.virtual import VirtualRobot, load_wiring, parse_faults

    faults = parse_faults(
        reverse=reverse, swap=swap, dead=dead, unplug_after=unplug_after, unplug_for=unplug_for,
        drop_frames=drop_frames, frame_delay=frame_delay, cover_tag=cover_tag,
        oscillator_hz=oscillator, seed=seed or 0,
    )  # fmt: skip
    if duration is not None and not 0 < duration <= 7 * 86400:
        raise RigError(f"--duration: value {duration:g} is outside (0, 604800] s")
    config = common.resolve_config(ctx, seed=seed)
    the_wiring = load_wiring(wiring)
    user = find_user_config(common.state(ctx).config_path)
    base = read_config_file(user) if user is not None else {}
    events = _EventLines(quiet)
    robot = VirtualRobot(
        config,
        wiring=the_wiring,
        faults=faults,
        link=link,
        log_dir=log_dir,
        camera_port=camera_port,
        on_event=events.show,
        board=board,
    )
    interrupted = False
    with robot:
        _print_robot(robot, config.sim.seed, wiring, faults)
        _print_config(robot, base, write_config)
        _say(f"Ctrl-C stops. {COMMANDS}")
        events.release()
        try:
            _serve(robot, duration)
        except KeyboardInterrupt:
            interrupted = True
            _say("stopping")
        status = robot.status_text()
    _say(f"stopped: {status}")
    _say(f"servo logs kept: {', '.join(str(p) for p in robot.logs)}")
    if robot.error is not None:
        raise robot.error
    if interrupted:  # exit 130 / 143 as every command (hsagait.cli.app)
        raise common.Interrupted("virtual robot stopped, its serial port and camera closed")


def _say(line: str) -> None:
    common.console.print(line, markup=False, soft_wrap=True)


class _EventLines:
    """Prints the robot's events as they come (servo reports unless ``quiet``), those of the
    start-up held back until :meth:`release` (after the header)."""

    def __init__(self, quiet: bool) -> None:
        self.quiet = quiet
        self.held: list[Event] | None = []

    def show(self, event: Event) -> None:
        if self.quiet and event.kind == "servos":
            return
        if self.held is not None:
            self.held.append(event)
            return
        _say(f"[{event.t:7.2f} s] {event.text}")

    def release(self) -> None:
        early, self.held = self.held, None
        for event in early or []:
            self.show(event)


def _print_robot(robot: VirtualRobot, seed: int, wiring: Path | None, faults: Faults) -> None:
    """The header: where the port, the camera and the logs are, the wiring and the faults."""
    from hsagait.virtual import describe_wiring

    cam = robot.camera_model()
    say = common.console.print
    say(f"virtual HSABot running: simulated robot seed {seed}, paced to wall time", markup=False)
    _say(f"  serial port  {robot.link}  (-> {robot.port})")
    _say(
        f"  camera       {robot.camera_url}  ({cam['width']}x{cam['height']} at {cam['fps']:g} fps)"
    )
    _say(f"  servo logs   {robot.log_dir}")
    _say(f"  wiring       {'the packaged HSABot' if wiring is None else wiring}")
    for line in describe_wiring(robot.wiring):
        say(f"    {line}", markup=False)
    for line in faults.lines():
        say(f"  fault        {line}", markup=False)


def _print_config(robot: VirtualRobot, base: dict[str, Any], write_config: Path | None) -> None:
    """Write the client config (``--write-config``) and say so, or say what it would hold."""
    from hsagait.virtual.robot import write_client_config

    data = robot.client_config(base)
    if write_config is None:
        _say(
            f"  config       robot: hsabot, serial.port: {robot.link}, camera.device: "
            f"{robot.camera_url} and the camera's intrinsics (--write-config FILE writes them)"
        )
        return
    kept = write_client_config(write_config, data)
    _say(
        f"  config       wrote {write_config}{common.kept_note(kept)}: "
        f"hsagait -c {write_config} doctor"
    )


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
