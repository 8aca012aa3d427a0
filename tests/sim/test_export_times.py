"""The times a recording writes (hsagait.export.record) checked against the simulator's
clock: a pose carries the time its camera frame was rendered, a command the time it was
sent, and those are the messages' log times."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from hsagait.config import load_config
from hsagait.export.model import CAMERA, POSE, SERVOS, TRUTH, nanoseconds
from hsagait.export.record import Recording
from hsagait.factory import make_sim_rig

mcap_reader = pytest.importorskip("mcap.reader")


def test_recorded_times_are_the_simulators_capture_and_send_times(tmp_path: Path) -> None:
    config = load_config(search_cwd=False)
    period = 1.0 / config.sim.camera.fps
    with Recording(tmp_path / "r.mcap", config) as recording:
        rig = recording.wrap(make_sim_rig(config, tracked=True))
        with rig:
            first = rig.poses.pose()
            sent = [rig.clock.now()]
            rig.robot.apply([0.3] * 16)
            rig.clock.sleep_until(sent[0] + 0.5)
            sent.append(rig.clock.now())
            rig.robot.neutral()
            asked = rig.clock.now()
            second = rig.poses.pose()
            after = rig.clock.now()
    with open(tmp_path / "r.mcap", "rb") as handle:
        items = list(mcap_reader.make_reader(handle).iter_messages())

    def times(topic: str) -> list[int]:
        return [m.log_time for _, c, m in items if c.topic == topic]

    # Each pose is stamped with the frame it was read from: the first frame rendered at or
    # after the time it was asked for (the camera's frames are 1/fps apart on the sim clock).
    assert times(POSE) == [nanoseconds(first.t), nanoseconds(second.t)]
    assert first.t == 0.0 and asked <= second.t < asked + period + 1e-9
    assert second.t == pytest.approx(round(second.t / period) * period, abs=1e-9)
    assert second.t == pytest.approx(after)  # read without letting simulated time pass
    assert times(CAMERA) == times(POSE)  # every frame 0.2 s or more after the last is kept
    assert times(TRUTH) == times(POSE)
    assert times(SERVOS) == [nanoseconds(t) for t in sent]  # when each command was sent
    assert math.isclose(sent[1], 0.5, abs_tol=period)
