"""`hsagait servo ...`: move, park, jog and inspect the servos over the servo link.

Every command opens the link with the handshake and closes it with the servos parked
(neutral, or relaxed if ``serial.watchdog_action`` is relax) on every exit path.
"""

from __future__ import annotations

import contextlib
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import typer
from rich.table import Table

from hsagait.cli import common, parsing
from hsagait.config import (
    USER_CONFIG_NAME,
    RobotConfig,
    ServoCalibration,
    config_section,
    read_config_file,
    write_config_file,
)
from hsagait.errors import HardwareError
from hsagait.fileio import check_output_path
from hsagait.interfaces import NEUTRAL

servo_app = parsing.Typer(
    help="Move, park, jog and inspect the servos (Teensy + PCA9685 over USB serial).",
    no_args_is_help=True,
)

PORT_OPTION = typer.Option(
    None, "--port", "-p", help="Serial port, 'auto' or pyserial URL (default: serial.port)."
)
HOLD_OPTION = typer.Option(
    2.0, "--hold", help="Seconds to hold the position before parking (Ctrl-C ends early)."
)
KEEPALIVE_S = 0.25


@contextlib.contextmanager
def open_bus(ctx: typer.Context, port: str | None) -> Iterator[Any]:
    """The configured servo bus (``--port`` overrides ``serial.port``), closed safely."""
    from hsagait.hardware.robot import SerialRobot

    config = common.resolve_config(ctx)
    bus = SerialRobot.open(config, port=port)
    try:
        yield bus
    finally:
        was_parked = bus.parked
        bus.close()
        if not was_parked:
            common.console.print(f"servos parked ({bus.safe_action})")


def servo_for_channel(config: RobotConfig, channel: int) -> tuple[int, ServoCalibration]:
    """The servo index and calibration that drive PCA9685 ``channel``."""
    for index, servo in enumerate(config.servos):
        if servo.channel == channel:
            return index, servo
    raise HardwareError(f"CHANNEL: value {channel} is outside 0-15")


def servo_label(config: RobotConfig, index: int) -> str:
    leg = config.legs[index // 4]
    return f"servo {index} (leg {leg}, actuator {index % 4})"


def check_hold(seconds: float) -> None:
    """Refuse a bad ``--hold`` before any device is opened."""
    if not 0 <= seconds <= 3600:  # also refuses nan
        raise HardwareError(f"--hold: value {seconds:g} is outside [0, 3600] seconds")


def hold(bus: Any, seconds: float) -> None:
    """Keep the position for ``seconds`` (feeding the watchdog); Ctrl-C ends early."""
    check_hold(seconds)
    end = time.monotonic() + seconds
    try:
        while True:
            left = end - time.monotonic()
            if left <= 0:
                return
            time.sleep(min(left, KEEPALIVE_S))
            bus.status()
    except KeyboardInterrupt:  # the caller parks the servos; exit 130 / 143 (hsagait.cli.app)
        raise common.Interrupted("hold ended early") from None


def _warn_clamped(bus: Any) -> None:
    if bus.clamped:
        from hsagait.hardware.protocol import mask_channels

        chans = ", ".join(map(str, mask_channels(bus.clamped)))
        common.err_console.print(f"warning: the device clamped channel(s) {chans} to safe limits")


@servo_app.command("set")
def set_servo(
    ctx: typer.Context,
    channel: int = typer.Argument(..., help="PCA9685 channel 0-15."),
    state: float = typer.Argument(..., help="Servo state: 0 (left), 0.5 (centre), 1 (right)."),
    hold_s: float = HOLD_OPTION,
    port: str | None = PORT_OPTION,
) -> None:
    """Set one servo to a state, hold it, then park.

    CHANNEL is a PCA9685 output, 0-15; STATE runs 0-1, 0.5 is the calibrated centre.
    """
    if not 0 <= channel <= 15:
        raise HardwareError(f"CHANNEL: value {channel} is outside 0-15")
    if not 0.0 <= state <= 1.0:
        raise HardwareError(f"STATE: value {state:g} is outside [0, 1]")
    check_hold(hold_s)
    with open_bus(ctx, port) as bus:
        index, _ = servo_for_channel(bus.config, channel)
        pulse = bus.set_state(index, state)
        common.console.print(
            f"channel {channel} = {servo_label(bus.config, index)}: state {state:g} -> {pulse} µs"
        )
        _warn_clamped(bus)
        hold(bus, hold_s)


@servo_app.command()
def neutral(ctx: typer.Context, port: str | None = PORT_OPTION) -> None:
    """Every servo to its calibrated centre."""
    with open_bus(ctx, port) as bus:
        bus.neutral()
        common.console.print("all 16 servos at neutral (their calibrated centres)")


@servo_app.command()
def relax(ctx: typer.Context, port: str | None = PORT_OPTION) -> None:
    """Every output off: the servos go limp."""
    with open_bus(ctx, port) as bus:
        bus.relax()
        common.console.print("all 16 outputs off (servos relaxed)")


@servo_app.command()
def primitive(
    ctx: typer.Context,
    leg: str = typer.Argument(..., help="Leg: A, B, C or D."),
    name: str = typer.Argument(..., help="Primitive name from the config (e.g. extend)."),
    hold_s: float = HOLD_OPTION,
    port: str | None = PORT_OPTION,
) -> None:
    """Show one primitive on one leg (the other legs at neutral), hold it, then park."""
    check_hold(hold_s)
    config = common.resolve_config(ctx)
    states4 = config.primitive(leg, name)
    states = list(NEUTRAL)
    indices = list(config.leg_servos(leg))
    for i, s in zip(indices, states4, strict=True):
        states[i] = s
    from hsagait.hardware.calibration import state_to_pulse

    with open_bus(ctx, port) as bus:
        bus.apply(states)
        table = Table(title=f"leg {leg}: {name}")
        for col in ("servo", "channel", "state", "pulse µs"):
            table.add_column(col, justify="right")
        for i in indices:
            servo = config.servos[i]
            pulse = state_to_pulse(states[i], servo, config.travel_limit)
            table.add_row(str(i), str(servo.channel), f"{states[i]:g}", str(pulse))
        common.console.print(table)
        # One line in the order and form of the virtual robot's servo report (docs/hardware.md):
        # what each actuator should do, to compare with what it does.
        shown = " ".join(f"{s:.2f}" for s in states4)
        channels = " ".join(str(config.servos[i].channel) for i in indices)
        common.console.print(
            f"sent  {leg}: {shown} ({name}) on channels {channels}; other legs neutral",
            markup=False,
        )
        _warn_clamped(bus)
        hold(bus, hold_s)


@servo_app.command()
def status(ctx: typer.Context, port: str | None = PORT_OPTION) -> None:
    """Firmware identity, error flags and link counters."""
    with open_bus(ctx, port) as bus:
        st = bus.status()
        ident = bus.identity
        table = Table(title=f"servo device on {bus.link.name}")
        table.add_column("field")
        table.add_column("value", justify="right")
        if ident is not None:
            table.add_row("firmware", f"{ident.name} {ident.firmware}")
            table.add_row("protocol", str(ident.protocol))
        table.add_row("flags", ", ".join(st.flag_names()) or "none")
        table.add_row("outputs on", f"{bin(st.outputs).count('1')} of 16")
        for field in (
            "frames_ok",
            "crc_errors",
            "frame_errors",
            "command_errors",
            "watchdog_trips",
            "clamp_events",
            "i2c_errors",
        ):
            table.add_row(field.replace("_", " "), str(getattr(st, field)))
        table.add_row("watchdog", f"{st.watchdog_ms} ms, then {st.watchdog_action}")
        table.add_row("PCA9685", f"oscillator {st.oscillator_hz} Hz, prescale {st.prescale}")
        table.add_row("uptime", f"{st.uptime_ms / 1000:.1f} s")
        common.console.print(table)


JOG_HELP = (
    "keys: a/d -/+ step, A/D -/+ 5 steps, 1 mark min (state 0), 2 mark centre, "
    "3 mark max (state 1), r reverse direction, s save and quit, q quit without saving"
)


@servo_app.command()
def jog(
    ctx: typer.Context,
    channel: int = typer.Argument(..., help="PCA9685 channel 0-15."),
    step: int = typer.Option(10, "--step", help="Nudge per key press, µs."),
    port: str | None = PORT_OPTION,
) -> None:
    """Nudge one servo by keys and save its min / centre / max pulses into your config.

    CHANNEL is the PCA9685 output, 0-15.
    """
    from hsagait.hardware import protocol as p
    from hsagait.hardware.keepalive import Keepalive

    if not 0 <= channel <= 15:
        raise HardwareError(f"CHANNEL: value {channel} is outside 0-15")
    if not 1 <= step <= 200:
        raise HardwareError(f"--step: value {step} is outside 1-200 µs")
    target = common.state(ctx).config_path or Path.cwd() / USER_CONFIG_NAME
    # Before the servo moves: the marks must be storable.
    common.note_created(
        check_output_path(target, f"config file {target}", HardwareError, history=False)
    )
    with open_bus(ctx, port) as bus:
        index, servo = servo_for_channel(bus.config, channel)
        marks: dict[int, int] = {}
        direction = servo.direction
        pulse = round(servo.pulse_us[1])
        # Calibrating needs the servo's whole travel: open this channel to the hard limits.
        bus.link.set_limits(channel, p.HARD_MIN_US, pulse, p.HARD_MAX_US)
        common.console.print(
            f"jogging channel {channel} = {servo_label(bus.config, index)}; limits opened to "
            f"{p.HARD_MIN_US}-{p.HARD_MAX_US} µs: watch the actuator\n{JOG_HELP}"
        )
        names = {0: "min", 1: "centre", 2: "max"}
        saved = False
        with Keepalive(bus.link, KEEPALIVE_S) as keep:
            bus.set_pulse(channel, pulse)
            common.console.print(f"pulse {pulse} µs")
            while True:
                key = read_key()
                if keep.error is not None:
                    raise keep.error
                moves = {"a": -step, "d": step, "A": -5 * step, "D": 5 * step}
                if key in moves:
                    pulse = max(p.HARD_MIN_US, min(p.HARD_MAX_US, pulse + moves[key]))
                    bus.set_pulse(channel, pulse)
                    common.console.print(f"pulse {pulse} µs")
                elif key in ("1", "2", "3"):
                    marks[int(key) - 1] = pulse
                    common.console.print(f"{names[int(key) - 1]} = {pulse} µs")
                elif key == "r":
                    direction = -direction
                    common.console.print(f"direction {direction:+d}")
                elif key == "s":
                    values = [marks.get(i, round(servo.pulse_us[i])) for i in range(3)]
                    if values[0] < values[1] < values[2]:
                        saved = True
                        break
                    common.console.print(
                        f"not saved: min {values[0]} < centre {values[1]} < max {values[2]} µs "
                        f"must hold; mark again (or r to reverse the direction)"
                    )
                elif key in ("q", ""):
                    break
        if not saved:
            common.console.print("quit without saving")
            return
        kept = save_calibration(target, index, values, direction)
        common.console.print(
            f"saved servos.{index}: pulse_us {values}, direction {direction:+d} to {target}"
            + common.kept_note(kept),
            markup=False,
            soft_wrap=True,
        )


def read_key() -> str:
    """One key press from a terminal, or one character of piped input ('' at its end)."""
    try:
        if sys.stdin is not None and sys.stdin.isatty():
            return typer.getchar()
        return sys.stdin.read(1) if sys.stdin is not None else ""
    except EOFError:  # Ctrl-C is raised on: the jog's `with` blocks park the servo, exit 130
        return "q"


def save_calibration(path: Path, index: int, pulse_us: list[int], direction: int) -> Path | None:
    """Merge one servo's calibration into the user config at ``path`` (atomically, validated);
    return the copy of the previous version kept in ``.history/``."""
    existing = read_config_file(path, missing_ok=True)
    servos = config_section(path, existing, "servos")
    entry = dict(servos.get(index) or {})
    entry["pulse_us"] = [int(v) for v in pulse_us]
    entry["direction"] = int(direction)
    servos[index] = entry
    return write_config_file(path, {**existing, "servos": servos})


def register(app: typer.Typer) -> None:
    app.add_typer(servo_app, name="servo")
