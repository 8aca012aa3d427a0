"""Telling damage from wear (hsagait/damage.py): a gait that changed suddenly within one
command is named in one line; noise and slow change are not."""

from __future__ import annotations

from pathlib import Path

import pytest

from hsagait.config import DamageConfig, RobotConfig
from hsagait.damage import command_change, motion_scale, sudden_line
from hsagait.gait import Estimate
from tests.cli import one_line_error, run

RULE = DamageConfig(sigmas=4.0, relative=0.25, cycles=4)
# A forward gait: 4 mm a cycle, per-cycle spread 0.5 mm, 200 cycles behind the estimate.
BEFORE = Estimate((0.004, 0.0, 0.0), (0.0005, 0.0005, 0.005), 200, 100.0)
PATH = Path("gaits/forward.yaml")


def change(per_cycle: tuple[float, float, float], cycles: int):
    """The command's change, None unless it is sudden."""
    found = command_change("forward", PATH, BEFORE, [(per_cycle, cycles)], RULE, 0.15)
    return found if found is not None and found.sudden else None


def test_a_sudden_drop_is_named_with_its_axis_and_size() -> None:
    hit = change((0.002, 0.0, 0.0), 10)
    assert hit is not None and hit.axes == (0,) and hit.cycles == 10
    spread = 0.0005 * (1 / 10 + 1 / 100) ** 0.5
    assert hit.sigmas[0] == pytest.approx(0.002 / spread)
    assert hit.fractions[0] == pytest.approx(0.5)
    assert hit.summary() == f"x +4.00 -> +2.00 mm/cycle (-50 %, {hit.sigmas[0]:.1f} σ)"
    line = sudden_line([hit], None, "re-learn it")
    assert line is not None and line.startswith("warning: the robot changed suddenly")
    assert "forward x +4.00 -> +2.00" in line and line.endswith("then re-learn it")


def test_noise_a_small_change_and_too_few_cycles_are_not_damage() -> None:
    assert change((0.0041, 0.0001, 0.0), 10) is None  # within the spread
    assert change((0.0034, 0.0, 0.0), 200) is None  # -15 %: many sigmas, but small (wear)
    assert change((0.002, 0.0, 0.0), 3) is None  # fewer than RULE.cycles
    assert command_change("forward", PATH, None, [((0.0, 0.0, 0.0), 10)], RULE, 0.15) is None
    young = Estimate(BEFORE.mean, None, 1, 1.0)
    assert command_change("forward", PATH, young, [((0.0, 0.0, 0.0), 10)], RULE, 0.15) is None
    calm = command_change("forward", PATH, BEFORE, [((0.0041, 0.0, 0.0), 10)], RULE, 0.15)
    assert calm is not None and not calm.sudden and calm.now == pytest.approx((0.0041, 0, 0))
    assert sudden_line([calm], None, "re-learn it") is None


def test_a_sideways_or_turning_change_counts_on_the_gaits_own_scale() -> None:
    # 2 mm a cycle sideways is half the gait's motion; 40 mrad of turn is 3 mm at 75 mm.
    assert change((0.004, 0.002, 0.0), 10).axes == (1,)  # type: ignore[union-attr]
    assert change((0.004, 0.0, 0.04), 10).axes == (2,)  # type: ignore[union-attr]
    assert motion_scale((0.004, 0.0, 0.0), 0.15) == pytest.approx((0.004, 0.004, 0.004 / 0.075))


def test_play_says_when_the_robot_changed_suddenly(
    config: RobotConfig, tmp_path: Path, monkeypatch
) -> None:
    """On the simulator: a healthy robot plays forward twice without a word about damage; with
    leg C at a tenth of its strength (`sim.faults`) the next play names the change."""
    monkeypatch.chdir(tmp_path)
    healthy = run("play", "gaits/forward.yaml", "--cycles", "12")
    assert healthy.exit_code == 0, healthy.output
    again = run("play", "gaits/forward.yaml", "--cycles", "8")
    assert again.exit_code == 0 and "changed suddenly" not in again.output
    Path("weak.yaml").write_text("sim:\n  faults: [{kind: weak, leg: C, strength: 0.1}]\n")
    damaged = run("--config", "weak.yaml", "play", "gaits/forward.yaml", "--cycles", "8")
    assert damaged.exit_code == 0, damaged.output
    lines = [ln for ln in damaged.output.splitlines() if "changed suddenly" in ln]
    assert len(lines) == 1 and "forward x " in lines[0], damaged.output


def test_the_fault_map_names_a_weak_leg_from_the_gaits_it_slowed(config: RobotConfig) -> None:
    """hsagait/diagnose.py: the changes a leg at 30 % makes to the shipped forward and
    turn-left gaits point to that leg (the map's legs are at 40 %: its severity is fitted);
    no sudden change, no suspect."""
    from hsagait.config import SimFault
    from hsagait.damage import Change
    from hsagait.diagnose import _velocity, suspect
    from hsagait.gait import load_gait
    from hsagait.library import shipped_folder

    sim = config.with_sim(pose="truth", noise=0.0)
    changes = []
    for name in ("forward", "turn-left"):
        path = shipped_folder() / f"{name}.yaml"
        gait = load_gait(path, sim, online=False)
        before = tuple(_velocity(sim, gait, ()))
        now = tuple(_velocity(sim, gait, (SimFault(kind="weak", leg="C", strength=0.3),)))
        spread = (0.0003, 0.0003, 0.003)
        motion = motion_scale(before, config.body_length)  # type: ignore[arg-type]
        changes.append(Change(name, path, before, spread, now, 10, (9, 9, 9), motion, (0,)))  # type: ignore[arg-type]
    found = suspect(config, changes, 0)
    assert found is not None and found.clear, found
    assert found.fault == SimFault(kind="weak", leg="C", strength=0.4)
    assert found.text() == "leg C (weaker)"
    calm = [
        Change(c.name, c.path, c.before, c.spread, c.now, 10, (0, 0, 0), c.motion, ())
        for c in changes
    ]
    assert suspect(config, calm, 0) is None


def test_maintain_damage_relearns_every_searched_gait_with_the_map_as_its_hint(
    tmp_path: Path, monkeypatch
) -> None:
    """`maintain --damage 'weak C 0.4'` on the simulator with that fault: the searched gait
    (not drifted: no online data) is re-learned in 64 evaluations, the simulator map's gait
    its hint (the search log says so); a bad spec is one line."""
    import json
    import shutil

    from hsagait.library import shipped_folder

    monkeypatch.chdir(tmp_path)
    Path("gaits").mkdir()
    shutil.copy(shipped_folder() / "forward.yaml", "gaits/forward.yaml")
    Path("weak.yaml").write_text("sim:\n  faults: [{kind: weak, leg: C, strength: 0.4}]\n")
    result = run("--config", "weak.yaml", "maintain", "--damage", "weak C 0.4")
    assert result.exit_code == 0, result.output
    assert "forward: refine (64 evaluations" in result.output
    assert "damaged (weak C 0.4)" in result.output
    (log,) = Path("logs").glob("refine-forward-*.jsonl")
    header = json.loads(log.read_text().splitlines()[0])
    assert header["hint_sources"] == ["simulator map (weak C 0.4)"]
    assert header["budget"] == 64
    one_line_error(
        run("maintain", "--damage", "weak E 0.4"), r"fault 'weak E 0.4': leg: Input should be"
    )
