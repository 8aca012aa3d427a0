"""The 30 cm N, curves and goto, closed and open loop, on the simulated robot fresh and worn.

Run: python benchmarks/trace.py [--gaits gaits] [--hours 2] [--size 0.3] [--seed 0]
     [--sections n,shapes,goto] [--pose tracker|truth] [--plots DIR | --write] [--markdown]

**n**: for each robot (fresh, then the same seed aged by ``--hours`` simulated hours of wear
with ``SimRobot.age``) and each mode (closed loop with the predictive controller, the
threshold scheduler and the paper's rule; open loop, primary-only and model plans), a fresh
simulated robot is set down at the N's first point
facing along its first stroke (as an operator would place it), and the N, centred in the
cage, is traced with the library in ``--gaits``. Prints one row per run: RMS and max
cross-track error, final position error, the share of the path's length covered, duration
(simulated seconds), corrective gaits (count and cycles), wall time, and whether the run
stopped early (e.g. at the cage margin). Writes one PNG per robot with the target, the
closed-loop and the (primary-only) open-loop paths: into ``--plots DIR``, into docs/img with
``--write`` (the figures docs/tracing.md shows), else into a new temporary folder. Errors
are of the pose the tracer used (the default config measures the simulated robot through
the rendered camera and the AprilTag tracker, ``sim.pose: tracker``).
"""

from __future__ import annotations

import argparse
import math
import random
import re
import tempfile
import time
from pathlib import Path

import numpy as np

from hsagait.config import load_config
from hsagait.factory import make_rig
from hsagait.library import shipped_folder
from hsagait.trace import (
    TraceResult,
    TraceStopped,
    letter,
    load_library,
    trace_open_loop,
)
from hsagait.trace.controllers import PAPER, PREDICTIVE, THRESHOLD, check_path_for, trace
from hsagait.trace.log import PoseLog
from hsagait.trace.navigate import Navigator
from hsagait.trace.paths import Polyline, check_in_workspace, place
from hsagait.trace.plots import plot_trace
from hsagait.trace.shapes import shape

REPO = Path(__file__).resolve().parents[1]


def run_one(config, path, library, hours: float, mode: str):  # type: ignore[no-untyped-def]
    rig = make_rig(config)
    try:
        if hours > 0:
            rig.sim.age(hours)  # type: ignore[attr-defined]
        heading = math.atan2(path[1][1] - path[0][1], path[1][0] - path[0][0])
        rig.sim.world.place(path[0], heading)
        t0 = time.perf_counter()
        try:
            if mode in ("open", "model"):
                plan = "primary" if mode == "open" else "model"
                result = trace_open_loop(rig, path, library, plan=plan)
            else:
                result = trace(rig, path, library, controller=mode)
        except TraceStopped as stop:
            result = stop.result
        return result, time.perf_counter() - t0
    finally:
        rig.close()


MODES = {
    PREDICTIVE: "closed, predictive",
    THRESHOLD: "closed, threshold",
    PAPER: "closed, paper's rule",
    "open": "open loop",
    "model": "open loop, model plan",
}
PLOTTED = (PREDICTIVE, PAPER, "open")
SHAPES = (("circle", 0.15), ("figure8", None), ("S", None))


# A pose farther than this from the path does not advance the progress: a robot that strayed
# or ran past the path's end has not got through that part (the projection of a pose far
# beyond the last point would otherwise count as reaching it). Twice the drift tolerance.
NEAR_PATH = 0.10  # m


def covered(result: TraceResult) -> float:
    """Fraction of the path's length the run got through before it ended (or stopped): the
    robot's progress along the target polyline, followed pose by pose and only forwards (the
    nearest of the edges from the current one to 5 cm ahead), so that neither an acute corner
    nor a figure-8's crossing is taken for an earlier part of the path; only poses within
    ``NEAR_PATH`` of the path count."""
    rows = [r for r in result.log.rows if r.phase == "path"]
    points = np.array(result.log.path, dtype=float)
    a, d = points[:-1], points[1:] - points[:-1]
    length = np.linalg.norm(d, axis=1)
    s0 = np.concatenate([[0.0], np.cumsum(length)[:-1]])
    total = float(length.sum())
    if not rows or total == 0:
        return 0.0
    edge, progress = 0, 0.0
    for row in rows:
        xy = np.array([row.pose.x, row.pose.y])
        ahead = [k for k in range(edge, len(a)) if k <= edge + 1 or s0[k] <= progress + 0.05]
        best = None
        for k in ahead:
            along = float(np.clip((xy - a[k]) @ d[k] / length[k], 0.0, length[k]))
            gap = float(np.linalg.norm(xy - (a[k] + along * d[k] / length[k])))
            if best is None or gap < best[0]:
                best = (gap, k, along)
        assert best is not None
        gap, k, along = best
        if gap > NEAR_PATH:
            continue
        edge = k
        progress = max(progress, float(s0[edge]) + along)
    return min(progress / total, 1.0)


def _short(reason: str | None) -> str:
    """A stop reason for a table cell."""
    if reason is None:
        return "-"
    wall = re.match(r"robot at \(([^)]*)\) came within", reason)
    if wall:
        return f"cage margin at ({wall.group(1)})"
    return reason if len(reason) <= 60 else reason[:57] + "..."


def plots_folder(explicit: Path | None, write: bool) -> Path:
    """Where the PNGs go: ``--plots DIR``, docs/img with ``--write``, else a new temp folder
    (a benchmark run never rewrites the docs unless asked to)."""
    if explicit is not None:
        explicit.mkdir(parents=True, exist_ok=True)
        return explicit
    if write:
        return REPO / "docs" / "img"
    return Path(tempfile.mkdtemp(prefix="hsagait-trace-benchmark-"))


def table(header: tuple[str, ...], rows: list[tuple[str, ...]], markdown: bool) -> None:
    if markdown:
        print("| " + " | ".join(header) + " |")
        print("|" + "---|" * len(header))
        for row in rows:
            print("| " + " | ".join(row) + " |")
        return
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(header)]
    print("  ".join(h.ljust(w) for h, w in zip(header, widths, strict=True)))
    for row in rows:
        print("  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)))


HEADER = (
    "robot",
    "mode",
    "RMS xtrack mm",
    "max xtrack mm",
    "final err mm",
    "covered %",
    "duration s",
    "corrections",
    "corr. cycles",
    "wall s",
    "stopped",
)


def row_of(label: str, name: str, result: TraceResult, wall: float) -> tuple[str, ...]:
    s = result.summary
    return (
        label,
        name,
        f"{1000 * s.rms_cross_track:.1f}",
        f"{1000 * s.max_cross_track:.1f}",
        f"{1000 * s.final_error:.1f}",
        f"{100 * covered(result):.0f}",
        f"{s.duration:.0f}",
        str(s.corrections),
        str(s.correction_cycles),
        f"{wall:.1f}",
        _short(s.stopped),
    )


def robots(hours: float) -> tuple[tuple[str, float], ...]:
    return (("fresh", 0.0), (f"worn {hours:g} h", hours))


def n_section(config, library, args, plots: Path) -> None:  # type: ignore[no-untyped-def]
    path = place(letter("N", args.size), "center", config.workspace)
    check_in_workspace(path, config.workspace, "N")
    rows = []
    for label, hours in robots(args.hours):
        logs: list[tuple[str, PoseLog]] = []
        durations = {}
        for mode, name in MODES.items():
            result, wall = run_one(config, path, library, hours, mode)
            durations[mode] = result.summary.duration
            if mode in PLOTTED:
                logs.append((name, result.log))
            rows.append(row_of(label, name, result, wall))
        ratio = durations[PREDICTIVE] / max(durations[PAPER], 1e-9)
        print(f"{label}: predictive takes {ratio:.2f}x the paper's rule's duration")
        png = plots / f"trace-n-{'fresh' if hours == 0 else 'worn'}.png"
        title = f"{args.size * 100:.0f} cm N, {label} simulated robot (seed {args.seed})"
        plot_trace(logs, png, config.workspace, title)
        print(f"plot: {png}")
    table(HEADER, rows, args.markdown)


def shapes_section(config, library, args, plots: Path) -> None:  # type: ignore[no-untyped-def]
    rows = []
    for name, size in SHAPES:
        path: Polyline = place(shape(name, size), "center", config.workspace)
        check_in_workspace(path, config.workspace, name)
        check_path_for(PREDICTIVE, path, library, name)
        for label, hours in robots(args.hours):
            result, wall = run_one(config, path, library, hours, PREDICTIVE)
            rows.append(row_of(label, name, result, wall))
            png = plots / f"trace-{name}-{'fresh' if hours == 0 else 'worn'}.png"
            title = f"{name}, {label} simulated robot (seed {args.seed})"
            plot_trace([(name, result.log)], png, config.workspace, title)
            print(f"plot: {png}")
    table(HEADER, rows, args.markdown)


def goto_section(config, library, args) -> None:  # type: ignore[no-untyped-def]
    rng = random.Random(args.seed)
    ws = config.workspace
    cx, cy = ws.center
    half = ws.size / 2 - ws.margin - 0.02  # starts and targets a little inside the margin
    rows = []
    for k in range(10):
        start = (cx + rng.uniform(-half, half), cy + rng.uniform(-half, half))
        start_heading = rng.uniform(-math.pi, math.pi)
        target = (cx + rng.uniform(-half, half), cy + rng.uniform(-half, half))
        heading = rng.uniform(-math.pi, math.pi)
        rig = make_rig(config)
        t0 = time.perf_counter()
        try:
            rig.sim.world.place(start, start_heading)  # type: ignore[attr-defined]
            try:
                with Navigator(rig, library) as nav:
                    arrival = nav.goto(*target, heading)
                cells = (
                    f"{1000 * arrival.position_error:.1f}",
                    f"{arrival.heading_error:.3f}",
                    f"{arrival.duration:.0f}",
                    "-",
                )
            except TraceStopped as stop:
                cells = ("-", "-", "-", _short(stop.result.summary.stopped))
        finally:
            rig.close()
        rows.append(
            (
                str(k + 1),
                f"({start[0]:.3f}, {start[1]:.3f}, {start_heading:+.2f})",
                f"({target[0]:.3f}, {target[1]:.3f}, {heading:+.2f})",
                f"{1000 * math.dist(start, target):.0f}",
                *cells,
                f"{time.perf_counter() - t0:.1f}",
            )
        )
    header = (
        "#",
        "start (x, y, θ)",
        "target (x, y, θ)",
        "distance mm",
        "position err mm",
        "heading err rad",
        "duration s",
        "stopped",
        "wall s",
    )
    table(header, rows, args.markdown)


SECTIONS = ("n", "shapes", "goto")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gaits", type=Path, default=shipped_folder())
    parser.add_argument("--hours", type=float, default=2.0, help="simulated hours of wear")
    parser.add_argument("--size", type=float, default=0.30, help="N height (m)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--sections", default=",".join(SECTIONS), help=f"comma-separated: {', '.join(SECTIONS)}"
    )
    parser.add_argument("--pose", choices=("tracker", "truth"), default="tracker")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--plots", type=Path, default=None, help="folder for the PNGs")
    where.add_argument(
        "--write", action="store_true", help="write the PNGs into docs/img (the docs' figures)"
    )
    parser.add_argument("--markdown", action="store_true", help="print Markdown tables")
    args = parser.parse_args()
    sections = [s.strip() for s in args.sections.split(",") if s.strip()]
    unknown = sorted(set(sections) - set(SECTIONS))
    if unknown:
        parser.error(f"--sections: unknown {', '.join(unknown)}; allowed: {', '.join(SECTIONS)}")

    config = (
        load_config(search_cwd=False).with_robot("sim").with_sim(seed=args.seed, pose=args.pose)
    )
    library = load_library(args.gaits, config)
    print(f"poses: {args.pose}; gaits in {args.gaits}:")
    for name, gait in library.gaits.items():
        made = gait.provenance
        print(
            f"  {name}: {made.get('command', '?')} {made.get('method', '')} on {made.get('robot')}"
            f" seed {made.get('seed')}, {made.get('evaluations')} evaluations,"
            f" {made.get('rounds')} rounds, {made.get('date')}"
        )
    plots = plots_folder(args.plots, args.write)
    if "n" in sections:
        n_section(config, library, args, plots)
    if "shapes" in sections:
        shapes_section(config, library, args, plots)
    if "goto" in sections:
        goto_section(config, library, args)


if __name__ == "__main__":
    main()
