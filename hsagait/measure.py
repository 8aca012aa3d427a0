"""Repeated velocity measurement of a gait: mean and spread per cycle, stored in the gait file.

``repeats`` evaluations of ``cycles`` cycles each are played back to back (the end pose of one
is the start pose of the next). Before each one the robot must be at least
``workspace.margin`` from the cage wall; if it is not, ``recover`` is called (the simulator
carries the robot back to the centre; on hardware the CLI asks the user to), else the
measurement stops with an error. The robot is left at neutral on every exit path.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path

from hsagait.errors import GaitError, RigError, check_whole
from hsagait.evaluate import Measurement, evaluate, measure_pose
from hsagait.gait import Gait, Velocity, save_with_backup
from hsagait.rig import NEUTRAL, Pose, Rig

Recover = Callable[[Pose], None]


def velocity_from(measurements: Sequence[Measurement], step_delay: float) -> Velocity:
    """Mean and sample standard deviation of the per-cycle velocities of ``measurements``."""
    if not measurements:
        raise GaitError("no measurements to summarise")
    n = len(measurements)
    mean = [sum(m.per_cycle[a] for m in measurements) / n for a in range(3)]
    if n > 1:
        std = [
            math.sqrt(sum((m.per_cycle[a] - mean[a]) ** 2 for m in measurements) / (n - 1))
            for a in range(3)
        ]
    else:
        std = [0.0, 0.0, 0.0]
    return Velocity(
        mean=(mean[0], mean[1], mean[2]),
        std=(std[0], std[1], std[2]),
        cycles=measurements[0].cycles,
        repeats=n,
        step_delay=step_delay,
    )


def measure_gait(
    rig: Rig,
    gait: Gait,
    *,
    cycles: int,
    repeats: int,
    step_delay: float,
    settle_time: float = 0.0,
    recover: Recover | None = None,
) -> tuple[Velocity, list[Measurement]]:
    """Play ``repeats`` x ``cycles`` cycles of ``gait``; return its velocity and each run."""
    check_whole("--cycles", cycles, GaitError)
    check_whole("--repeats", repeats, GaitError)
    if not step_delay > 0:
        raise GaitError(f"step delay: value {step_delay!r} must be greater than 0 seconds")
    workspace = rig.config.workspace
    runs: list[Measurement] = []
    try:
        start = measure_pose(rig, settle_time)
        for _ in range(repeats):
            if workspace.distance_to_wall(start.x, start.y) < workspace.margin:
                if recover is None:
                    raise RigError(
                        f"robot at ({start.x:.3f}, {start.y:.3f}) is within "
                        f"{workspace.margin:g} m of the cage wall (workspace.margin); "
                        "move it to the centre and measure again"
                    )
                rig.robot.apply(NEUTRAL)
                recover(start)
                start = measure_pose(rig, settle_time)
            m = evaluate(rig, gait, cycles, step_delay, start=start, settle_time=settle_time)
            runs.append(m)
            start = m.end
    finally:
        rig.robot.apply(NEUTRAL)
    return velocity_from(runs, step_delay), runs


def store_velocity(path: Path, gait: Gait, velocity: Velocity) -> tuple[Gait, Path | None]:
    """Write ``velocity`` into the gait file at ``path`` (atomically), the previous version
    kept in ``<folder>/.history/`` as the search does; return the new gait and that copy."""
    updated = gait.with_(velocity=velocity)
    backup = save_with_backup(updated, path)
    return updated, backup
