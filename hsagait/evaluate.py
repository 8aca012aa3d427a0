"""Play a gait and measure it: displacement per cycle in the body frame at the start, and the
mean and spread of repeated measurements."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from hsagait.errors import GaitError
from hsagait.gait import Gait, Velocity
from hsagait.interfaces import Pose
from hsagait.player import check_run, play_steps
from hsagait.rig import Rig


@dataclass(frozen=True)
class Measurement:
    """One evaluation: poses at both boundaries and the per-cycle body-frame displacement."""

    start: Pose
    end: Pose
    cycles: int
    step_delay: float
    per_cycle: tuple[float, float, float]  # m, m, rad per gait cycle, body frame at start
    steps_per_cycle: int

    def in_body_lengths(self, body_length: float) -> tuple[float, float, float]:
        """(x BL, y BL, theta rad) per cycle."""
        x, y, th = self.per_cycle
        return (x / body_length, y / body_length, th)

    @property
    def cycle_time(self) -> float:
        return self.steps_per_cycle * self.step_delay

    @property
    def speed_mm_s(self) -> tuple[float, float]:
        """(x, y) in mm/s."""
        x, y, _ = self.per_cycle
        return (1000 * x / self.cycle_time, 1000 * y / self.cycle_time)


def measure_pose(rig: Rig, settle_time: float = 0.0) -> Pose:
    """Wait ``settle_time`` on the rig's clock, then read one pose."""
    if settle_time > 0:
        rig.clock.sleep_until(rig.clock.now() + settle_time)
    return rig.poses.pose()


def evaluate(
    rig: Rig,
    gait: Gait,
    cycles: int,
    step_delay: float,
    *,
    start: Pose | None = None,
    settle_time: float = 0.0,
) -> Measurement:
    """Measure (or take ``start``), play ``cycles`` cycles, measure again.

    Passing the previous evaluation's ``end`` as ``start`` gives one measurement per boundary.
    """
    check_run(cycles, step_delay)
    if start is None:
        start = measure_pose(rig, settle_time)
    play_steps(rig, gait.steps, cycles, step_delay)
    end = measure_pose(rig, settle_time)
    return measurement(start, end, cycles, step_delay, len(gait.steps))


def measurement(
    start: Pose, end: Pose, cycles: int, step_delay: float, steps_per_cycle: int
) -> Measurement:
    """The measurement of ``cycles`` cycles played from ``start`` to ``end``."""
    dx, dy, dth = end.relative_to(start)
    return Measurement(
        start=start,
        end=end,
        cycles=cycles,
        step_delay=step_delay,
        per_cycle=(dx / cycles, dy / cycles, dth / cycles),
        steps_per_cycle=steps_per_cycle,
    )


def velocity_from(measurements: Sequence[Measurement], step_delay: float) -> Velocity:
    """Mean and sample standard deviation of the per-cycle velocities of ``measurements``
    (the deviation is None, unknown, for a single measurement)."""
    if not measurements:
        raise GaitError("no measurements to summarise")
    n = len(measurements)
    mean = [sum(m.per_cycle[a] for m in measurements) / n for a in range(3)]
    std: tuple[float, float, float] | None = None  # one run has no spread
    if n > 1:
        sx, sy, sth = (
            math.sqrt(sum((m.per_cycle[a] - mean[a]) ** 2 for m in measurements) / (n - 1))
            for a in range(3)
        )
        std = (sx, sy, sth)
    return Velocity(
        mean=(mean[0], mean[1], mean[2]),
        std=std,
        cycles=measurements[0].cycles,
        repeats=n,
        step_delay=step_delay,
    )
