"""Faults of the simulated robot (hsagait/sim/faults.py, ``sim.faults``, ``SimWorld.inject``):
each kind does what docs/simulator.md says to the servos and the legs, a healthy robot is
untouched, and a bad fault spec gets one line naming the field."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hsagait.config import ConfigError, RobotConfig, ServoConfig, SimFault, load_config
from hsagait.evaluate import evaluate
from hsagait.factory import make_sim_rig
from hsagait.gait import load_gait
from hsagait.library import shipped_folder
from hsagait.sim import servo as servos
from hsagait.sim.faults import TORN_STIFFNESS
from hsagait.sim.world import SimWorld

A1 = 1  # servo A1's index in the 16


def nominal(config: RobotConfig, *faults: SimFault) -> SimWorld:
    return SimWorld(config.with_sim(noise=0.0, variation=0.0, wear_rate=0.0, faults=faults))


def settle(world: SimWorld, states: np.ndarray, seconds: float = 0.5) -> np.ndarray:
    world.set_states(states)
    world.advance_to(world.time + seconds, pace=False)
    horns = world.horn_angles()
    assert horns is not None
    return horns


def test_a_dead_servo_holds_the_angle_it_died_at(config: RobotConfig) -> None:
    world = nominal(config)
    states = np.full(16, 0.5)
    states[A1] = 0.9
    at_death = settle(world, states)[A1]
    world.inject([SimFault(kind="dead", servo="A1")])
    states[A1] = 0.1
    states[0] = 0.1  # its neighbour still obeys
    horns = settle(world, states)
    assert horns[A1] == pytest.approx(at_death, abs=0.01)
    assert horns[0] == pytest.approx(servos.servo_angles(np.array([0.1]), 0.8)[0], abs=0.02)
    assert world.states[A1] == 0.1  # the command is what was sent; the servo ignores it


def test_a_stuck_servo_sits_at_its_state_and_a_limp_one_is_not_driven(
    config: RobotConfig,
) -> None:
    stuck = nominal(config, SimFault(kind="stuck", servo="A1", state=0.8))
    horns = settle(stuck, np.full(16, 0.2))
    assert horns[A1] == pytest.approx(servos.servo_angles(np.array([0.8]), 0.8)[0], abs=0.02)
    limp = nominal(config, SimFault(kind="limp", servo="A1"))
    drive = limp.drive
    assert isinstance(drive, servos.DatasheetDrive)
    gains = limp.model.actuator_gainprm[drive.act, 4:7]
    assert np.all(gains[A1] == 0.0) and np.all(gains[np.arange(16) != A1, 0] > 0.0)  # kp
    horns = settle(limp, np.full(16, 1.0))
    assert abs(horns[A1]) < 0.3 * abs(horns[0])  # its HSA's twist holds it near the middle


def test_a_weak_leg_and_a_torn_hsa_change_the_fitted_parameters_not_the_mechanism(
    config: RobotConfig,
) -> None:
    healthy = nominal(config)
    weak = nominal(config, SimFault(kind="weak", leg="B", strength=0.4))
    torn = nominal(config, SimFault(kind="torn", servo="C2"))
    drive = healthy.drive
    assert isinstance(drive, servos.DatasheetDrive)

    def strokes(world: SimWorld) -> np.ndarray:
        return world.model.wrap_prm[drive.wrap[:, 3]].reshape(4, 4)

    def stiffness(world: SimWorld) -> np.ndarray:
        return world.model.tendon_stiffness[drive.tendon].reshape(4, 4)

    assert np.allclose(strokes(weak)[1], 0.4 * strokes(healthy)[1])
    assert np.array_equal(strokes(weak)[[0, 2, 3]], strokes(healthy)[[0, 2, 3]])
    assert strokes(torn)[2, 2] == 0.0
    assert stiffness(torn)[2, 2] == pytest.approx(TORN_STIFFNESS * stiffness(healthy)[2, 2])
    mask = np.ones((4, 4), dtype=bool)
    mask[2, 2] = False
    assert np.array_equal(stiffness(torn)[mask], stiffness(healthy)[mask])


def test_injecting_no_faults_is_a_healthy_robot_again(config: RobotConfig) -> None:
    world = nominal(config, SimFault(kind="torn", servo="C2"), SimFault(kind="limp", servo="A1"))
    assert len(world.faults) == 2
    world.inject(())
    fresh = nominal(config)
    for name in ("wrap_prm", "tendon_stiffness", "actuator_gainprm", "jnt_stiffness"):
        assert np.array_equal(getattr(world.model, name), getattr(fresh.model, name)), name
    assert world.faults == ()


@pytest.mark.parametrize("model", ["datasheet", "lag"])
def test_a_damaged_robot_walks_worse(config: RobotConfig, model: str) -> None:
    """The shipped forward gait on robot 0 (truth poses, noise on): a leg at 40 % or a dead
    servo slows it or throws it off its line, in both servo models."""
    base = config.with_sim(pose="truth", servo=ServoConfig(model=model))  # type: ignore[arg-type]
    gait = load_gait(shipped_folder() / "forward.yaml", base, online=False)

    def velocity(*faults: SimFault) -> np.ndarray:
        rig = make_sim_rig(base.with_sim(faults=faults))
        return np.array(evaluate(rig, gait, 8, 0.1).speed_mm_s)

    healthy = velocity()
    for fault in (
        SimFault(kind="weak", leg="B", strength=0.4),
        SimFault(kind="dead", servo="C2"),
    ):
        damaged = velocity(fault)
        assert np.linalg.norm(damaged - healthy) > 0.1 * np.linalg.norm(healthy), fault


@pytest.mark.parametrize(
    ("faults", "message"),
    [
        ("[{kind: dead}]", r"field 'sim.faults\[0\].servo': a dead fault needs servo \(dead: "),
        ("[{kind: weak, leg: B}]", r"field 'sim.faults\[0\].strength': a weak fault needs"),
        (
            "[{kind: limp, servo: A1, leg: B}]",
            r"field 'sim.faults\[0\].leg': a limp fault takes no",
        ),
        ("[{kind: dead, servo: E1}]", r"field 'sim.faults\[0\].servo'.*E1"),
        ("[{kind: stuck, servo: A1, state: 2}]", r"field 'sim.faults\[0\].state'.*2"),
        ("[{kind: weak, leg: B, strength: 1.5}]", r"field 'sim.faults\[0\].strength'.*1.5"),
        ("[{kind: broken, servo: A1}]", r"field 'sim.faults\[0\].kind'.*broken"),
        ("{kind: dead, servo: A1}", r"field 'sim.faults'"),
    ],
)
def test_a_bad_fault_gets_one_line_naming_the_field(tmp_path: Path, faults, message) -> None:
    path = tmp_path / "robot.yaml"
    path.write_text(f"sim:\n  faults: {faults}\n")
    with pytest.raises(ConfigError, match=message) as caught:
        load_config(path)
    assert "\n" not in str(caught.value)


def test_a_fault_in_the_config_file_reaches_the_simulated_robot(tmp_path: Path) -> None:
    path = tmp_path / "robot.yaml"
    path.write_text("sim:\n  faults: [{kind: stuck, servo: D3, state: 0.25}]\n")
    config = load_config(path)
    assert config.sim.faults == (SimFault(kind="stuck", servo="D3", state=0.25),)
    assert config.sim.faults[0].describe() == "stuck D3 at 0.25"
    world = SimWorld(config.with_sim(noise=0.0))
    horns = settle(world, np.full(16, 0.5))
    assert horns[15] == pytest.approx(servos.servo_angles(np.array([0.25]), 0.8)[0], abs=0.02)
