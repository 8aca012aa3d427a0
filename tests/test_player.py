from __future__ import annotations

import pytest

from hsagait.errors import GaitError
from hsagait.player import play_steps
from tests.fakes import RecordingClock, kinematic_rig


def test_deadlines_do_not_drift_over_1000_steps():
    clock = RecordingClock(start=50.0, lateness=0.003)  # every wake-up 3 ms late
    rig = kinematic_rig(lambda s: (0.0, 0.0, 0.0), clock=clock)
    steps = [(0.5,) * 16, (1.0,) * 16]
    seen: list[tuple[int, float]] = []
    end = play_steps(
        rig, steps, cycles=500, step_delay=0.1, on_step=lambda k, t: seen.append((k, t))
    )
    assert len(rig.robot.applied) == 1000
    assert [k for k, _ in seen] == list(range(1000))
    # Step k is due at exactly t0 + k * delay, however late the previous wake-ups were.
    for k, deadline in seen:
        assert deadline == pytest.approx(50.0 + 0.1 * k, abs=1e-9)
    assert end == pytest.approx(50.0 + 100.0, abs=1e-9)
    # Lateness never accumulates: the clock ends within one wake-up's lateness of the deadline.
    assert clock.now() - end <= 0.003 + 1e-9
    assert rig.robot.applied[1] == (1.0,) * 16


@pytest.mark.parametrize(
    ("cycles", "delay"),
    [(0, 0.1), (-1, 0.1), (1, 0.0), (1, -0.2), (1, float("inf")), (1, float("nan")), (1, 1e9)],
)
def test_zero_or_negative_runs_are_refused(cycles, delay):
    rig = kinematic_rig(lambda s: (0.0, 0.0, 0.0))
    with pytest.raises(GaitError):
        play_steps(rig, [(0.5,) * 16], cycles=cycles, step_delay=delay)
    assert rig.robot.applied == []
