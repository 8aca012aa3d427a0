"""Wall time of a real-time-paced simulator search divided by its pure motion time.

Pure motion time = evaluations × cycles × steps per cycle × step delay. The search runs
through the same code path as `hsagait search` (run_search: search log with fsync per line,
one pose measurement per boundary, workspace guard), stopped after ``--evaluations``.

Two pacings are measured:

- ``sim``: the simulator's own real-time pacing (``sim.realtime: true``). It anchors physics
  time to wall time and lets physics catch up after short stalls (< 0.25 s), so the time the
  search spends between evaluations is partly absorbed.
- ``wall``: a wall-driven clock (hardware-like): the rig's time *is* the monotonic wall clock
  and physics is advanced to it, so every millisecond spent measuring, logging or computing
  between evaluations adds to the wall time exactly as on the real robot.

    python benchmarks/search_overhead.py [--evaluations 196] [--cycles 3] [--pose truth]
"""

from __future__ import annotations

import argparse
import contextlib
import tempfile
import time
from pathlib import Path

from hsagait.config import load_config
from hsagait.gait import neutral_pairs
from hsagait.reward import preset
from hsagait.rig import Rig
from hsagait.search import SearchEvent
from hsagait.searchrun import SearchPlan, run_search


class WallDrivenClock:
    """Rig time = wall time since creation; physics follows it (the hardware's time base)."""

    def __init__(self, world) -> None:  # type: ignore[no-untyped-def]
        self.world = world
        self.t0 = time.monotonic()

    def now(self) -> float:
        t = time.monotonic() - self.t0
        self.world.advance_to(t, pace=False)
        return t

    def sleep_until(self, t: float) -> None:
        self.world.advance_to(t, pace=False)
        while True:
            remaining = self.t0 + t - time.monotonic()
            if remaining <= 0:
                return
            time.sleep(min(remaining, 0.05))


class _Stop(Exception):
    pass


def run(pacing: str, evaluations: int, cycles: int, step_delay: float, pose: str) -> dict:
    from hsagait.sim import make_sim_rig

    config = load_config(search_cwd=False).with_sim(realtime=pacing == "sim", pose=pose)
    rig: Rig = make_sim_rig(config)
    if pacing == "wall":
        rig.clock = WallDrivenClock(rig.extras["world"])
    tmp = Path(tempfile.mkdtemp(prefix="hsagait-overhead-"))
    plan = SearchPlan(
        reward=preset("forward"),
        cycles=cycles,
        step_delay=step_delay,
        settle_time=config.search.settle_time,
        start=neutral_pairs(config),
        rounds=1,
        legs=config.legs,
        primitives=config.primitive_names,
        out=tmp / "forward.yaml",
        log=tmp / "search.jsonl",
        measure_cycles=1,
        measure_repeats=1,
    )
    done = [0]
    ended = [0.0]

    def observe(event: SearchEvent) -> None:
        done[0] += 1
        ended[0] = time.monotonic()
        if done[0] >= evaluations:
            raise _Stop

    started = time.monotonic()
    with contextlib.suppress(_Stop):
        run_search(rig, plan, observer=observe)
    wall = ended[0] - started
    motion = done[0] * cycles * 3 * step_delay
    return {"pacing": pacing, "evaluations": done[0], "wall": wall, "motion": motion}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--evaluations", type=int, default=196)
    parser.add_argument("--cycles", type=int, default=3)
    parser.add_argument("--step-delay", type=float, default=0.1)
    parser.add_argument("--pose", choices=("truth", "tracker"), default="truth")
    parser.add_argument("--pacing", choices=("sim", "wall", "both"), default="both")
    args = parser.parse_args()
    pacings = ("sim", "wall") if args.pacing == "both" else (args.pacing,)
    rows = [run(p, args.evaluations, args.cycles, args.step_delay, args.pose) for p in pacings]
    print(
        f"search overhead: {args.evaluations} evaluations x {args.cycles} cycles x 3 steps x "
        f"{args.step_delay:g} s, pose source {args.pose}"
    )
    print(f"{'pacing':<8}{'evals':>7}{'motion s':>11}{'wall s':>10}{'wall/motion':>13}")
    for r in rows:
        print(
            f"{r['pacing']:<8}{r['evaluations']:>7}{r['motion']:>11.2f}{r['wall']:>10.2f}"
            f"{r['wall'] / r['motion']:>13.4f}"
        )
    print("target <= 1.05 (the paper's hardware run: about 1.33)")


if __name__ == "__main__":
    main()
