"""Shared CLI plumbing: global state, config resolution, rig building, the console."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import typer
from rich.console import Console

from hsagait.config import ROBOT_KINDS, RobotConfig, find_user_config, load_config
from hsagait.errors import ConfigError, choices, did_you_mean
from hsagait.rig import Rig, make_rig

console = Console(width=int(os.environ.get("HSAGAIT_WIDTH", "0")) or None, highlight=False)
err_console = Console(stderr=True, highlight=False)


@dataclass
class AppState:
    config_path: Path | None = None
    verbose: bool = False
    quiet_notice: bool = False  # the "using the simulator" note was printed already
    robot_chosen: bool = False  # --robot was given: no note needed


def state(ctx: typer.Context) -> AppState:
    root = ctx.find_root()
    if not isinstance(root.obj, AppState):
        root.obj = AppState()
    return root.obj


def resolve_config(
    ctx: typer.Context,
    *,
    robot: str | None = None,
    seed: int | None = None,
    realtime: bool | None = None,
) -> RobotConfig:
    """The config for this command: packaged default, user file, then command-line options."""
    st = state(ctx)
    config = load_config(st.config_path)
    st.robot_chosen = st.robot_chosen or robot is not None
    if robot is not None:
        if robot not in ROBOT_KINDS:
            raise ConfigError(
                f"--robot: unknown robot '{robot}'{did_you_mean(robot, ROBOT_KINDS)}; "
                f"allowed: {choices(ROBOT_KINDS)}"
            )
        config = config.with_robot(robot)
    changes: dict[str, object] = {}
    if seed is not None:
        changes["seed"] = seed
    if realtime is not None:
        changes["realtime"] = realtime
    if changes:
        config = config.with_sim(**changes)
    return config


def open_rig(ctx: typer.Context, config: RobotConfig) -> Rig:
    """Build the rig, saying so when the simulator is used because nothing is configured."""
    st = state(ctx)
    if (
        config.robot == "sim"
        and not st.robot_chosen
        and not st.quiet_notice
        and find_user_config(st.config_path) is None
    ):
        st.quiet_notice = True
        err_console.print(
            f"note: no robot configured (no --config, no ./hsagait.yaml): using the simulated "
            f"HSABot (seed {config.sim.seed})",
            soft_wrap=True,
        )
    return make_rig(config)


def ask_to_move_back() -> None:
    """On hardware, wait for the user to carry the robot back; Ctrl-D/Ctrl-C stops the run."""
    try:
        typer.prompt(
            "Move the robot back to the cage centre (tags visible), then press Enter",
            default="",
            show_default=False,
            err=True,
        )
    except typer.Abort:
        raise KeyboardInterrupt from None


ROBOT_OPTION = typer.Option(None, "--robot", help="Rig to use: sim or hsabot (default: config).")
SEED_OPTION = typer.Option(None, "--seed", help="Simulator seed (robot-to-robot variation).")
REALTIME_OPTION = typer.Option(
    None, "--realtime/--fast", help="Pace the simulator to wall time (default: config)."
)
