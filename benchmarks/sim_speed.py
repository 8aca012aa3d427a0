"""Cost of simulating one three-step gait cycle at 0.1 s steps (0.3 s of physics) on this machine.

Run: python benchmarks/sim_speed.py [--cycles N]
Prints a table: CPU time per cycle (this process only, so other load on the machine
counts less against it), ratio to real time, for the default simulator (datasheet
servos, 10 ms timestep) and variants, the earlier lag servo model (4 ms timestep) among them,
plus the physics alone: the time inside mj_step while the default gait walks, and bare
mj_step calls on a standing robot (cheaper: the contact solver converges sooner).
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import mujoco

from hsagait.config import ServoConfig, load_config
from hsagait.factory import make_sim_rig
from hsagait.gait import gait_from_pairs
from hsagait.player import play_steps

STEP_DELAY = 0.1
PAIRS = {
    "A": ("tilt_back", "tilt_left"),
    "B": ("tilt_front", "tilt_left"),
    "C": ("extend", "contract"),
    "D": ("contract", "extend"),
}


def time_gait(config, cycles: int) -> float:
    """CPU seconds per gait cycle played through the rig (player + robot + clock)."""
    rig = make_sim_rig(config)
    gait = gait_from_pairs(config, PAIRS)
    play_steps(rig, gait.steps, 5, STEP_DELAY)  # warm up
    best = float("inf")
    for _ in range(3):
        t0 = time.process_time()
        play_steps(rig, gait.steps, cycles, STEP_DELAY)
        best = min(best, (time.process_time() - t0) / cycles)
        rig.recenter()
    rig.close()
    return best


def time_walking_physics(config, cycles: int) -> float:
    """CPU seconds per cycle spent inside ``mj_step`` while the gait walks (the rest of a
    cycle is Python: commands, noise, environment). ``mj_step`` is wrapped for the run only."""
    rig = make_sim_rig(config)
    gait = gait_from_pairs(config, PAIRS)
    play_steps(rig, gait.steps, 5, STEP_DELAY)
    inside = [0.0]
    step = mujoco.mj_step

    def timed(model, data, nstep=1):  # type: ignore[no-untyped-def]
        t0 = time.process_time()
        step(model, data, nstep)
        inside[0] += time.process_time() - t0

    mujoco.mj_step = timed
    try:
        play_steps(rig, gait.steps, cycles, STEP_DELAY)
    finally:
        mujoco.mj_step = step
    rig.close()
    return inside[0] / cycles


def time_physics(config, cycles: int) -> float:
    """Seconds per cycle of bare mj_step calls for the same amount of physics time (the robot
    standing: no new commands, so the contact solver converges in fewer iterations)."""
    rig = make_sim_rig(config)
    world = rig.sim.world
    nstep = round(3 * STEP_DELAY / world.dt)
    t0 = time.process_time()
    for _ in range(cycles):
        mujoco.mj_step(world.model, world.data, nstep)
    return (time.process_time() - t0) / cycles


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cycles", type=int, default=300, help="gait cycles per timing run")
    args = parser.parse_args()
    base = load_config(search_cwd=False)
    world_dt = make_sim_rig(base).sim.world.dt
    cycle_time = 3 * STEP_DELAY
    rows = [
        ("sim, default (noise 1)", time_gait(base, args.cycles)),
        ("sim, noise 0", time_gait(base.with_sim(noise=0.0), args.cycles)),
        ("sim, noise 1 + tether", time_gait(base.with_sim(tether=True), args.cycles)),
        (
            "sim, servo lag (earlier model)",
            time_gait(base.with_sim(servo=ServoConfig(model="lag")), args.cycles),
        ),
        ("mj_step alone, while walking", time_walking_physics(base, args.cycles)),
        ("bare mj_step, robot standing", time_physics(base, args.cycles)),
    ]
    print(
        f"machine: {platform.machine()} {platform.processor() or ''}, mujoco {mujoco.__version__}, "
        f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores"
    )
    print(
        f"one cycle = 3 steps x {STEP_DELAY:g} s = {cycle_time:g} s of physics, "
        f"timestep {world_dt * 1000:g} ms ({round(cycle_time / world_dt)} mj_steps)"
    )
    print(f"{'variant':32s} {'ms/cycle':>9s} {'x real time':>12s}")
    for name, cost in rows:
        print(f"{name:32s} {cost * 1000:9.3f} {cycle_time / cost:12.0f}")


if __name__ == "__main__":
    main()
