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

With ``--pose tracker`` the pose comes from rendered camera frames through the AprilTag
tracker; the simulated camera advances the simulator's own clock while it collects
``tags.frames_per_measurement`` frames at ``sim.camera.fps`` (the robot standing still, as on
hardware), so use ``--pacing sim`` there (the wall-driven clock does not drive the camera).

With ``--view FILE.rrd`` each pacing runs twice in the same process, without and with the
live view recording to FILE.rrd (camera frames when the pose source is the tracker, poses,
servo states, rewards), and the two wall/motion ratios are compared.

    python benchmarks/search_overhead.py [--evaluations 196] [--cycles 3] [--pose truth]
        [--methods model,paper] [--view FILE.rrd]
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import tempfile
import time
from pathlib import Path

from hsagait.config import load_config
from hsagait.factory import make_rig
from hsagait.gait import neutral_pairs
from hsagait.reward import preset
from hsagait.rig import Rig
from hsagait.search import SearchEvent, SearchPlan, run_search
from hsagait.search.methods import METHODS, MODEL
from hsagait.view import View, wrap_rig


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


def run(
    pacing: str,
    evaluations: int,
    cycles: int,
    step_delay: float,
    pose: str,
    frames: int | None,
    view_to: str | None = None,
    method: str = MODEL,
) -> dict:
    config = load_config(search_cwd=False).with_sim(realtime=pacing == "sim", pose=pose)
    if frames is not None:
        tags = dataclasses.replace(config.tags, frames_per_measurement=frames)
        config = dataclasses.replace(config, tags=tags)
    rig: Rig = make_rig(config)  # pose "tracker": rendered frames through the AprilTag tracker
    if pacing == "wall":
        assert rig.sim is not None
        rig = rig.with_(clock=WallDrivenClock(rig.sim.world))
    scratch = tempfile.TemporaryDirectory(prefix="hsagait-overhead-")
    tmp = Path(scratch.name)
    plan = SearchPlan(
        reward=preset("forward"),
        cycles=cycles,
        step_delay=step_delay,
        settle_time=config.search.settle_time,
        start=neutral_pairs(config),
        rounds=1,
        method=method,
        legs=config.legs,
        primitives=config.primitive_names,
        out=tmp / "forward.yaml",
        log=tmp / "search.jsonl",
        measure_cycles=1,
        measure_repeats=1,
    )
    done = [0]
    ended = [0.0]
    view = View(view_to, config, application="search_overhead") if view_to else None
    if view is not None:
        rig = wrap_rig(rig, view)

    def observe(event: SearchEvent) -> None:
        if view is not None:
            view.evaluation("forward", event)
        done[0] += 1
        ended[0] = time.monotonic()
        if done[0] >= evaluations:
            raise _Stop

    started = time.monotonic()
    with contextlib.suppress(_Stop):
        run_search(rig, plan, observer=observe)
    wall = ended[0] - started
    scratch.cleanup()
    motion = done[0] * cycles * 3 * step_delay
    dropped = None
    if view is not None:
        view.close()
        dropped = view.dropped
    label = pacing + (" +view" if view is not None else "")
    return {
        "pacing": label,
        "evaluations": done[0],
        "wall": wall,
        "motion": motion,
        "dropped": dropped,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--evaluations", type=int, default=196)
    parser.add_argument("--cycles", type=int, default=3)
    parser.add_argument("--step-delay", type=float, default=0.1)
    parser.add_argument("--pose", choices=("truth", "tracker"), default="truth")
    parser.add_argument("--pacing", choices=("sim", "wall", "both"), default="both")
    parser.add_argument(
        "--frames", type=int, default=None, help="override tags.frames_per_measurement"
    )
    parser.add_argument("--view", default=None, help="also run with the live view to FILE.rrd")
    parser.add_argument(
        "--methods", default=MODEL, help=f"comma-separated search methods ({', '.join(METHODS)})"
    )
    args = parser.parse_args()
    methods = [m.strip() for m in args.methods.split(",") if m.strip()]
    for m in methods:
        if m not in METHODS:
            parser.error(f"--methods: unknown method {m!r}; allowed: {', '.join(METHODS)}")
    pacings = ("sim", "wall") if args.pacing == "both" else (args.pacing,)
    rows = []
    for method in methods:
        for p in pacings:
            for view_to in (None, args.view) if args.view else (None,):
                row = run(
                    p,
                    args.evaluations,
                    args.cycles,
                    args.step_delay,
                    args.pose,
                    args.frames,
                    view_to,
                    method,
                )
                rows.append({**row, "pacing": f"{method}/{row['pacing']}"})
    print(
        f"search overhead: {args.evaluations} evaluations x {args.cycles} cycles x 3 steps x "
        f"{args.step_delay:g} s, pose source {args.pose}"
        + (f", {args.frames} frame(s) per measurement" if args.frames else "")
    )
    print(f"{'method/pacing':<14}{'evals':>7}{'motion s':>11}{'wall s':>10}{'wall/motion':>13}")
    for r in rows:
        extra = "" if r["dropped"] is None else f"   ({r['dropped']} view records dropped)"
        print(
            f"{r['pacing']:<14}{r['evaluations']:>7}{r['motion']:>11.2f}{r['wall']:>10.2f}"
            f"{r['wall'] / r['motion']:>13.4f}{extra}"
        )
    print("target <= 1.05 (the paper's hardware run: about 1.33)")
    if args.view:
        for off, on in zip(rows[::2], rows[1::2], strict=True):
            change = (on["wall"] / on["motion"]) / (off["wall"] / off["motion"]) - 1
            print(
                f"{off['pacing']}: the view changes wall/motion by {100 * change:+.2f} % "
                "(target within 1 %)"
            )


if __name__ == "__main__":
    main()
