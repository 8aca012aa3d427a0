"""Deadline-scheduled stepping: step k of a run starts at t0 + k * step_delay on the rig's clock.

Sleeping until absolute deadlines (never ``sleep(step_delay)`` in a loop) means time spent
sending a frame or stepping physics never accumulates into drift, and on the simulator the
clock *is* the physics time, so playback is exact and as fast as the CPU allows.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from hsagait.errors import GaitError, check_whole
from hsagait.gait import Step, check_step_delay
from hsagait.rig import Rig

StepObserver = Callable[[int, float], None]
CycleCheck = Callable[[int], None]  # cycles done; may raise to stop at that cycle boundary


def check_run(cycles: int, step_delay: float) -> None:
    """Refuse zero or negative cycles, or a step delay out of range."""
    check_whole("cycles", cycles, GaitError)
    check_step_delay(step_delay)


def play_steps(
    rig: Rig,
    steps: Sequence[Step],
    cycles: int,
    step_delay: float,
    *,
    on_step: StepObserver | None = None,
    on_cycle: CycleCheck | None = None,
) -> float:
    """Play ``steps`` ``cycles`` times; return the clock time at the end of the last step.

    ``on_cycle(done)`` is called at the boundary after cycle ``done`` (its last step has had
    its time, the next cycle not begun), as a run's end pose is read; the time it takes (a
    pose reading waits for a camera frame) is a pause there: the schedule of the steps after
    it moves on by as much, so no step is cut short. What it raises stops the run at that
    boundary (the caller leaves the robot safe)."""
    check_run(cycles, step_delay)
    clock = rig.clock
    t0 = clock.now()
    k = 0
    for cycle in range(cycles):
        for index, step in enumerate(steps):
            deadline = t0 + k * step_delay
            clock.sleep_until(deadline)
            if index == 0 and cycle > 0 and on_cycle is not None:
                before = clock.now()
                on_cycle(cycle)
                pause = clock.now() - before
                if pause > 0:
                    t0 += pause
                    deadline += pause
            rig.robot.apply(step)
            if on_step is not None:
                on_step(k, deadline)
            k += 1
    end = t0 + k * step_delay
    clock.sleep_until(end)
    return end
