"""The simulated HSABot through its rig: mapping, determinism, wear, noise, cage, recenter."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from hsagait.config import RobotConfig, ServoConfig
from hsagait.errors import RigError
from hsagait.evaluate import evaluate
from hsagait.factory import make_sim_rig
from hsagait.gait import gait_from_pairs, load_gait
from hsagait.interfaces import NEUTRAL
from hsagait.library import shipped_folder
from hsagait.rig import Rig
from hsagait.search.hints import image_pairs, images
from hsagait.sim.params import FAST_WEAR_FACTOR
from hsagait.sim.robot import SimClock
from hsagait.sim.world import CHUNK, SimWorld

STEP = 0.1
# Gaits the paper's search (hsagait.search.tree_search, its reward presets, 3 cycles per
# evaluation for translations, 1 for turns, a fresh robot per preset) found on robot seed 0
# with the default (datasheet) servo: benchmarks/sim_plausibility.py prints them.
SEED0_GAITS = {
    "forward": "A:tilt_back>contract B:tilt_front>neutral C:tilt_back>tilt_back D:tilt_left>extend",
    "backward": "A:tilt_back>extend B:extend>tilt_front C:tilt_left>extend D:tilt_left>tilt_back",
    "left": "A:tilt_right>contract B:tilt_left>neutral C:tilt_right>neutral D:tilt_left>extend",
    "right": "A:tilt_right>extend B:extend>tilt_back C:tilt_right>tilt_front D:tilt_back>contract",
    "turn-left": "A:tilt_left>extend B:extend>contract C:tilt_front>extend D:tilt_left>tilt_right",
    "turn-right": "A:extend>tilt_back B:contract>extend C:tilt_left>tilt_right "
    "D:tilt_left>tilt_front",
}


def pairs_of(text: str) -> dict[str, tuple[str, str]]:
    out = {}
    for item in text.split():
        leg, pair = item.split(":")
        a, b = pair.split(">")
        out[leg] = (a, b)
    return out


def steady_per_cycle(
    config: RobotConfig, pairs: dict[str, tuple[str, str]], cycles: int = 3
) -> np.ndarray:
    """Per-cycle motion of a searched gait on a fresh robot, after one cycle to start."""
    rig = make_sim_rig(config)
    gait = gait_from_pairs(config, pairs)
    evaluate(rig, gait, 1, STEP)
    return np.asarray(evaluate(rig, gait, cycles, STEP).per_cycle)


def rig_for(config: RobotConfig, **sim: object) -> Rig:
    return make_sim_rig(config.with_sim(**sim))


def leg_states(config: RobotConfig, leg_primitives: dict[str, str]) -> list[float]:
    """16 states: the named primitive on the given legs, neutral elsewhere."""
    states = [0.5] * 16
    for leg, name in leg_primitives.items():
        for servo, s in zip(config.leg_servos(leg), config.primitive(leg, name), strict=True):
            states[servo] = s
    return states


def feet_in_body(rig: Rig) -> np.ndarray:
    """Foot centres (4, 3) in the body frame, metres."""
    world = rig.sim.world
    data, model = world.data, world.model
    body = model.body("body").id
    rot = data.xmat[body].reshape(3, 3)
    return np.array(
        [rot.T @ (data.geom_xpos[model.geom(f"foot_{leg}").id] - data.xpos[body]) for leg in "ABCD"]
    )


def body_height(rig: Rig) -> float:
    world = rig.sim.world
    return float(world.data.xpos[world.model.body("body").id][2])


def hold(rig: Rig, states: list[float], seconds: float = 0.3) -> None:
    rig.robot.apply(states)
    rig.clock.sleep_until(rig.clock.now() + seconds)


# --- the rig ------------------------------------------------------------------------------


def test_rig_is_a_sim_rig_with_ground_truth(config):
    with make_sim_rig(config) as rig:
        assert rig.label == "sim" and rig.replays_on_resume and rig.sim is not None
        assert rig.truth is not None and callable(rig.recenter)
        pose = rig.poses.pose()
        assert (pose.x, pose.y) == pytest.approx(config.workspace.center, abs=2e-3)
        assert pose.theta == pytest.approx(0.0, abs=0.02)
        assert pose.t == rig.clock.now() == 0.0
        rig.clock.sleep_until(0.25)
        assert rig.poses.pose().t == pytest.approx(0.25)


def test_any_16_state_vector_plays_and_bad_vectors_are_refused(config):
    rng = np.random.default_rng(3)
    with make_sim_rig(config) as rig:
        for k in range(30):
            rig.robot.apply(rng.uniform(0.0, 1.0, 16).tolist())
            rig.clock.sleep_until((k + 1) * STEP)
        pose = rig.poses.pose()
        assert all(math.isfinite(v) for v in (pose.x, pose.y, pose.theta))
        assert rig.sim.world.upright() > 0.9
        for bad in ([0.5] * 15, [0.5] * 15 + [1.2], [0.5] * 15 + [float("nan")]):
            with pytest.raises(RigError):
                rig.robot.apply(bad)
        rig.robot.relax()
        rig.robot.neutral()
    rig.close()  # closing twice is safe
    with pytest.raises(RigError, match="closed"):
        rig.robot.apply(NEUTRAL)


def sag(rig: Rig, newtons: float = 10.0) -> float:
    """How far (m) the body sinks when pressed down with ``newtons`` for 0.5 s."""
    world = rig.sim.world
    body = world.model.body("body").id
    z0 = body_height(rig)
    world.data.xfrc_applied[body, 2] = -newtons
    rig.clock.sleep_until(rig.clock.now() + 0.5)
    world.data.xfrc_applied[body, 2] = 0.0
    drop = z0 - body_height(rig)
    rig.clock.sleep_until(rig.clock.now() + 0.5)
    return drop


@pytest.mark.parametrize("model", ["datasheet", "lag"])
def test_relax_softens_the_legs_and_close_leaves_them_neutral(config, model):
    rig = rig_for(config, noise=0.0, servo=ServoConfig(model=model))
    world = rig.sim.world
    powered = sag(rig)
    hold(rig, leg_states(config, dict.fromkeys(config.legs, "extend")))
    rig.robot.relax()
    np.testing.assert_array_equal(world.states, NEUTRAL)
    rig.clock.sleep_until(rig.clock.now() + 1.0)
    assert sag(rig) > 1.5 * powered  # unpowered HSAs hold the body only softly
    rig.robot.apply(NEUTRAL)
    hold(rig, NEUTRAL, 1.0)
    assert sag(rig) == pytest.approx(powered, rel=0.2)  # powered again (a little wear)
    rig.close()
    np.testing.assert_array_equal(world.states, NEUTRAL)


# --- the HSA mapping in the physics -------------------------------------------------------


def test_extend_lowers_all_feet_and_raises_the_body(config):
    rig = rig_for(config, noise=0.0)
    feet0, z0 = feet_in_body(rig), body_height(rig)
    hold(rig, leg_states(config, dict.fromkeys(config.legs, "extend")))
    lowered = feet0[:, 2] - feet_in_body(rig)[:, 2]
    assert np.all(lowered > 0.003), lowered
    assert body_height(rig) - z0 > 0.003
    hold(rig, leg_states(config, dict.fromkeys(config.legs, "contract")))
    assert np.all(feet_in_body(rig)[:, 2] > feet0[:, 2] + 0.002)
    assert body_height(rig) < z0 - 0.002


@pytest.mark.parametrize(
    ("name", "axis", "sign"),
    [("tilt_front", 0, 1), ("tilt_back", 0, -1), ("tilt_left", 1, 1), ("tilt_right", 1, -1)],
)
def test_a_tilt_moves_the_foot_the_configured_way(config, name, axis, sign):
    for index, leg in enumerate(config.legs):
        rig = rig_for(config, noise=0.0)
        before = feet_in_body(rig)[index]
        hold(rig, leg_states(config, {leg: name}))
        moved = feet_in_body(rig)[index] - before
        assert sign * moved[axis] > 0.001, (leg, moved)
        assert abs(moved[1 - axis]) < 0.4 * abs(moved[axis]), (leg, moved)


# --- seeded variation and determinism -----------------------------------------------------


def test_same_seed_gives_identical_poses_and_other_seeds_differ(config):
    gait = gait_from_pairs(config, pairs_of(SEED0_GAITS["backward"]))

    def run(seed: int) -> list[tuple[float, float, float]]:
        rig = rig_for(config, seed=seed)
        poses = []
        for _ in range(3):
            m = evaluate(rig, gait, 2, STEP)
            poses.append((m.end.x, m.end.y, m.end.theta))
        return poses

    first = run(5)
    assert run(5) == first
    assert run(6) != first


def test_seeds_draw_different_robots_within_the_variation(config):
    a = rig_for(config, seed=1).sim.world.params
    b = rig_for(config, seed=2).sim.world.params
    assert not np.array_equal(a.strength, b.strength)
    for params in (a, b):
        assert np.all(np.abs(params.strength - 1) <= config.sim.variation)
        assert np.all(np.abs(params.leg_stiffness - 1) <= config.sim.variation)
    flat = rig_for(config, variation=0.0).sim.world.params
    np.testing.assert_array_equal(flat.strength, np.ones((4, 4)))
    np.testing.assert_array_equal(flat.mount_yaw, np.zeros(4))


def test_on_a_symmetric_robot_a_mirror_image_of_a_gait_moves_as_its_reflection(config):
    """The model is as symmetric as the config's ``symmetry`` says: on a robot with no variation
    and no noise, each image of a gait moves as the image of its motion (the search's hints
    rest on this; docs/simulator.md, *Why the turns drift*)."""
    flat = config.with_sim(variation=0.0, noise=0.0)
    gait = pairs_of(SEED0_GAITS["forward"])
    base = steady_per_cycle(flat, gait)
    assert abs(base[0]) > 1e-3  # it walks: the comparison below is not of zeros
    found = images(flat)
    assert {image.name for image in found} >= {"mirror", "rotate"}
    for image in found:
        np.testing.assert_allclose(
            steady_per_cycle(flat, image_pairs(gait, image)),
            np.array(image.signs) * base,
            atol=1e-8,
        )


def test_a_gait_that_is_its_own_half_turn_image_turns_in_place_unless_the_legs_differ(config):
    """Legs C and D doing what A and B do, turned half a turn: on the symmetric robot the turn
    has no translation at all; the varied robot's unequal legs make it translate."""
    pairs = {
        "A": ("neutral", "contract"),
        "B": ("tilt_right", "neutral"),
        "C": ("neutral", "contract"),
        "D": ("tilt_left", "neutral"),
    }
    flat = config.with_sim(variation=0.0, noise=0.0)
    rotate = next(image for image in images(flat) if image.name == "rotate")
    assert image_pairs(pairs, rotate) == pairs
    still = steady_per_cycle(flat, pairs)
    assert abs(still[2]) > 0.01  # rad a cycle: it turns
    assert math.hypot(still[0], still[1]) < 1e-9
    varied = steady_per_cycle(config.with_sim(noise=0.0), pairs)
    assert math.hypot(varied[0], varied[1]) > 1e-5


# --- wear -----------------------------------------------------------------------------------


def test_walking_wears_the_actuators_and_fast_wear_multiplies_it(config):
    gait = gait_from_pairs(config, pairs_of(SEED0_GAITS["forward"]))
    normal, fast = rig_for(config), rig_for(config, fast_wear=True)
    for rig in (normal, fast):
        assert np.all(rig.sim.wear == 0)
        evaluate(rig, gait, 5, STEP)
    assert np.all(normal.sim.wear >= 0) and normal.sim.wear.sum() > 0
    np.testing.assert_allclose(fast.sim.wear, FAST_WEAR_FACTOR * normal.sim.wear)
    idle = rig_for(config, wear_rate=0.0)
    evaluate(idle, gait, 5, STEP)
    assert np.all(idle.sim.wear == 0)


def test_two_hours_of_wear_weaken_the_legs_and_change_the_gait(config):
    fresh, worn = rig_for(config, noise=0.0), rig_for(config, noise=0.0)
    worn.sim.age(2.0)
    np.testing.assert_allclose(worn.sim.wear, 2.0)
    p_fresh, p_worn = fresh.sim.world.params, worn.sim.world.params
    assert np.all(p_worn.effective_strength() > p_fresh.effective_strength())
    assert np.all(p_worn.effective_stiffness() < p_fresh.effective_stiffness())
    gait = load_gait(config_repo_gait(), config)
    v_fresh = evaluate(fresh, gait, 4, STEP).per_cycle
    v_worn = evaluate(worn, gait, 4, STEP).per_cycle
    assert abs(v_worn[0] - v_fresh[0]) > 0.05 * abs(v_fresh[0])
    with pytest.raises(RigError):
        worn.sim.age(-1.0)


def config_repo_gait():
    from tests.conftest import SHIPPED

    return SHIPPED / "handcrafted.yaml"


# --- noise ----------------------------------------------------------------------------------


def test_noise_spreads_repeated_evaluations_and_zero_noise_repeats_exactly(config):
    gait = gait_from_pairs(config, pairs_of(SEED0_GAITS["turn-left"]))

    def repeats(rig: Rig) -> np.ndarray:
        out = []
        for _ in range(5):
            rig.sim.recenter(reset_heading=True)
            out.append(evaluate(rig, gait, 2, STEP).per_cycle)
        return np.array(out)

    exact = repeats(rig_for(config, noise=0.0, wear_rate=0.0))
    assert np.all(exact == exact[0])
    noisy = repeats(rig_for(config, noise=1.0, wear_rate=0.0))
    assert noisy[:, 0].std() > 1e-5 and noisy[:, 2].std() > 1e-4
    # The spread is noise around the same gait, not a different behaviour.
    assert np.sign(noisy[:, 2].mean()) == np.sign(exact[0, 2])


# --- cage, tether, recenter, pacing ---------------------------------------------------------


def test_the_cage_walls_contain_the_robot(config):
    rig = make_sim_rig(config)
    world = rig.sim.world
    cx, cy = config.workspace.center
    half = config.workspace.size / 2
    world.place((cx - half + 0.12, cy), 0.0)
    gait = gait_from_pairs(config, pairs_of(SEED0_GAITS["backward"]))
    evaluate(rig, gait, 60, STEP)
    pose = rig.poses.pose()
    # The body's back half-length (0.075 m) stays inside the -x wall, and it got there.
    assert pose.x - (cx - half) > 0.07
    assert pose.x - (cx - half) < 0.11
    assert world.upright() > 0.9


def test_tether_pulls_toward_the_centre_more_near_the_edge(config):
    rig = rig_for(config, tether=True, noise=0.0)
    world = rig.sim.world
    cx, cy = config.workspace.center
    pulls = []
    for offset in (0.1, 0.3):
        world.place((cx + offset, cy), 0.0)
        rig.clock.sleep_until(rig.clock.now() + STEP)
        force = world.data.xfrc_applied[world.model.body("body").id]
        assert force[0] < 0 and abs(force[1]) < 0.05 * abs(force[0])
        pulls.append(-force[0])
    assert pulls[1] > 4 * pulls[0]
    plain = rig_for(config, noise=0.0).sim.world
    assert np.all(plain.data.xfrc_applied == 0)


def test_recenter_returns_to_the_centre_keeping_or_resetting_heading(config):
    rig = make_sim_rig(config)
    gait = gait_from_pairs(config, pairs_of(SEED0_GAITS["turn-left"]))
    evaluate(rig, gait, 20, STEP)
    away = rig.poses.pose()
    centre = config.workspace.center
    assert math.dist((away.x, away.y), centre) > 0.01 and abs(away.theta) > 0.2
    rig.recenter()
    kept = rig.poses.pose()
    assert math.dist((kept.x, kept.y), centre) < 0.003
    assert kept.theta == pytest.approx(away.theta, abs=0.03)
    assert kept.t > away.t  # it settled on the rig's clock
    rig.sim.recenter(reset_heading=True)
    assert rig.poses.pose().theta == pytest.approx(0.0, abs=0.03)
    np.testing.assert_array_equal(rig.sim.world.states, NEUTRAL)


def tip_over(rig: Rig) -> None:
    """Turn the simulated robot over onto its back where it stands (a flat body stays there)."""
    import mujoco

    world = rig.sim.world
    r = world._root_q
    q = world.data.qpos
    q[r + 2] = 0.03
    q[r + 3 : r + 7] = (0.0, 1.0, 0.0, 0.0)  # rolled half a turn
    mujoco.mj_forward(world.model, world.data)


@pytest.mark.parametrize("pose", ["truth", "tracker"])
def test_a_tipped_robot_has_no_pose_and_a_recenter_sets_it_back_on_its_feet(config, pose):
    """A robot lying on its side shows the overhead camera no tag (either pose mode), the
    ground truth still has it, and the workspace guard's lost-tag pause recovers it."""
    from hsagait.errors import TagNotVisible
    from hsagait.workspace import WorkspaceGuard

    cfg = config.with_sim(pose=pose)
    cfg = replace(cfg, tags=replace(cfg.tags, lost_tag_timeout=0.5))
    rig = make_sim_rig(cfg, tracked=pose == "tracker")
    assert not rig.sim.world.tipped()
    before = rig.poses.pose()
    tip_over(rig)
    assert rig.sim.world.tipped()
    with pytest.raises(TagNotVisible, match="tipped over" if pose == "truth" else "robot tag"):
        rig.poses.pose()
    assert rig.truth is not None
    assert math.dist((rig.truth.pose().x, rig.truth.pose().y), (before.x, before.y)) < 0.05
    guard = WorkspaceGuard(rig)
    ready = guard.ready()
    assert guard.pauses == 1 and not rig.sim.world.tipped()
    assert math.dist((ready.x, ready.y), cfg.workspace.center) < 0.01


def test_an_evaluation_that_tips_the_robot_over_is_cut_and_repeated_upright(config):
    """The search's evaluator never scores a tipped robot: the evaluation whose end pose
    cannot be seen is cut, the robot set back on its feet, and the evaluation repeated."""
    from hsagait.reward import preset
    from hsagait.search.run import RigEvaluator

    rig = make_sim_rig(config)
    evaluator = RigEvaluator(rig, preset("forward"), cycles=1, step_delay=STEP)
    pairs = pairs_of(SEED0_GAITS["forward"])
    evaluator(pairs)
    played = rig.robot.apply

    tipped: list[float] = []

    def tipping(states):  # the next evaluation's last step lays the robot down, once
        played(states)
        if not tipped and rig.sim.world.time > tipped_after:
            tip_over(rig)
            tipped.append(rig.sim.world.time)

    tipped_after = rig.sim.world.time + 1.5 * STEP  # at the last step
    rig.robot.apply = tipping  # type: ignore[method-assign]
    result = evaluator(pairs)
    assert tipped and evaluator.pauses == 1 and not rig.sim.world.tipped()
    assert result.measurement.start.t > tipped[0]  # the scored run started after the pause
    assert result.measurement.end.x > result.measurement.start.x  # a forward cycle, upright


def test_a_gait_that_tips_the_robot_every_time_stops_the_search_naming_why(config):
    from hsagait.errors import SearchError
    from hsagait.reward import preset
    from hsagait.search.run import MAX_CUTS, RigEvaluator

    rig = make_sim_rig(config)
    evaluator = RigEvaluator(rig, preset("forward"), cycles=1, step_delay=STEP)
    played = rig.robot.apply
    steps: list[int] = []

    def tipping(states):  # every third step (each evaluation's last) lays the robot down
        played(states)
        steps.append(1)
        if len(steps) % 3 == 0:
            tip_over(rig)

    rig.robot.apply = tipping  # type: ignore[method-assign]
    with pytest.raises(SearchError, match=r"end pose could not be read.*tipped over") as err:
        evaluator(pairs_of(SEED0_GAITS["forward"]))
    assert "keeps the robot on its feet" in str(err.value)
    assert evaluator.pauses == MAX_CUTS


class FakeWall:
    """A wall clock that only moves when slept on (and by ``cost`` per reading)."""

    def __init__(self, cost: float = 0.0) -> None:
        self.t = 1000.0
        self.cost = cost
        self.slept: list[float] = []

    def monotonic(self) -> float:
        self.t += self.cost
        return self.t

    def sleep(self, seconds: float) -> None:
        self.slept.append(seconds)
        self.t += seconds


def test_realtime_paces_the_physics_to_wall_time(config):
    wall = FakeWall()
    clock = SimClock(SimWorld(config.with_sim(realtime=True), wall=wall))
    clock.sleep_until(0.3)
    # Physics waited for the wall after its first 0.1 s chunk (which sets the anchor).
    assert sum(wall.slept) == pytest.approx(0.3 - CHUNK, abs=0.01)
    fast = FakeWall()
    SimClock(SimWorld(config.with_sim(realtime=False), wall=fast)).sleep_until(0.3)
    assert fast.slept == []


def test_realtime_falling_behind_reanchors_instead_of_bursting(config):
    wall = FakeWall(cost=0.2)  # every 0.1 s chunk of physics costs 0.2 s of wall time
    clock = SimClock(SimWorld(config.with_sim(realtime=True), wall=wall))
    clock.sleep_until(1.0)
    assert wall.slept == []  # behind all along
    wall.cost = 0.0  # the machine is fast again: pacing resumes at once, no burst to catch up
    clock.sleep_until(2.0)
    assert sum(wall.slept) == pytest.approx(1.0, abs=0.11)


# --- gaits ----------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_handcrafted_gait_moves_forward(config, seed):
    gait = load_gait(shipped_folder() / "handcrafted.yaml", config)
    m = evaluate(rig_for(config, seed=seed), gait, 5, STEP)
    assert m.speed_mm_s[0] > 0.5  # paper: 2.25 mm/s; the earlier work 3.4 mm/s


@pytest.mark.parametrize(
    ("preset", "axis", "sign"),
    [
        ("forward", 0, 1),
        ("backward", 0, -1),
        ("left", 1, 1),
        ("right", 1, -1),
        ("turn-left", 2, 1),
        ("turn-right", 2, -1),
    ],
)
def test_all_six_directions_are_reachable_with_three_step_gaits(config, preset, axis, sign):
    per_cycle = steady_per_cycle(config, pairs_of(SEED0_GAITS[preset]), cycles=5)
    # at least 1 mm/s or 0.5 deg/s along the preset's axis
    threshold = 0.0003 if axis < 2 else math.radians(0.15)
    assert sign * per_cycle[axis] > threshold, per_cycle
