"""The simulated rig measuring through the rendered camera and the tracker, against truth."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from hsagait.config import RobotConfig
from hsagait.evaluate import evaluate
from hsagait.factory import make_rig
from hsagait.gait import gait_from_pairs, neutral_pairs
from hsagait.interfaces import Pose, PoseSource, wrap_angle
from hsagait.reward import preset
from hsagait.rig import Rig
from hsagait.search import SearchPlan, run_search
from hsagait.search.methods import PAPER
from hsagait.sim.camera import SimCamera
from hsagait.tracking import TrackedPoseSource
from tests.fakes import RecordingClock


def test_sim_camera_does_not_import_the_tracker() -> None:
    code = "import sys, hsagait.sim.camera; print('hsagait.tracking' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_sim_camera_is_seeded_and_paced_by_the_clock(config) -> None:  # type: ignore[no-untyped-def]
    clock = RecordingClock(start=1.0)

    class Still:
        def pose(self) -> Pose:
            return Pose(0.5, 0.0, 0.0, clock.now())

    a = SimCamera(config, Still(), clock)
    frames = [a.read() for _ in range(3)]
    assert [f.t for f in frames] == pytest.approx([1.0, 1.0 + 1 / 15, 1.0 + 2 / 15])
    assert frames[0].image.shape == (720, 1280) and frames[0].image.dtype == np.uint8
    b = SimCamera(config, Still(), RecordingClock(start=1.0))
    assert np.array_equal(b.read().image, frames[0].image)  # same seed, same frame
    assert not np.array_equal(frames[0].image, frames[1].image)  # fresh noise per frame
    other = SimCamera(config.with_sim(seed=4), Still(), RecordingClock(start=1.0))
    assert not np.array_equal(other.read().image, frames[0].image)


def tracked(config: RobotConfig, seed: int = 0) -> Rig:
    return make_rig(config.with_sim(pose="tracker", seed=seed))


def test_tracker_rig_measures_like_the_truth(config) -> None:  # type: ignore[no-untyped-def]
    with tracked(config) as rig:
        assert isinstance(rig.poses, TrackedPoseSource) and rig.truth is not None
        gait = gait_from_pairs(
            config,
            {
                "A": ("extend", "tilt_front"),
                "B": ("contract", "tilt_back"),
                "C": ("extend", "tilt_front"),
                "D": ("contract", "tilt_back"),
            },
        )
        start_truth = rig.truth.pose()
        m = evaluate(rig, gait, 3, 0.1)
        end_truth = rig.truth.pose()
    assert math.hypot(m.start.x - start_truth.x, m.start.y - start_truth.y) < 0.5e-3
    assert math.hypot(m.end.x - end_truth.x, m.end.y - end_truth.y) < 0.5e-3
    dx, dy, dth = end_truth.relative_to(start_truth)
    assert m.per_cycle[0] == pytest.approx(dx / 3, abs=0.3e-3)
    assert m.per_cycle[1] == pytest.approx(dy / 3, abs=0.3e-3)
    assert m.per_cycle[2] == pytest.approx(dth / 3, abs=math.radians(0.1))


class FrameTimedTruth:
    """A perfect tracker: ground truth averaged over the camera's frame ticks, exactly as the
    tracker measures (same frames, same sim time line), without any image or detection."""

    def __init__(self, truth: PoseSource, rig: Rig) -> None:
        self.truth = truth
        self.clock = rig.clock
        self.frames = rig.config.tags.frames_per_measurement
        self.period = 1.0 / rig.config.sim.camera.fps
        self.last = -math.inf

    def close(self) -> None:
        """Nothing to release."""

    def pose(self) -> Pose:
        seen = []
        for _ in range(self.frames):
            tick = math.ceil(self.clock.now() / self.period - 1e-9) * self.period
            if tick <= self.last + 1e-9:
                tick = self.last + self.period
            self.clock.sleep_until(tick)
            self.last = tick
            seen.append(self.truth.pose())
        heading = seen[0].theta + float(
            np.mean([wrap_angle(p.theta - seen[0].theta) for p in seen])
        )
        return Pose(
            float(np.mean([p.x for p in seen])),
            float(np.mean([p.y for p in seen])),
            wrap_angle(heading),
            float(np.mean([p.t for p in seen])),
        )


def plan(tmp: Path, config: RobotConfig, name: str) -> SearchPlan:
    return SearchPlan(
        reward=preset("forward"),
        cycles=1,
        step_delay=0.1,
        settle_time=0.0,
        start=neutral_pairs(config),
        rounds=1,
        legs=config.legs,
        primitives=config.primitive_names,
        out=tmp / name / "forward.yaml",
        log=tmp / name / "forward.jsonl",
        measure_cycles=1,
        measure_repeats=1,
        method=PAPER,
    )


@pytest.mark.slow
def test_search_finds_the_same_gait_through_the_tracker(tmp_path: Path, config) -> None:  # type: ignore[no-untyped-def]
    (tmp_path / "truth").mkdir()
    (tmp_path / "tracker").mkdir()
    with make_rig(config.with_sim(pose="truth")) as base:
        assert base.truth is not None
        rig = base.with_(poses=FrameTimedTruth(base.truth, base))
        by_truth = run_search(rig, plan(tmp_path, config, "truth"))
    with tracked(config) as rig:
        by_tracker = run_search(rig, plan(tmp_path, config, "tracker"))
    assert by_tracker.result.evaluations == by_truth.result.evaluations == 196
    assert by_tracker.result.pairs == by_truth.result.pairs
    assert by_tracker.result.reward == pytest.approx(by_truth.result.reward, rel=0.05, abs=1e-3)


def test_sim_camera_renders_any_allowed_seed(config) -> None:  # type: ignore[no-untyped-def]
    """OpenCV's RNG takes a C int; seeds up to sim.seed's bound of 1 000 000 must all work."""
    from hsagait.sim.camera import _cv_seed

    pose = Pose(0.3, 0.05, 0.4, 0.0)
    big = [SimCamera(config, None, None, seed=1_000_000).render(pose, 3) for _ in range(2)]  # type: ignore[arg-type]
    assert np.array_equal(big[0], big[1])  # still deterministic
    other = SimCamera(config, None, None, seed=999_999).render(pose, 3)  # type: ignore[arg-type]
    assert not np.array_equal(big[0], other)
    assert all(0 <= _cv_seed(s, k) < 2**31 for s in (0, 271_000, 1_000_000) for k in (0, 1))
    assert _cv_seed(5, 1) == 5 * 7919 + 18  # seeds that always fitted keep their images
