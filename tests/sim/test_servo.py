"""The simulated servos: the datasheet model's slew and torque limits, the lag setting, config."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from hsagait.config import RobotConfig, ServoConfig, load_config
from hsagait.errors import ConfigError
from hsagait.factory import make_sim_rig
from hsagait.sim import servo as servos
from hsagait.sim.world import SimWorld

EXTEND_ALL = np.array([1.0, 0.0, 1.0, 0.0] * 4)
MOVE = 0.4 * math.pi  # 72°: neutral to a primitive at the paper's 80 % travel


def world_for(config: RobotConfig, *, gravity: bool = True, **servo: object) -> SimWorld:
    nominal = config.with_sim(noise=0.0, variation=0.0, servo=ServoConfig(**servo))

    def no_gravity(spec) -> None:
        spec.option.gravity = [0.0, 0.0, 0.0]

    return SimWorld(nominal, customize=None if gravity else no_gravity)


def move_time(world: SimWorld, *, press: float = 0.0) -> float:
    """Seconds until the horns are 90 % of the way through neutral -> extend (72°)."""
    world.data.xfrc_applied[world.model.body("body").id, 2] = -press
    world.advance_to(world.time + 1.0)
    t0 = world.time
    world.set_states(EXTEND_ALL)
    before = (0.0, 0.0)  # (time, mean horn angle) at the previous step
    while world.time < t0 + 1.0:
        world.advance_to(world.time + world.dt)
        angles = world.horn_angles()
        assert angles is not None
        now = (world.time - t0, float(np.mean(np.abs(angles))))
        if now[1] >= 0.9 * MOVE:  # interpolate within the step
            return float(np.interp(0.9 * MOVE, [before[1], now[1]], [before[0], now[0]]))
        before = now
    raise AssertionError("the horns never got there")


def test_datasheet_settings_follow_the_voltage():
    low, high = ServoConfig(voltage=4.8), ServoConfig(voltage=6.0)
    assert servos.seconds_per_60deg(low) == pytest.approx(0.10)
    assert servos.seconds_per_60deg(high) == pytest.approx(0.08)
    assert servos.stall_torque(low) == pytest.approx(0.7 * servos.KG_CM)
    assert servos.stall_torque(high) == pytest.approx(0.8 * servos.KG_CM)
    assert servos.seconds_per_60deg(ServoConfig(voltage=5.4)) == pytest.approx(0.09)
    mine = ServoConfig(speed_s_per_60deg=0.2, stall_torque=0.05)
    assert servos.seconds_per_60deg(mine) == 0.2 and servos.stall_torque(mine) == 0.05
    assert "4.8 V" in servos.describe(low) and "lag" in servos.describe(ServoConfig(model="lag"))


def test_an_unloaded_servo_slews_at_the_datasheet_speed(config):
    # 0.10 s per 60° at 4.8 V: 72° takes about 0.12 s (a little more: the motor accelerates,
    # the position loop settles, the HSA resists its twist).
    t48 = move_time(world_for(config, gravity=False, voltage=4.8))
    assert 0.11 <= t48 <= 0.14
    t60 = move_time(world_for(config, gravity=False, voltage=6.0))  # 0.08 s per 60°
    assert 0.09 <= t60 <= 0.115 and t60 < t48 - 0.01
    slow = move_time(world_for(config, gravity=False, speed_s_per_60deg=0.2))
    assert slow == pytest.approx(2 * t48, rel=0.15)


def test_the_torque_limit_slows_a_loaded_leg(config):
    free = move_time(world_for(config, gravity=False))
    standing = move_time(world_for(config))
    burdened = move_time(world_for(config), press=20.0)  # about 2 kg on its back
    assert free <= standing < burdened
    assert burdened > free + 0.01
    # A weaker motor (lower stall torque, same no-load speed) slows more under the same load.
    weak = move_time(world_for(config, stall_torque=0.035), press=20.0)
    assert weak > burdened + 0.01


def test_the_servos_hold_their_commands_and_the_legs_follow(config):
    world = world_for(config)
    world.set_states(EXTEND_ALL)
    world.advance_to(world.time + 0.5)
    angles = world.horn_angles()
    assert angles is not None
    expected = servos.servo_angles(EXTEND_ALL, config.travel_limit)
    np.testing.assert_allclose(angles, expected, atol=math.radians(3))


def test_the_lag_setting_is_the_earlier_model(config):
    lag = world_for(config, model="lag", time_constant=0.02)
    assert isinstance(lag.drive, servos.LagDrive) and lag.horn_angles() is None
    assert lag.model.nu == 12 and lag.dt == pytest.approx(0.004)
    np.testing.assert_array_equal(lag.model.actuator_dynprm[:, 0], 0.02)

    def extension_after(world: SimWorld, seconds: float) -> float:
        ext = world.model.jnt_qposadr[world.model.joint("A_ext").id]
        before = float(world.data.qpos[ext])
        world.set_states(EXTEND_ALL)
        world.advance_to(world.time + seconds)
        return float(world.data.qpos[ext]) - before

    slower = world_for(config, model="lag", time_constant=0.1)
    np.testing.assert_array_equal(slower.model.actuator_dynprm[:, 0], 0.1)
    assert extension_after(slower, 0.04) < 0.7 * extension_after(lag, 0.04)
    datasheet = world_for(config)
    assert isinstance(datasheet.drive, servos.DatasheetDrive) and datasheet.model.nu == 16


def test_both_models_walk_the_same_gait_through_the_rig(config):
    from hsagait.evaluate import evaluate
    from hsagait.gait import load_gait
    from tests.conftest import SHIPPED

    gait = load_gait(SHIPPED / "handcrafted.yaml", config)
    for model in ("datasheet", "lag"):
        rig = make_sim_rig(config.with_sim(servo=ServoConfig(model=model)))
        assert evaluate(rig, gait, 3, 0.1).speed_mm_s[0] > 0.5, model


# --- config -----------------------------------------------------------------------------


def write(tmp_path: Path, servo: dict) -> Path:
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump({"sim": {"servo": servo}}), encoding="utf-8")
    return path


def test_sim_servo_defaults_to_the_datasheet(config):
    assert config.sim.servo == ServoConfig()
    assert config.sim.servo.model == "datasheet" and config.sim.servo.voltage == 4.8
    assert config.sim.servo.speed_s_per_60deg is None and config.sim.servo.stall_torque is None


def test_sim_servo_fields_are_read(tmp_path):
    path = write(tmp_path, {"model": "lag", "time_constant": 0.06, "speed_s_per_60deg": 0.12})
    servo = load_config(path).sim.servo
    assert servo == ServoConfig(model="lag", time_constant=0.06, speed_s_per_60deg=0.12)


@pytest.mark.parametrize(
    ("servo", "expected"),
    [
        ({"model": "fast"}, r"field 'sim.servo.model': value 'fast' is not allowed; allowed: "),
        ({"modle": "lag"}, r"field 'sim.servo.modle': unknown field \(did you mean 'model'\?\)"),
        ({"voltage": 7.4}, r"field 'sim.servo.voltage': value 7.4 is outside \[4.8, 6\]"),
        ({"voltage": "5V"}, r"field 'sim.servo.voltage': expected a number, got '5V'"),
        ({"speed_s_per_60deg": 0}, r"field 'sim.servo.speed_s_per_60deg': value 0 is outside"),
        ({"stall_torque": -1}, r"field 'sim.servo.stall_torque': value -1 is outside"),
        ({"time_constant": 0}, r"field 'sim.servo.time_constant': value 0 is outside"),
    ],
)
def test_bad_sim_servo_fields_are_named(tmp_path, servo, expected):
    path = write(tmp_path, servo)
    with pytest.raises(ConfigError, match=expected) as info:
        load_config(path)
    assert str(info.value).startswith(str(path))


def test_sim_servo_must_be_a_mapping(tmp_path):
    path = tmp_path / "robot.yaml"
    path.write_text("sim:\n  servo: datasheet\n", encoding="utf-8")
    with pytest.raises(ConfigError, match=r"field 'sim.servo': expected a mapping"):
        load_config(path)


def leg_dofs(world: SimWorld, joint: str) -> np.ndarray:
    model = world.model
    return np.array([model.jnt_dofadr[model.joint(f"{leg}_{joint}").id] for leg in "ABCD"])


def test_the_leg_time_constant_damps_the_leg_joints(config):
    # time_constant 0 (the default) is today's model: the numerical extension damping and
    # hsabot.xml's 0.02 on the tilt joints, nothing else.
    assert config.sim.leg.time_constant == 0.0
    world = SimWorld(config)
    today = world.model.dof_damping
    assert np.all(today[leg_dofs(world, "ext")] == servos.EXT_DAMPING)
    for j in ("pitch", "roll"):
        assert np.all(today[leg_dofs(world, j)] == 0.02)
    leg = dataclasses.replace(config.sim.leg, hsa_stiffness=200.0, time_constant=0.3)
    damped = SimWorld(config.with_sim(leg=leg)).model.dof_damping
    tilt_k = 4 * 200.0 * leg.lever**2 + leg.bending_stiffness
    assert damped[leg_dofs(world, "ext")] == pytest.approx(servos.EXT_DAMPING + 0.3 * 4 * 200.0)
    for j in ("pitch", "roll"):
        assert damped[leg_dofs(world, j)] == pytest.approx(0.02 + 0.3 * tilt_k)
    legs = np.concatenate([leg_dofs(world, j) for j in servos.LEG_JOINTS])
    assert np.array_equal(np.delete(damped, legs), np.delete(today, legs))


def test_the_leg_time_constant_is_range_checked(tmp_path):
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump({"sim": {"leg": {"time_constant": 3.0}}}))
    with pytest.raises(ConfigError, match="time_constant"):
        load_config(path, search_cwd=False)
