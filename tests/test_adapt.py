"""Online gait velocities (hsagait/adapt.py): the estimator, drift detection, and the one
function that writes the estimate into a gait file."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, replace
from datetime import datetime, timedelta, timezone
from pathlib import Path

import pytest

from hsagait.adapt import (
    Recorder,
    Sample,
    compare,
    drift_of,
    estimate_from,
    fold,
    in_use,
    notes_for,
    primary_axis,
    standard_error,
    update_online,
)
from hsagait.config import RobotConfig
from hsagait.errors import GaitError
from hsagait.gait import Gait, Velocity, gait_from_pairs, load_gait, save_gait

T0 = datetime(2026, 12, 16, 12, 0, 0, tzinfo=timezone.utc)


@dataclass(frozen=True)
class _Run:
    """A run as a measurement reports it (adapt.Run)."""

    per_cycle: tuple[float, float, float]
    cycles: int


FORWARD = {"a": 1.0, "b": 0.0, "c": 0.0, "d": 0.0, "e": -0.1, "f": -0.1}


def sample(d: tuple[float, float, float], cycles: int, fresh: bool = False, k: int = 0) -> Sample:
    return Sample(d, cycles, fresh, T0 + timedelta(seconds=k))


# -- the estimator ---------------------------------------------------------------------------


def test_without_forgetting_the_estimate_is_the_cycle_weighted_mean_and_per_cycle_spread():
    runs = [((0.004, 0.001, 0.01), 3), ((0.002, 0.0, -0.01), 3), ((0.003, 0.002, 0.0), 3)]
    online = fold(None, [sample(d, n) for d, n in runs], half_life=1e12)
    assert online is not None and online.steady is not None
    est = online.steady
    assert est.cycles == 9 and est.weight == pytest.approx(9.0)
    for a in range(3):
        mean = sum(d[a] for d, _ in runs) / 3
        assert est.mean[a] == pytest.approx(mean)
        # A run's mean of 3 cycles varies a third as much as one cycle: the spread is per
        # cycle, sqrt(3) times the spread of the run means.
        var = sum((d[a] - mean) ** 2 for d, _ in runs) / 3
        assert est.std is not None and est.std[a] == pytest.approx(math.sqrt(3 * var))
    mixed = fold(None, [sample((0.004, 0, 0), 3), sample((0.002, 0, 0), 1)], half_life=1e12)
    assert mixed is not None and mixed.steady is not None
    assert mixed.steady.mean[0] == pytest.approx((3 * 0.004 + 0.002) / 4)


def test_forgetting_halves_a_samples_weight_every_half_life_of_the_gaits_own_cycles():
    old, new = (0.004, 0.0, 0.0), (0.002, 0.0, 0.0)
    online = fold(None, [sample(old, 10), sample(new, 10, k=1)], half_life=10)
    est = online.steady  # type: ignore[union-attr]
    assert est is not None
    # The old run walked 10 more cycles since: it weighs half as much as the new one.
    assert est.weight == pytest.approx(10 * 0.5 + 10)
    assert est.mean[0] == pytest.approx((0.5 * 10 * 0.004 + 10 * 0.002) / 15)
    assert est.cycles == 20  # cycles folded in, whatever they weigh now


def test_folding_in_two_calls_is_folding_in_one():
    samples = [
        sample((0.001 * k, 0.0005, 0.01 - 0.002 * k), k + 1, k % 2 == 0, k) for k in range(5)
    ]
    at_once = fold(None, samples, half_life=7)
    in_two = fold(fold(None, samples[:2], half_life=7), samples[2:], half_life=7)
    assert at_once is not None and in_two is not None
    for a, b in ((at_once.steady, in_two.steady), (at_once.interleaved, in_two.interleaved)):
        assert a is not None and b is not None
        assert a.mean == pytest.approx(b.mean) and a.weight == pytest.approx(b.weight)
        assert a.std == pytest.approx(b.std) and a.cycles == b.cycles


def test_a_fresh_runs_first_cycle_counts_only_in_the_interleaved_estimate():
    # One cycle right after another gait moves nothing towards the steady estimate.
    online = fold(None, [sample((0.01, 0.0, 0.0), 1, fresh=True)], half_life=100)
    assert online is not None and online.steady is None
    assert online.interleaved is not None and online.interleaved.cycles == 1
    # A fresh run of 5 weighs 4 in the steady estimate, 5 in the interleaved one; a run that
    # continues the gait weighs all its cycles in both.
    online = fold(online, [sample((0.002, 0.0, 0.0), 5, fresh=True, k=1)], half_life=1e12)
    online = fold(online, [sample((0.004, 0.0, 0.0), 2, k=2)], half_life=1e12)
    assert online is not None and online.steady is not None and online.interleaved is not None
    assert online.steady.cycles == 6 and online.interleaved.cycles == 8
    assert online.steady.mean[0] == pytest.approx((4 * 0.002 + 2 * 0.004) / 6)
    assert online.interleaved.mean[0] == pytest.approx((0.01 + 5 * 0.002 + 2 * 0.004) / 8)
    assert online.first == T0 and online.last == T0 + timedelta(seconds=2)


def test_estimate_from_a_measurement_treats_its_first_run_as_fresh():
    runs = [_Run((0.003, 0.0, 0.0), 5), _Run((0.004, 0.0, 0.0), 5)]
    online = estimate_from(runs, 100, when=T0)
    assert online is not None and online.steady is not None
    assert online.steady.cycles == 9 and online.interleaved is not None
    assert online.interleaved.cycles == 10
    assert online.updated == T0


# -- which velocity is used, and drift ---------------------------------------------------------


def _gait(config: RobotConfig, online_mean: tuple[float, float, float], cycles: int) -> Gait:
    gait = gait_from_pairs(
        config,
        {leg: ("neutral", "neutral") for leg in config.legs},
        name="forward",
        step_delay=0.1,
        reward={"preset": "forward", "coefficients": FORWARD},
        velocity=Velocity((0.004, 0.0, 0.0), (0.0002, 0.0002, 0.002), 10, 5, 0.1),
    )
    online = fold(None, [sample(online_mean, cycles)], half_life=1e12)
    return gait.with_(online=online)


def test_commands_use_the_online_estimate_from_min_cycles_on(config: RobotConfig):
    need = config.adapt.min_cycles
    few = in_use(_gait(config, (0.003, 0.0, 0.0), need - 1), config.adapt)
    enough = in_use(_gait(config, (0.003, 0.0, 0.0), need), config.adapt)
    assert few is not None and not few.online and few.mean == (0.004, 0.0, 0.0)
    assert few.describe() == "measured"
    assert enough is not None and enough.online and enough.mean == pytest.approx((0.003, 0, 0))
    assert enough.describe() == f"online ({need} cycles)"


def test_drift_by_relative_change_of_the_gaits_own_axis(config: RobotConfig):
    assert primary_axis(_gait(config, (0.004, 0, 0), 20), config.body_length) == 0
    slower = drift_of(_gait(config, (0.0028, 0.0, 0.0), 20), config)
    assert slower is not None and slower.flagged and slower.by_relative
    assert slower.relative == pytest.approx(-0.3)  # 30 % less of its own motion
    assert "x -30 %" in slower.short()
    # Within the relative limit and within the band: not flagged.
    close = drift_of(_gait(config, (0.0039, 0.0, 0.0), 20), config)
    assert close is not None and not close.flagged
    # Too few cycles: not judged at all.
    assert drift_of(_gait(config, (0.0028, 0.0, 0.0), config.adapt.min_cycles - 1), config) is None


def test_drift_by_sigmas_on_another_axis(config: RobotConfig):
    # Sideways 1 mm/cycle: 5 measured deviations off (0.2 mm), the speed unchanged (one run
    # of 40 cycles has no spread, and no context allowance here: the measured band alone).
    config = replace(config, adapt=replace(config.adapt, drift_context=0.0))
    drift = drift_of(_gait(config, (0.004, 0.001, 0.0), 40), config)
    assert drift is not None and drift.flagged and not drift.by_relative
    assert drift.by_sigma == [1]
    assert drift.sigmas[1] == pytest.approx(5.0, rel=0.01)
    assert "y +1.00 mm/cycle" in drift.summary()
    strict = replace(config, adapt=replace(config.adapt, drift_sigmas=6.0))
    assert not drift_of(_gait(config, (0.004, 0.001, 0.0), 40), strict).flagged  # type: ignore[union-attr]


def test_the_band_holds_the_in_use_spread_and_the_context_of_use(config: RobotConfig):
    """The measured mean's own sampling error judged by the gait's per-cycle spread in use,
    and ``adapt.drift_context`` of its motion, widen the band in quadrature with the
    measured spread and the online standard error (the README's session on 20 fresh robots:
    benchmarks/drift_alarms.py)."""
    measured = Velocity((0.004, 0.0, 0.02), (0.0002, 0.0002, 0.002), 10, 5, 0.1)
    runs = [sample((0.004, 0.001 + 0.002 * (k % 2), 0.02), 1, k=k) for k in range(40)]
    online = fold(None, runs, half_life=1e12)
    assert online is not None and online.steady is not None and online.steady.std is not None
    steady = online.steady
    se = standard_error(steady)
    assert se is not None
    bare = compare(measured, steady.mean, se, 0, config.adapt, 40)
    assert bare.sigmas[1] == pytest.approx(0.002 / math.hypot(0.0002, se[1]))
    in_use = compare(measured, steady.mean, se, 0, config.adapt, 40, steady.std)
    sampling = steady.std[1] / math.sqrt(10 * 5)
    assert in_use.sigmas[1] == pytest.approx(0.002 / math.hypot(0.0002, se[1], sampling))
    # Context: 5 % of the motion of a point half a body length out (x 4 mm + theta 20 mrad
    # at 75 mm: 5.5 mm a cycle) on y; on theta the same over the 75 mm.
    ctx = compare(measured, steady.mean, se, 0, config.adapt, 40, None, 0.05, 0.15)
    motion = 0.004 + 0.02 * 0.075
    assert ctx.sigmas[1] == pytest.approx(0.002 / math.hypot(0.0002, se[1], 0.05 * motion))
    assert ctx.sigmas[2] == pytest.approx(0.0)
    assert in_use.sigmas[1] < bare.sigmas[1] and ctx.sigmas[1] < bare.sigmas[1]
    # drift_of passes both, with the config's context.
    gait = _gait(config, (0.004, 0.0, 0.0), 1).with_(online=online, velocity=measured)
    drift = drift_of(gait, config)
    assert drift is not None
    floor = config.adapt.drift_context * motion
    assert drift.sigmas[1] == pytest.approx(0.002 / math.hypot(0.0002, se[1], sampling, floor))


def test_notes_name_the_online_velocities_and_the_drifted_gaits(config: RobotConfig, tmp_path):
    gaits = [
        ("forward", tmp_path / "forward.yaml", _gait(config, (0.0028, 0.0, 0.0), 20)),
        ("left", tmp_path / "left.yaml", _gait(config, (0.004, 0.0, 0.0), 2)),
    ]
    lines = notes_for(gaits, config).lines()
    assert lines[0] == "using online velocities for forward (20 cycles); measured for left"
    assert len(lines) == 2 and lines[1].startswith("warning: gait forward (")
    assert "x +2.80 mm/cycle (measured +4.00 ± 0.20, -30 %" in lines[1]
    assert f"hsagait maintain {tmp_path}" in lines[1]


# -- the gait file ---------------------------------------------------------------------------

SEARCHED = """\
format: 1
name: forward
# a comment the user wrote
legs:
  A: [neutral, neutral]
  B: [neutral, neutral]
  C: [neutral, neutral]
  D: [neutral, neutral]
step_delay: 0.1
reward:
  preset: forward
  coefficients: {a: 1.0, b: 0.0, c: 0.0, d: 0.0, e: -0.1, f: -0.1}
velocity:
  mean: [0.004, 0.0, 0.0]
  std: [0.0002, 0.0002, 0.002]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  evaluations: 196
  log: logs/search-forward.jsonl
"""


def test_update_online_writes_only_the_online_section(config: RobotConfig, tmp_path: Path):
    path = tmp_path / "forward.yaml"
    path.write_text(SEARCHED)
    gait = load_gait(path, config)
    saved = update_online(path, gait, [sample((0.003, 0.0, 0.01), 12)], config, when=T0)
    assert saved.problem is None and saved.added == 12 and saved.walked == 12
    text = path.read_text()
    before, after = SEARCHED.split("provenance:")
    assert text.startswith(before) and text.endswith("provenance:" + after)  # untouched
    assert "online:" in text[len(before) :]
    again = load_gait(path, config)
    assert again.online is not None and again.online.steady is not None
    assert again.online.steady.mean == pytest.approx((0.003, 0.0, 0.01))
    assert again.legs == gait.legs and again.velocity == gait.velocity
    assert again.provenance == gait.provenance
    # A second update continues the estimate in the file and leaves no temporary file.
    update_online(path, gait, [sample((0.005, 0.0, 0.01), 12, k=1)], config, when=T0)
    steady = load_gait(path, config).online.steady  # type: ignore[union-attr]
    assert steady is not None and steady.cycles == 24
    assert sorted(os.listdir(tmp_path)) == ["forward.yaml"]  # no .history/, no temp file
    assert not (tmp_path / ".history").exists()


def test_update_online_refuses_a_file_that_holds_another_gait_now(
    config: RobotConfig, tmp_path: Path
):
    path = tmp_path / "forward.yaml"
    path.write_text(SEARCHED)
    played = load_gait(path, config)
    path.write_text(SEARCHED.replace("A: [neutral, neutral]", "A: [extend, contract]"))
    untouched = path.read_text()
    saved = update_online(path, played, [sample((0.003, 0.0, 0.0), 5)], config)
    assert saved.problem is not None and "re-learned meanwhile" in str(saved.problem)
    assert path.read_text() == untouched


def test_recorder_saves_each_file_and_keeps_going_after_one_fails(
    config: RobotConfig, tmp_path: Path
):
    good, gone = tmp_path / "forward.yaml", tmp_path / "gone.yaml"
    good.write_text(SEARCHED)
    gait = load_gait(good, config)
    recorder = Recorder(config, clock=lambda: T0)
    recorder.add(gone, gait, (0.003, 0.0, 0.0), 4, fresh=True)
    recorder.add(good, gait, (0.003, 0.0, 0.0), 4, fresh=True)
    recorder.add(good, gait, (0.003, 0.0, 0.0), 4, fresh=False)
    recorder.add(good, gait, (math.nan, 0.0, 0.0), 4, fresh=False)  # a bad reading: dropped
    gone_saved, good_saved = recorder.save()
    assert gone_saved.problem is not None
    assert good_saved.problem is None and good_saved.added == 7 and good_saved.walked == 8
    assert recorder.pending == {}


# -- a corrupt online section ------------------------------------------------------------------


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (("cycles: 12", "cycles: many"), "online.steady.cycles"),
        (("weight: 12.0", "weight: 99.0"), "online.steady.weight"),
        (("mean: [0.003", "mean: [fast"), "online.steady.mean[0]"),
        (("  updated:", "  updatd:"), "online.updatd"),
    ],
)
def test_a_corrupt_online_section_names_the_field_and_the_way_out(
    config: RobotConfig, tmp_path: Path, edit: tuple[str, str], field: str
):
    path = tmp_path / "forward.yaml"
    path.write_text(SEARCHED)
    update_online(path, load_gait(path, config), [sample((0.003, 0.0, 0.0), 12)], config)
    text = path.read_text()
    assert edit[0] in text
    path.write_text(text.replace(edit[0], edit[1], 1))
    with pytest.raises(GaitError) as info:
        load_gait(path, config)
    message = info.value.render({"ignore_online": "--ignore-online"})
    assert message.startswith(f"{path}: field '{field}': ")
    assert "delete the 'online' section" in message and "--ignore-online" in message
    # Read without it, the searched gait is usable, and written back with the section as is.
    gait = load_gait(path, config, online=False)
    assert gait.online is None and gait.legs is not None and gait.velocity is not None
    save_gait(gait, tmp_path / "copy.yaml")
    assert "online:" in (tmp_path / "copy.yaml").read_text()
