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
) -> float:
    """Play ``steps`` ``cycles`` times; return the clock time at the end of the last step."""
    check_run(cycles, step_delay)
    clock = rig.clock
    t0 = clock.now()
    k = 0
    for _ in range(cycles):
        for step in steps:
            deadline = t0 + k * step_delay
            clock.sleep_until(deadline)
            rig.robot.apply(step)
            if on_step is not None:
                on_step(k, deadline)
            k += 1
    end = t0 + k * step_delay
    clock.sleep_until(end)
    return end
