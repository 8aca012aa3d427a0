"""Plausibility figures of the simulated HSABot against the paper's, for docs/simulator.md.

Run: python benchmarks/sim_plausibility.py [--seeds N] [--quick] [--servo lag] [--config FILE]
     [--set sim.KEY=VALUE]...
(2-15 min for 10 robots on one core, by the machine; --quick: 3 robots, 0.1 s steps only, no wear)

On the packaged default robot (noise 1, variation 0.2, ground-truth poses), for robots seeds
0..N-1 and each step delay (0.1 s, the paper's speed runs, and 0.25 s, its usual one):

1. the servo settings and what the servo does: a 72° move, unloaded and under load;
2. the hand-crafted gait (the shipped handcrafted.yaml); Algorithm 1 forward and that gait after
   one refinement round (the paper's race); the six presets (Algorithm 1, one round, a fresh
   robot each, as ``hsagait search --reward all --method paper``), with each turn's rotation
   at half a body length against the translation of the centre; the turn presets again with
   the default search method (from scratch, Algorithm 1's budget);
3. wear: the same robots' gaits after 1 and 2 simulated hours (``rig.sim.age``);
4. that the search is not handed a kinder problem: random gaits, and the spread of repeats.

Every gait is re-measured as the mean of 3 x 5 cycles after a warm-up cycle, on a fresh robot
with the same seed. The paper's figure stands beside each result where it gives one.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from walk_calibration import with_setting

from hsagait.config import RobotConfig, ServoConfig, load_config
from hsagait.errors import HsagaitError
from hsagait.evaluate import evaluate
from hsagait.factory import make_sim_rig
from hsagait.gait import Gait, describe_pairs, gait_from_pairs, load_gait, neutral_pairs
from hsagait.library import shipped_folder
from hsagait.reward import PRESETS, preset
from hsagait.search import search
from hsagait.search.methods import DEFAULT_METHOD, run_method
from hsagait.search.run import RigEvaluator
from hsagait.search.settings import SearchSettings
from hsagait.sim import servo as servos
from hsagait.trace.library import GAIT_AXES

HANDCRAFTED = shipped_folder() / "handcrafted.yaml"
HALF_BODY = 0.075  # m: a point half a body length from the centre
DELAYS = (0.1, 0.25)
# The paper's (and its predecessor's) figures, mm/s unless noted.
PAPER_HAND = 2.25
EARLIER_HAND = 3.4
PAPER_SEARCHED = 5.6
PAPER_RATIO = 2.5
UNTETHERED = 2 * 150 / 60  # 2 body lengths per minute, untethered (earlier work): 5 mm/s
AXIS = GAIT_AXES  # gait name -> (body axis, sign of motion along it)


@dataclass
class Measured:
    """Mean and std of (x m, y m, theta rad) per cycle, and the cycle time (s)."""

    mean: np.ndarray
    std: np.ndarray
    cycle: float

    def speed(self, axis: int) -> float:
        """mm/s along x or y, or deg/s for axis 2."""
        v = self.mean[axis] / self.cycle
        return math.degrees(v) if axis == 2 else 1000 * v

    @property
    def turn_ratio(self) -> float:
        """How much farther a point half a body length out moves by rotation than the centre."""
        return HALF_BODY * abs(self.mean[2]) / max(math.hypot(*self.mean[:2]), 1e-9)


def measure(
    config: RobotConfig, gait: Gait, delay: float, *, hours: float = 0.0, repeats: int = 3
) -> Measured:
    rig = make_sim_rig(config)
    if hours:
        rig.sim.age(hours)
    evaluate(rig, gait, 1, delay)
    runs = np.array([evaluate(rig, gait, 5, delay).per_cycle for _ in range(repeats)])
    return Measured(runs.mean(axis=0), runs.std(axis=0), len(gait.steps) * delay)


def _evaluator(config: RobotConfig, name: str, delay: float) -> RigEvaluator:
    """A fresh robot scoring preset ``name`` with the search's cycles, as ``hsagait search``."""
    reward = preset(name)
    cycles = config.search.cycles_rotation if reward.rotation else config.search.cycles_translation
    return RigEvaluator(make_sim_rig(config), reward, cycles=cycles, step_delay=delay)


def searched(config: RobotConfig, name: str, rounds: int, delay: float) -> list[Gait]:
    """The gait after each round of Algorithm 1 (a fresh robot, as ``hsagait search --method
    paper``)."""
    result = search(
        _evaluator(config, name, delay), config.primitive_names, neutral_pairs(config),
        config.legs, rounds=rounds,
    )  # fmt: skip
    return [gait_from_pairs(config, r.pairs, name=name) for r in result.rounds]


def searched_default(config: RobotConfig, name: str, delay: float) -> Gait:
    """The gait the default method (docs/search.md, from scratch) finds at Algorithm 1's budget."""
    settings = SearchSettings.defaults(config, preset(name), step_delay=delay)
    result = run_method(settings, _evaluator(config, name, delay))
    return gait_from_pairs(config, result.pairs, name=name)


def turn_method_section(configs: list[RobotConfig], r1: dict) -> None:
    """The turn presets' purity with the default search method beside Algorithm 1's."""
    n = len(configs)
    print(f"-- turns with the default search method ({DEFAULT_METHOD}, 0.1 s steps) " + "-" * 30)
    for k, name in enumerate(("turn-left", "turn-right")):
        alg1 = [pair[k].turn_ratio for pair in r1["turn"]]
        ms = [measure(c, searched_default(c, name, 0.1), 0.1) for c in configs]
        ratios = [m.turn_ratio for m in ms]
        print(
            f"   {name}: rotation at 75 mm / translation per robot "
            + " ".join(f"{r:.1f}" for r in ratios)
            + f"; median {median(ratios):.1f}, >= 3 on {sum(r >= 3 for r in ratios)}/{n} "
            f"(Algorithm 1: {median(alg1):.1f}, {sum(r >= 3 for r in alg1)}/{n}); "
            f"median {median([abs(m.speed(2)) for m in ms]):.2f} °/s"
        )
    print()


def median(values: Sequence[float]) -> float:
    return statistics.median(values) if values else float("nan")


def servo_section(config: RobotConfig) -> None:
    print(f"servo: {servos.describe(config.sim.servo)}")
    if config.sim.servo.model != "datasheet":
        print()
        return
    from hsagait.sim.world import SimWorld

    target = 0.4 * math.pi  # 72°: neutral to a primitive at 80 % travel
    rows = []
    for label, gravity, load in (
        ("robot in the air (HSA twist only)", False, 0.0),
        ("standing, extending all legs", True, 0.0),
        ("standing with 2 kg on its back", True, 19.6),
    ):
        world = SimWorld(
            config.with_sim(noise=0.0, variation=0.0),
            customize=None if gravity else _no_gravity,
        )
        world.data.xfrc_applied[world.model.body("body").id, 2] = -load
        world.advance_to(world.time + 1.0)
        t0 = world.time
        world.set_states(np.array([1.0, 0.0, 1.0, 0.0] * 4))
        times, angles = [], []
        while world.time < t0 + 0.4:
            world.advance_to(world.time + world.dt)
            times.append(world.time - t0)
            angles.append(float(np.mean(np.abs(world.horn_angles()))))
        peak = int(np.argmax(angles)) + 1
        t90 = float(np.interp(0.9 * target, angles[:peak], times[:peak]))
        rows.append((label, t90))
    print("  a 72° move (neutral -> extend), time to 90 %:   (datasheet: 0.12 s at 4.8 V)")
    for label, t90 in rows:
        print(f"    {label:38s} {t90:.3f} s")
    print()


def _no_gravity(spec) -> None:
    spec.option.gravity = [0.0, 0.0, 0.0]


def speed_section(configs: list[RobotConfig], delay: float, hand: Gait) -> dict:
    """Hand-crafted, Algorithm 1 forward (+1 refinement) and the six presets at ``delay``."""
    print(f"-- {delay:g} s steps " + "-" * 80)
    unit = "mm/s" if delay == 0.1 else "mm/cycle"
    print(
        f"seed  hand  alg1  +ref  ref/hand   {'backward':>8s} {'left':>6s} {'right':>6s}"
        f"   turn-left °/s (×)  turn-right °/s (×)   x, y: {unit}"
    )
    out: dict = {
        "hand": [],
        "alg1": [],
        "ref": [],
        "turn": [],
        "presets": [],
        "gaits": {},
        "per_seed": {},
    }
    for config in configs:
        seed = config.sim.seed
        alg1, refined = searched(config, "forward", 2, delay)
        gaits = {"forward": alg1}
        for name in PRESETS[1:]:
            (gaits[name],) = searched(config, name, 1, delay)
        m_hand = measure(config, hand, delay)
        m_alg1, m_ref = measure(config, alg1, delay), measure(config, refined, delay)
        presets = {name: measure(config, g, delay) for name, g in gaits.items()}

        def x(m: Measured, axis: int = 0) -> float:
            return m.speed(axis) if delay == 0.1 else 1000 * m.mean[axis]

        hx, ax, rx = x(m_hand), x(m_alg1), x(m_ref)
        ratio = rx / hx if hx > 0 else float("nan")
        out["hand"].append(hx)
        out["alg1"].append(ax)
        out["ref"].append(rx)
        out["turn"].append((presets["turn-left"], presets["turn-right"]))
        out["presets"].append(presets)
        if seed == configs[0].sim.seed:
            out["gaits"] = {**gaits, "refined": refined}
        out["per_seed"][seed] = {"refined fwd": refined, "turn-left": gaits["turn-left"]}
        tl, tr = presets["turn-left"], presets["turn-right"]
        print(
            f"{seed:4d} {hx:5.2f} {ax:5.2f} {rx:5.2f}  {ratio:5.1f}x    "
            f"{x(presets['backward']):+8.2f} {x(presets['left'], 1):+6.2f} "
            f"{x(presets['right'], 1):+6.2f}   {tl.speed(2):+6.2f} ({tl.turn_ratio:4.1f})"
            f"       {tr.speed(2):+6.2f} ({tr.turn_ratio:4.1f})"
        )
    return out


def speed_summary(results: dict[float, dict]) -> None:
    r1 = results.get(0.1)
    if r1:
        n = len(r1["hand"])
        hand, ref = r1["hand"], r1["ref"]
        fast = sum(r >= 2 * h for h, r in zip(hand, ref, strict=True))
        ratios = [r / h for h, r in zip(hand, ref, strict=True) if h > 0]
        print(
            f"0.1 s: hand-crafted {min(hand):.2f}-{max(hand):.2f} mm/s, median {median(hand):.2f}, "
            f"forward on {sum(h > 0 for h in hand)}/{n}"
            f"   (paper {PAPER_HAND}, earlier work {EARLIER_HAND}; untethered {UNTETHERED:g})"
        )
        print(
            f"       Algorithm 1 + 1 refinement: median {median(ref):.2f} mm/s, "
            f"{median(ratios):.1f}x the hand-crafted gait; >= 2x on {fast}/{n}"
            f"   (paper {PAPER_SEARCHED}, {PAPER_RATIO}x)"
        )
        right_way = []
        for name, (axis, sign) in AXIS.items():
            threshold = 0.5 if axis == 2 else 1.0  # °/s or mm/s along the preset's axis
            k = sum(sign * p[name].speed(axis) > threshold for p in r1["presets"])
            right_way.append(f"{name} {k}")
        print(
            f"       presets moving their way (>= 1 mm/s, 0.5 °/s): {', '.join(right_way)} of {n}"
        )
        for k, name in enumerate(("turn-left", "turn-right")):
            ms = [pair[k] for pair in r1["turn"]]
            ok = sum(m.turn_ratio >= 3 for m in ms)
            right_way = sum(AXIS[name][1] * m.mean[2] > 0 for m in ms)
            print(
                f"       {name}: median {median([abs(m.speed(2)) for m in ms]):.2f} °/s, "
                f"turns the right way on {right_way}/{n}; rotation at 75 mm / translation: "
                f"median {median([m.turn_ratio for m in ms]):.1f}, >= 3 on {ok}/{n}"
            )
    r2 = results.get(0.25)
    if r2:
        n = len(r2["hand"])
        better = sum(r > h for h, r in zip(r2["hand"], r2["ref"], strict=True))
        print(
            f"0.25 s: per cycle, hand-crafted median {median(r2['hand']):.2f} mm, Algorithm 1 + 1 "
            f"refinement median {median(r2['ref']):.2f} mm; searched farther on {better}/{n}"
        )
    print()


def wear_section(configs: list[RobotConfig], hand: Gait, gaits: dict[int, dict]) -> None:
    print("-- wear: the same gaits after 1 and 2 simulated hours (rig.sim.age) " + "-" * 28)
    print("   (paper: behaviour changes noticeably after 1-2 h; legs weaken, become easier to")
    print("    actuate; moderate wear can make gaits faster, at the cost of more drift)")
    print("seed gait           0 h x mm/s  drift °/s |  1 h x  drift |  2 h x  drift | 2 h/0 h")
    changes: dict[str, list[float]] = {}
    for config in configs:
        mine = {"hand-crafted": hand, **gaits[config.sim.seed]}
        for label, gait in mine.items():
            axis = 2 if label.startswith("turn") else (1 if label == "left" else 0)
            row = [measure(config, gait, 0.1, hours=h, repeats=2) for h in (0.0, 1.0, 2.0)]
            drift_axis = 0 if axis == 2 else 2
            cells = "  ".join(f"{m.speed(axis):+7.2f} {m.speed(drift_axis):+6.2f}" for m in row)
            change = row[2].speed(axis) / row[0].speed(axis) if row[0].speed(axis) else 0.0
            changes.setdefault(label, []).append(change)
            print(f"{config.sim.seed:4d} {label:13s} {cells}   {change:5.2f}")
    for label, values in changes.items():
        print(f"     {label}: 2 h / 0 h median {median(values):.2f}")
    print("     (turns: rotation in °/s, drift = x mm/s; others: speed, drift = rotation °/s)")
    print()


def kinder_section(config: RobotConfig, gaits: dict[str, Gait], hand: Gait) -> None:
    print("-- not a kinder problem (seed 0, 0.1 s steps) " + "-" * 48)
    rng = np.random.default_rng(7)
    rig = make_sim_rig(config)
    sample = []
    for _ in range(200):
        pairs = {leg: tuple(rng.choice(config.primitive_names, size=2)) for leg in config.legs}
        pose = rig.poses.pose()
        if config.workspace.distance_to_wall(pose.x, pose.y) < config.workspace.margin:
            rig.recenter()
        gait = gait_from_pairs(config, pairs)
        evaluate(rig, gait, 1, 0.1)
        m = evaluate(rig, gait, 3, 0.1)
        sample.append((1000 * m.per_cycle[0] / 0.3, 1000 * m.per_cycle[1] / 0.3))
    xs = np.array(sample)
    print(
        f"200 random primitive-pair gaits: median |x| {np.median(np.abs(xs[:, 0])):.2f} mm/s, "
        f"|y| {np.median(np.abs(xs[:, 1])):.2f}; x > 5 mm/s: {int(np.sum(xs[:, 0] > 5))}, "
        f"range x [{xs[:, 0].min():+.2f}, {xs[:, 0].max():+.2f}]"
    )
    print("10 back-to-back evaluations (3 cycles each) of one gait, std / mean:")
    for label, gait, axis in (
        ("hand-crafted", hand, 0),
        ("refined forward", gaits["refined"], 0),
        ("turn-left", gaits["turn-left"], 2),
    ):
        rig = make_sim_rig(config)
        evaluate(rig, gait, 1, 0.1)
        runs = np.array([evaluate(rig, gait, 3, 0.1).per_cycle[axis] for _ in range(10)])
        print(f"   {label:16s} {runs.std() / abs(runs.mean()):.2f}")
    print()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10, help="robots: seeds 0..N-1")
    parser.add_argument("--quick", action="store_true", help="3 robots, 0.1 s steps, no wear")
    parser.add_argument("--servo", choices=("datasheet", "lag"), default=None)
    parser.add_argument("--config", type=Path, help="robot config (default: the packaged one)")
    parser.add_argument(
        "--set", action="append", default=[], metavar="sim.KEY=VALUE", help="repeatable"
    )
    args = parser.parse_args()
    try:
        base = load_config(args.config, search_cwd=False).with_sim(pose="truth")
        for setting in args.set:
            base = with_setting(base, setting)
    except (HsagaitError, ValueError) as e:
        sys.exit(f"sim_plausibility: {e}")
    if args.servo:
        base = base.with_sim(servo=ServoConfig(model=args.servo))
    n = 3 if args.quick else args.seeds
    configs = [base.with_sim(seed=s) for s in range(n)]
    delays = DELAYS[:1] if args.quick else DELAYS
    started = time.perf_counter()
    print(
        f"simulated HSABot, {n} robots (seeds 0-{n - 1}), noise {base.sim.noise:g}, "
        f"variation ±{100 * base.sim.variation:g} %, ground-truth poses"
    )
    servo_section(base)
    hand = load_gait(HANDCRAFTED, base)
    results = {d: speed_section(configs, d, hand) for d in delays}
    print()
    speed_summary(results)
    turn_method_section(configs, results[0.1])
    gaits0 = results[0.1]["gaits"]
    print("gaits found on seed 0 (0.1 s steps):")
    for name, gait in gaits0.items():
        print(f"   {name:10s} {describe_pairs(gait.legs or {})}")
    print()
    if not args.quick:
        wear_section(configs, hand, results[0.1]["per_seed"])
    kinder_section(configs[0], gaits0, hand)
    print(f"(total {time.perf_counter() - started:.0f} s)")


if __name__ == "__main__":
    main()
