"""Repeated velocity measurement, stored back into the gait file."""

from __future__ import annotations

from pathlib import Path

import pytest

from hsagait.config import RobotConfig
from hsagait.errors import GaitError, RigError
from hsagait.gait import load_gait
from hsagait.interfaces import NEUTRAL, Pose
from hsagait.measure import measure_gait, store_velocity
from hsagait.workspace import WorkspacePause
from tests.trace.fakerig import CLEAN, fake_rig, write_library


def test_measure_known_velocity(tmp_path: Path, config: RobotConfig):
    write_library(tmp_path, {"forward": None})
    path = tmp_path / "forward.yaml"
    gait = load_gait(path, config)
    rig, _ = fake_rig(config, dict(CLEAN, forward=(0.003, 0.0005, 0.0)))
    velocity, runs = measure_gait(rig, gait, cycles=5, repeats=4, step_delay=0.1)
    assert len(runs) == 4
    assert velocity.mean == pytest.approx((0.003, 0.0005, 0.0))
    assert velocity.std == pytest.approx((0.0, 0.0, 0.0), abs=1e-9)
    assert (velocity.cycles, velocity.repeats, velocity.step_delay) == (5, 4, 0.1)
    # Back to back: each run starts where the previous ended.
    assert runs[1].start == runs[0].end
    assert rig.robot.applied[-1] == NEUTRAL
    before = path.read_bytes()
    updated, kept = store_velocity(path, gait, velocity, config)
    assert kept is not None and kept.parent == tmp_path / ".history"
    assert kept.read_bytes() == before  # the previous version, as search keeps it
    again = load_gait(path, config)
    assert again == updated
    assert again.velocity == velocity
    assert again.steps == gait.steps


def test_spread_of_a_noisy_gait(tmp_path: Path, config: RobotConfig):
    write_library(tmp_path)
    gait = load_gait(tmp_path / "left.yaml", config)
    rig, _ = fake_rig(config, noise=1.0)
    velocity, _ = measure_gait(rig, gait, cycles=4, repeats=6, step_delay=0.1)
    assert velocity.mean[1] == pytest.approx(0.002, abs=0.001)
    assert 0 < velocity.std[1] < 0.002


def test_near_wall_recovers_or_refuses(tmp_path: Path, config: RobotConfig):
    write_library(tmp_path)
    gait = load_gait(tmp_path / "forward.yaml", config)
    rig, _ = fake_rig(config, dict(CLEAN, forward=(0.02, 0.0, 0.0)), start=Pose(0.2, 0, 0, 0))
    with pytest.raises(RigError, match="cage wall"):
        measure_gait(rig, gait, cycles=2, repeats=5, step_delay=0.1)
    assert rig.robot.applied[-1] == NEUTRAL
    rig, _ = fake_rig(config, dict(CLEAN, forward=(0.02, 0.0, 0.0)), start=Pose(0.2, 0, 0, 0))
    moved = []

    def back_to_centre(pause: WorkspacePause) -> None:
        moved.append(pause.pose)
        rig.robot.x, rig.robot.y = 0.0, 0.0  # type: ignore[attr-defined]

    velocity, _ = measure_gait(
        rig, gait, cycles=2, repeats=5, step_delay=0.1, prompt=back_to_centre
    )
    assert moved and velocity.mean[0] == pytest.approx(0.02)


def test_bad_counts_refused(tmp_path: Path, config: RobotConfig):
    write_library(tmp_path)
    gait = load_gait(tmp_path / "forward.yaml", config)
    rig, _ = fake_rig(config)
    with pytest.raises(GaitError, match="repeats: value 0"):
        measure_gait(rig, gait, cycles=2, repeats=0, step_delay=0.1)


def _measure_with(tmp_path: Path, config: RobotConfig, meanwhile):  # type: ignore[no-untyped-def]
    """Measure forward (4 x 5 cycles) while ``meanwhile(path)`` runs after the gait was loaded
    and before its velocity is stored, as another command would."""
    from hsagait.measure import measure_gaits

    write_library(tmp_path)
    path = tmp_path / "forward.yaml"
    gait = load_gait(path, config)
    rig, _ = fake_rig(config)
    return path, measure_gaits(
        rig, [(path, gait)], cycles=5, repeats=4, step_delay=0.1,
        on_start=lambda p, g, d: meanwhile(p),
    )[0]  # fmt: skip


def test_measure_continues_an_online_estimate_written_meanwhile(
    tmp_path: Path, config: RobotConfig
) -> None:
    """A trace folded 30 cycles into forward's estimate while it was measured: the stored
    estimate continues that one (30 + 19 steady cycles of the 20 measured: the first run
    starts from standing), nothing is lost."""
    from hsagait.adapt import Sample, now, update_online

    def trace(path: Path) -> None:
        sample = Sample((0.001, 0.0, 0.0), 30, False, now())
        saved = update_online(path, load_gait(path, config), [sample], config)
        assert saved.problem is None

    path, result = _measure_with(tmp_path, config, trace)
    assert result.stored and result.problem is None
    after = load_gait(path, config)
    assert after.online is not None and after.online.steady.cycles == 30 + 19
    assert after.velocity == result.velocity


def test_measure_stores_nothing_into_a_gait_re_learned_meanwhile(
    tmp_path: Path, config: RobotConfig
) -> None:
    """The file got other steps while the gait was measured (a maintain elsewhere): the
    measured velocity belongs to the old steps and is not written over the new gait."""
    from hsagait.gait import save_gait

    def relearn(path: Path) -> None:
        gait = load_gait(path, config)
        save_gait(gait.with_(steps=list(reversed(gait.steps))), path)

    path, result = _measure_with(tmp_path, config, relearn)
    assert not result.stored
    assert result.problem is not None and "re-learned meanwhile" in str(result.problem)
    assert load_gait(path, config).velocity != result.velocity


def test_measure_does_not_write_a_gait_another_run_is_writing(
    tmp_path: Path, config: RobotConfig, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A search holds the gait file's output lock (longer than a store waits for it): measure
    names it and stores nothing."""
    import hsagait.measure
    from hsagait.fileio import OutputLock

    monkeypatch.setattr(hsagait.measure, "WRITE_WAIT", 0.1)

    locks: list[OutputLock] = []
    path, result = _measure_with(
        tmp_path, config, lambda p: locks.append(OutputLock.acquire(p, str(p), GaitError))
    )
    locks[0].release()
    assert not result.stored
    assert result.problem is not None and "is being written by" in str(result.problem)
    assert load_gait(path, config).velocity != result.velocity  # the file as it was
