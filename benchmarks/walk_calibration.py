"""The hand-crafted gait's speed on a config's leg, for calibrating sim.leg (issue 30 item 4).

Run: python benchmarks/walk_calibration.py [--config FILE] [--robots 0-3]
     [--set sim.leg.hsa_stiffness=200 --set sim.leg.time_constant=0.3] [--cycles 10]

For each robot (simulator seed) it plays the shipped hand-crafted gait (the library's
handcrafted.yaml) as ``hsagait play`` does: a fresh robot, ``--cycles`` cycles at the gait's
step delay, and prints its forward speed in mm/s, then the median over the robots. Poses
are ground truth (as search_quality.py's): the figures are about the leg, not the tracker.
Last comes the leg bench's ``all:`` line (``hsagait sim legs``) for the same config, so
``hsa_stiffness`` and ``time_constant`` can be tuned against the issue's target walking
speed (1.5-6 mm/s) without losing the fit to the measured sweep. ``--set`` changes one
``sim`` key (repeatable; the value is read as YAML) without writing a file. Writes nothing.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import sys
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from hsagait.cli.sim import error_lines
from hsagait.config import RobotConfig, load_config
from hsagait.errors import HsagaitError
from hsagait.evaluate import evaluate
from hsagait.factory import make_sim_rig
from hsagait.gait import Gait, load_gait
from hsagait.library import shipped_folder
from hsagait.sim.legbench import bench_table, read_table, shipped_table

HANDCRAFTED = shipped_folder() / "handcrafted.yaml"
TARGET = (1.5, 6.0)  # mm/s: issue 30 item 4's hand-crafted speed


def seeds_of(text: str) -> list[int]:
    """``0-3`` or ``1,4,7`` as a list of seeds."""
    if "-" in text and "," not in text:
        first, last = (int(v) for v in text.split("-", 1))
        return list(range(first, last + 1))
    return [int(v) for v in text.split(",")]


def with_setting(config: RobotConfig, setting: str) -> RobotConfig:
    """``config`` with one ``sim.KEY[.SUB]=VALUE`` changed (validated as the config is)."""
    key, sep, text = setting.partition("=")
    path = key.strip().split(".")
    if not sep or len(path) not in (2, 3) or path[0] != "sim":
        raise ValueError(f"--set {setting!r}: expected sim.KEY=VALUE or sim.SECTION.KEY=VALUE")
    value: Any = yaml.safe_load(text)
    if isinstance(value, list):
        value = tuple(value)
    try:
        if len(path) == 2:
            return config.with_sim(**{path[1]: value})
        section = getattr(config.sim, path[1])
        return config.with_sim(**{path[1]: dataclasses.replace(section, **{path[2]: value})})
    except (AttributeError, TypeError, ValidationError) as e:
        first = str(e).splitlines()
        raise ValueError(f"--set {setting!r}: {' '.join(first[:3])}") from None


def speed(config: RobotConfig, gait: Gait, cycles: int) -> float:
    """``gait``'s forward speed (mm/s) on a fresh robot of ``config``."""
    delay = gait.step_delay or config.step_delay
    rig = make_sim_rig(config)
    m = evaluate(rig, gait, cycles, delay, settle_time=config.search.settle_time)
    return m.speed_mm_s[0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", type=Path, help="robot config (default: the packaged one)")
    parser.add_argument("--robots", default="0-3", help="simulator seeds: 0-3 or 1,4,7")
    parser.add_argument(
        "--set", action="append", default=[], metavar="sim.KEY=VALUE", help="repeatable"
    )
    parser.add_argument("--cycles", type=int, default=10, help="gait cycles per robot")
    args = parser.parse_args()
    try:
        seeds = seeds_of(args.robots)
        config = load_config(args.config, search_cwd=False).with_sim(pose="truth")
        for setting in args.set:
            config = with_setting(config, setting)
        gait = load_gait(HANDCRAFTED, config, online=False)
        speeds = []
        for seed in seeds:
            speeds.append(speed(config.with_sim(seed=seed), gait, args.cycles))
            print(f"robot {seed}: hand-crafted {speeds[-1]:+.2f} mm/s", flush=True)
        _, report = bench_table(config, read_table(shipped_table()))
    except (HsagaitError, ValueError) as e:
        sys.exit(f"walk_calibration: {e}")
    low, high = TARGET
    print(
        f"median {statistics.median(speeds):+.2f} mm/s over {len(seeds)} robots "
        f"(target {low:g}-{high:g} mm/s)"
    )
    print(f"leg bench {error_lines(report)[0]}")


if __name__ == "__main__":
    main()
