"""Tracker accuracy and speed on rendered frames with known poses.

Poses are spread uniformly over the whole 750 mm cage (the robot's centre at least 65 mm
from a wall, i.e. the robot touching it) with headings uniform over the full circle. Each
frame is rendered by the simulated overhead camera (1280 x 720, lens distortion, blur,
noise, lighting changes) and measured by the tracker; errors are against the pose drawn.

Rows: the default tracker on single frames and on measurements (tags.frames_per_measurement
frames, combined), and variants that show what each part buys. Speed is CPU time of
detection + pose per frame on one core (time.process_time, one detector thread), both for a
whole-frame search (a new, unrelated pose every frame) and for tracking (a robot moving
slowly, searched in windows around its last position).

Usage: python benchmarks/tracker.py [--frames N] [--write]
Prints the table; with --write also puts it into docs/benchmarks.md under "## Tracker"
(replacing that section only).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import platform
import sys
import time
from pathlib import Path

import numpy as np

from hsagait.config import RobotConfig, load_config
from hsagait.interfaces import Pose, wrap_angle
from hsagait.sim.camera import SimCamera
from hsagait.tracking import Tracker
from hsagait.tracking.frames import Frame
from hsagait.tracking.tracker import FramePose, combine

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "benchmarks.md"


def spread_poses(config: RobotConfig, n: int, seed: int) -> list[Pose]:
    rng = np.random.default_rng(seed)
    cx, cy = config.workspace.center
    half = config.workspace.size / 2 - 0.065
    return [
        Pose(
            cx + rng.uniform(-half, half),
            cy + rng.uniform(-half, half),
            rng.uniform(-math.pi, math.pi),
            0.0,
        )
        for _ in range(n)
    ]


def errors(poses: list[Pose], got: list[FramePose | Pose | None]) -> dict[str, float]:
    pos, head = [], []
    for truth, p in zip(poses, got, strict=True):
        if p is None:
            continue
        pos.append(math.hypot(p.x - truth.x, p.y - truth.y))
        head.append(abs(wrap_angle(p.theta - truth.theta)))
    pos_a, head_a = np.array(pos) * 1000, np.degrees(np.array(head))
    return {
        "rms_mm": float(np.sqrt(np.mean(pos_a**2))) if len(pos) else math.nan,
        "max_mm": float(pos_a.max()) if len(pos) else math.nan,
        "rms_deg": float(np.sqrt(np.mean(head_a**2))) if len(head) else math.nan,
        "max_deg": float(head_a.max()) if len(head) else math.nan,
        "rate": len(pos) / len(poses),
    }


def single_frames(
    config: RobotConfig, camera: SimCamera, poses: list[Pose], **tracker_kw: bool
) -> tuple[dict[str, float], float]:
    tracker = Tracker(config, **tracker_kw)
    images = [camera.render(p, i) for i, p in enumerate(poses)]
    got: list[FramePose | None] = []
    cpu = time.process_time()
    for i, image in enumerate(images):
        got.append(tracker.process(Frame(image, i / 15)).pose)
    cpu = time.process_time() - cpu
    return errors(poses, got), len(images) / cpu


def measurements(config: RobotConfig, camera: SimCamera, poses: list[Pose]) -> dict[str, float]:
    tracker = Tracker(config)
    n = config.tags.frames_per_measurement
    got: list[Pose | None] = []
    index = 0
    for p in poses:
        frames = []
        for _ in range(n):
            result = tracker.process(Frame(camera.render(p, index), index / 15))
            index += 1
            if result.pose is not None:
                frames.append(result.pose)
        got.append(combine(frames, n).pose if frames else None)
    return errors(poses, got)


def tracking_speed(config: RobotConfig, camera: SimCamera, frames: int) -> float:
    """Frames/s while following a robot walking slowly along a loop (windowed search)."""
    cx, cy = config.workspace.center
    images = [
        camera.render(
            Pose(cx + 0.25 * math.cos(i * 0.004), cy + 0.25 * math.sin(i * 0.004), i * 0.003, 0), i
        )
        for i in range(frames)
    ]
    tracker = Tracker(config)
    tracker.process(Frame(images[0], 0.0))
    cpu = time.process_time()
    for i, image in enumerate(images[1:], 1):
        tracker.process(Frame(image, i / 15))
    return (len(images) - 1) / (time.process_time() - cpu)


def with_tilt(config: RobotConfig, tilt: tuple[float, float]) -> RobotConfig:
    """The simulated mount tilted by ``tilt``, and the tracker told so."""
    camera = dataclasses.replace(config.sim.camera, tilt=tilt)
    return dataclasses.replace(
        config, sim=dataclasses.replace(config.sim, camera=camera)
    ).with_sim_camera()


def run(n: int) -> tuple[list[tuple[str, dict[str, float], str]], dict[str, float]]:
    # The tracker reads the rendered frames with the simulated camera's own (exact) lens.
    config = load_config(search_cwd=False).with_sim_camera()
    poses = spread_poses(config, n, seed=1)
    camera = SimCamera(config, None, None)  # type: ignore[arg-type]
    rows: list[tuple[str, dict[str, float], str]] = []
    base, cold_fps = single_frames(config, camera, poses)
    rows.append(("default, single frames", base, "the tracker as shipped"))
    rows.append(
        (
            f"default, measurements of {config.tags.frames_per_measurement} frames",
            measurements(config, camera, poses[: max(n // 2, 1)]),
            "what search and trace see",
        )
    )
    raw, _ = single_frames(config, camera, poses, refine=False)
    rows.append(("detector corners, no edge refit", raw, "pupil-apriltags corners only"))
    blurred = SimCamera(config, None, None, blur=1.0)  # type: ignore[arg-type]
    rows.append(
        ("blur 1.0 px", single_frames(config, blurred, poses)[0], "softer focus (default 0.7 px)")
    )
    tilt = (math.radians(0.5), math.radians(-0.3))
    tilted_config = with_tilt(config, tilt)
    tilted = SimCamera(tilted_config, None, None)  # type: ignore[arg-type]
    rows.append(
        (
            "mount tilted 0.5°/0.3°, camera.tilt set",
            single_frames(tilted_config, tilted, poses)[0],
            "tilt known",
        )
    )
    rows.append(
        (
            "mount tilted 0.5°/0.3°, camera.tilt 0",
            single_frames(config, tilted, poses)[0],
            "tilt not configured",
        )
    )
    speed = {"search_fps": cold_fps, "tracking_fps": tracking_speed(config, camera, min(n, 300))}
    return rows, speed


def table(rows: list[tuple[str, dict[str, float], str]], speed: dict[str, float], n: int) -> str:
    lines = [
        "| case | position RMS mm | position max mm | heading RMS ° | heading max ° "
        "| detected | note |",
        "|---|---:|---:|---:|---:|---:|---|",
    ]
    for name, e, note in rows:
        lines.append(
            f"| {name} | {e['rms_mm']:.3f} | {e['max_mm']:.3f} | {e['rms_deg']:.4f} | "
            f"{e['max_deg']:.4f} | {100 * e['rate']:.1f} % | {note} |"
        )
    lines += [
        "",
        "| speed (detection + pose, 1280 × 720, one core) | frames/s |",
        "|---|---:|",
        f"| whole-frame search (new pose every frame) | {speed['search_fps']:.0f} |",
        f"| tracking (windows around the last position) | {speed['tracking_fps']:.0f} |",
    ]
    return "\n".join(lines)


def write_section(body: str) -> None:
    from hsagait.fileio import write_markdown_section

    write_markdown_section(DOC, "Tracker", body, "Benchmarks")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=400, help="poses (frames) per row")
    parser.add_argument(
        "--write",
        action="store_true",
        help='also write the table into docs/benchmarks.md ("## Tracker")',
    )
    args = parser.parse_args()
    if args.frames < 10:
        sys.exit("error: --frames must be at least 10")
    started = time.perf_counter()
    rows, speed = run(args.frames)
    body = table(rows, speed, args.frames)
    print(body)
    took = time.perf_counter() - started
    machine = platform.processor() or platform.machine()
    targets = (
        f"Targets: position RMS ≤ 0.5 mm, heading RMS ≤ 0.1°, ≥ 60 frames/s. "
        f"{args.frames} poses over the whole 750 mm cage, all headings; seeded "
        f"(`python benchmarks/tracker.py --frames {args.frames} --write`, {took:.0f} s, "
        f"{machine}, Python {platform.python_version()})."
    )
    print(targets)
    if args.write:
        write_section(targets + "\n\n" + body + "\n\n" + EXPLAIN)
        print(f"wrote the Tracker section of {DOC}")


EXPLAIN = """\
The camera hangs 1.2 m over the cage centre (fx = fy = 1000 px, mild barrel distortion),
so a 55 mm tag spans about 46 px and one pixel is about 1.1 mm on the table. Positions are
the robot's tracking point on the plane of its tag, 60 mm above the table. Errors grow with
the distance from the origin tag (which sits just outside the cage's -x wall), since the
table frame's rotation comes from that one small tag; its corners are averaged over the
frames seen so far. What remains is systematic (the origin tag's residual corner bias), so
averaging 3 frames per measurement (on the first half of the poses) narrows the spread and
the maximum but not the RMS. "camera.tilt 0" shows why the mount tilt belongs in the config: a
half-degree tilt that the tracker does not know warps the far side of the cage by
millimetres. Speeds are CPU time (`time.process_time`), so other load on the machine does
not count against them."""


if __name__ == "__main__":
    main()
