"""Algorithm 1 on a rig: logging, one measurement per boundary, resume, workspace, output."""

from __future__ import annotations

import dataclasses
import itertools
import json
from pathlib import Path

import pytest

from hsagait.config import load_config
from hsagait.errors import RigError, SearchError
from hsagait.gait import gait_files, load_gait, neutral_pairs
from hsagait.interfaces import Pose
from hsagait.reward import preset
from hsagait.search.log import InterruptedRecord, WorkspaceRecord, read_log
from hsagait.search.methods import PAPER
from hsagait.search.plan import SearchPlan
from hsagait.search.run import RigEvaluator, SearchOutcome, run_search
from hsagait.workspace import WorkspaceError, WorkspacePause
from tests.fakes import kinematic_rig
from tests.search_fakes import Interrupting, transition_rig


def make_plan(tmp: Path, config, *, name: str = "forward", rounds: int = 1, **kw) -> SearchPlan:  # type: ignore[no-untyped-def]
    (tmp / "gaits").mkdir(parents=True, exist_ok=True)
    fields = dict(
        reward=preset(name),
        cycles=1,
        step_delay=0.1,
        settle_time=0.0,
        start=neutral_pairs(config),
        rounds=rounds,
        legs=config.legs,
        primitives=config.primitive_names,
        out=tmp / "gaits" / f"{name}.yaml",
        log=tmp / "logs" / f"{name}.jsonl",
        measure_cycles=2,
        measure_repeats=2,
        method=PAPER,  # Algorithm 1 (the model search has tests of its own)
    )
    fields.update(kw)
    return SearchPlan(**fields)  # type: ignore[arg-type]


def evaluations(log: Path) -> list[dict]:
    return [r for r in map(json.loads, log.read_text().splitlines()) if r["type"] == "evaluation"]


@pytest.fixture(scope="module")
def reference(tmp_path_factory, config) -> SearchOutcome:  # type: ignore[no-untyped-def]
    """One uninterrupted search on the history-dependent fake (noise and wear on)."""
    tmp = tmp_path_factory.mktemp("ref")
    return run_search(transition_rig(), make_plan(tmp, config))


def test_search_logs_every_evaluation_and_writes_the_gait(reference, config) -> None:  # type: ignore[no-untyped-def]
    records = [json.loads(x) for x in reference.log.read_text().splitlines()]
    head = records[0]
    assert head["type"] == "header" and head["reward"]["preset"] == "forward"
    assert (head["robot"], head["seed"], head["cycles"], head["rounds"]) == ("sim", 0, 1, 1)
    assert head["step_delay"] == 0.1 and len(head["config_fingerprint"]) == 16
    assert head["start"] == {leg: ["neutral", "neutral"] for leg in "ABCD"}
    evs = [r for r in records if r["type"] == "evaluation"]
    assert [e["n"] for e in evs] == list(range(196))
    best = -1e9
    for e in evs:
        x, y, th = e["velocity_bl"]
        assert e["reward"] == pytest.approx(x - 0.1 * abs(y) - 0.1 * abs(th))
        assert e["velocity"][0] / 0.15 == pytest.approx(x)
        best = max(best, e["reward"])
        assert e["best_reward"] == best
        assert {"candidate", "gait", "start", "end", "time", "best_gait", "leg"} <= e.keys()
    tail = [r["type"] for r in records if r["type"] not in ("evaluation", "workspace")]
    assert tail == ["header", "round", "measure", "done"]
    assert reference.result.reward == best
    # The gait file: pairs, steps, reward, re-measured velocity, provenance.
    gait = load_gait(reference.out, config)
    assert gait.legs == reference.result.pairs
    assert gait.reward == preset("forward").to_dict()
    assert gait.velocity is not None and (gait.velocity.cycles, gait.velocity.repeats) == (2, 2)
    # The final measurement also starts the gait's online estimate (its first cycle, after
    # the search's last evaluation, does not count as steady).
    assert gait.online is not None and gait.online.steady is not None
    assert (gait.online.steady.cycles, gait.online.interleaved.cycles) == (3, 4)  # type: ignore[union-attr]
    prov = gait.provenance
    assert (prov["robot"], prov["seed"], prov["evaluations"], prov["rounds"]) == ("sim", 0, 196, 1)
    assert prov["log"] == str(reference.log) and prov["date"]
    assert reference.motion_time == pytest.approx(196 * 3 * 0.1)


def test_one_measurement_per_boundary(reference) -> None:  # type: ignore[no-untyped-def]
    records = [json.loads(x) for x in reference.log.read_text().splitlines()]
    previous = None
    chained = 0
    for r in records:
        if r["type"] == "workspace":
            previous = None
        elif r["type"] == "evaluation":
            if previous is not None:
                assert r["start"] == previous["end"]
                chained += 1
            previous = r
    assert chained >= 190  # all but those right after a workspace pause


def test_pose_read_once_per_boundary(tmp_path, config) -> None:  # type: ignore[no-untyped-def]
    rig = transition_rig(noise=0.0, wear=0.0)
    robot = rig.poses
    ev = RigEvaluator(rig, preset("forward"), cycles=2, step_delay=0.1, settle_time=0.25)
    gait = {**neutral_pairs(config), "A": ("extend", "tilt_front"), "B": ("tilt_left", "extend")}
    results = [ev(gait) for _ in range(10)]
    assert robot.poses_read == 11 and ev.pauses == 0
    for before, after in itertools.pairwise(results):
        assert after.measurement.start is before.measurement.end
    # Settle time passes on the rig's clock before each measurement: 2 cycles x 3 steps x 0.1 s
    # of motion plus 0.25 s of settling between consecutive end poses.
    t = [r.measurement.end.t for r in results]
    assert all(b - a == pytest.approx(0.6 + 0.25) for a, b in itertools.pairwise(t))


@pytest.mark.parametrize("interrupt_at", [1, 4, 299, 451, 587])
def test_interrupted_then_resumed_equals_uninterrupted(
    tmp_path,
    config,
    reference,
    interrupt_at,  # type: ignore[no-untyped-def]
) -> None:
    plan = make_plan(tmp_path, config)
    with pytest.raises(KeyboardInterrupt):
        run_search(transition_rig(interrupt_at=interrupt_at), plan)
    log = read_log(plan.log)
    assert isinstance(log.records[-1], InterruptedRecord)
    done = len(log.evaluations)
    assert done < 196
    outcome = run_search(transition_rig(), SearchPlan.from_log(log), resume=log)
    assert outcome.result.pairs == reference.result.pairs
    assert outcome.result.reward == reference.result.reward
    assert outcome.from_log == done and outcome.replay_mismatches == 0
    assert outcome.live_evaluations == 196 - done
    assert [e["reward"] for e in evaluations(plan.log)] == [
        e["reward"] for e in evaluations(reference.log)
    ]
    assert outcome.gait.velocity == reference.gait.velocity


def test_twice_interrupted_with_a_torn_last_line(tmp_path, config, reference) -> None:  # type: ignore[no-untyped-def]
    plan = make_plan(tmp_path, config)
    with pytest.raises(KeyboardInterrupt):
        run_search(transition_rig(interrupt_at=200), plan)
    with open(plan.log, "a") as handle:
        handle.write('{"type": "evaluation", "n": 6')  # power cut mid-write
    log = read_log(plan.log)
    assert log.truncated
    with pytest.raises(KeyboardInterrupt):
        run_search(transition_rig(interrupt_at=400), plan, resume=log)
    log = read_log(plan.log)
    assert not log.truncated and 60 < len(log.evaluations) < 196
    outcome = run_search(transition_rig(), plan, resume=log)
    assert outcome.result.pairs == reference.result.pairs
    assert [e["n"] for e in evaluations(plan.log)] == list(range(196))


def test_resume_without_replay_runs_only_the_rest(tmp_path, config) -> None:  # type: ignore[no-untyped-def]
    plan = make_plan(tmp_path, config)
    with pytest.raises(KeyboardInterrupt):
        run_search(transition_rig(interrupt_at=301), plan)
    log = read_log(plan.log)
    rig = transition_rig()
    outcome = run_search(rig.with_(replays_on_resume=False), plan, resume=log)
    assert outcome.from_log == len(log.evaluations) and outcome.live_evaluations == 196 - len(
        log.evaluations
    )
    # Nothing already logged was played again: 3 steps per remaining evaluation + measurement
    # runs (2 x 2 cycles x 3 steps) + one neutral step per workspace pause + the steps of
    # cut runs (0.1 s each) + the final neutral.
    records = [json.loads(x) for x in plan.log.read_text().splitlines()]
    after = records[[r["type"] for r in records].index("resumed") :]
    cuts = [r["cut"] for r in after if r["type"] == "workspace" and "cut" in r]
    cut_steps = sum(round((c["end"][3] - c["start"][3]) / 0.1) for c in cuts)
    steps = 3 * outcome.live_evaluations + 12 + outcome.pauses + cut_steps + 1
    assert rig.poses.applied == steps


def test_refinement_rounds_on_a_rig(tmp_path, config, reference) -> None:  # type: ignore[no-untyped-def]
    plan = make_plan(tmp_path, config, start=reference.result.pairs, rounds=2, command="refine")
    outcome = run_search(transition_rig(seed=3), plan)
    assert outcome.result.evaluations == 392
    (b1, a1), (b2, a2) = outcome.round_rewards
    assert b1 is not None and a1 >= b1 and b2 is not None and a2 >= b2
    assert load_gait(plan.out, config).provenance["rounds"] == 2


def test_existing_gait_is_kept_out_of_the_library(tmp_path, config, reference) -> None:  # type: ignore[no-untyped-def]
    plan = make_plan(tmp_path, config, name="left")
    plan.out.write_text("old contents\n")
    outcome = run_search(transition_rig(), plan)
    assert outcome.backup is not None and outcome.backup.read_text() == "old contents\n"
    assert outcome.backup.parent == plan.out.parent / ".history"
    assert gait_files(plan.out.parent) == [plan.out]


def test_unwritable_output_is_refused_before_the_robot_moves(tmp_path, config) -> None:  # type: ignore[no-untyped-def]
    rig = transition_rig()
    (tmp_path / "afile").write_text("")
    plan = make_plan(tmp_path, config, out=tmp_path / "afile" / "forward.yaml")
    with pytest.raises(SearchError, match=r"afile is a file, not a folder"):
        run_search(rig, plan)
    assert rig.poses.applied == 0 and not plan.log.exists()


def test_an_error_sends_the_robot_to_neutral_and_keeps_the_log(tmp_path, config) -> None:  # type: ignore[no-untyped-def]
    rig = transition_rig()
    robot = rig.poses

    class Failing:
        def __init__(self) -> None:
            self.n = 0

        def apply(self, states) -> None:  # type: ignore[no-untyped-def]
            self.n += 1
            if self.n == 50:
                raise RigError("servo link lost")
            robot.apply(states)

        def neutral(self) -> None: ...
        def relax(self) -> None: ...
        def close(self) -> None: ...

    rig = rig.with_(robot=Failing())
    plan = make_plan(tmp_path, config)
    with pytest.raises(RigError):
        run_search(rig, plan)
    assert (robot.prev == 0).all()  # the last applied step is all-neutral
    log = read_log(plan.log)
    assert isinstance(log.records[-1], InterruptedRecord)
    assert "servo link lost" in log.records[-1].reason
    assert len(log.evaluations) == 16


def _stepper(rig_start: Pose, config):  # type: ignore[no-untyped-def]
    """+1 cm along table x for every non-neutral step applied, in a cage centred on the
    origin tag (so the poses below read as offsets from the centre)."""
    config = dataclasses.replace(
        config, workspace=dataclasses.replace(config.workspace, center=(0.0, 0.0))
    )
    return kinematic_rig(
        lambda s: (0.01, 0.0, 0.0) if any(v != 0.5 for v in s) else (0.0, 0.0, 0.0),
        start=rig_start,
        config=config,
    )


WALKER = {
    "A": ("extend", "contract"),
    "B": ("neutral", "neutral"),
    "C": ("neutral", "neutral"),
    "D": ("neutral", "neutral"),
}


def test_workspace_pause_on_the_simulator_recenters_and_repeats(config) -> None:  # type: ignore[no-untyped-def]
    rig = _stepper(Pose(0.26, 0.0, 0.0, 0.0), config)  # 0.115 m from the wall, margin 0.1
    robot = rig.robot
    rig = rig.with_(recenter=lambda: setattr(robot, "x", 0.0))
    records: list[WorkspaceRecord] = []
    ev = RigEvaluator(rig, preset("forward"), cycles=3, step_delay=0.1, record=records.append)
    result = ev(WALKER)
    # 3 cycles x 2 moving steps = 6 cm: ends 0.055 m from the wall -> cut, recentred, repeated.
    assert [r.action for r in records] == ["recenter"]
    assert records[0].cut is not None
    assert records[0].cut["start"][0] == pytest.approx(0.26)
    assert records[0].cut["end"][0] == pytest.approx(0.32)
    assert result.measurement.start.x == 0.0 and result.measurement.end.x == pytest.approx(0.06)
    assert ev.evaluations == 1 and ev.pauses == 1
    # Starting within the margin pauses before playing.
    robot.x = 0.3
    ev = RigEvaluator(rig, preset("forward"), cycles=1, step_delay=0.1, record=records.append)
    result = ev(WALKER)
    assert records[-1].reason == "robot near the cage wall" and records[-1].cut is None
    assert result.measurement.start.x == 0.0


def test_workspace_pause_on_hardware_asks_the_user(config) -> None:  # type: ignore[no-untyped-def]
    rig = _stepper(Pose(0.0, 0.3, 0.0, 0.0), config)
    robot = rig.robot
    pauses: list[WorkspacePause] = []

    def user(pause: WorkspacePause) -> None:
        pauses.append(pause)
        robot.x, robot.y = 0.05, -0.02  # the user carries the robot back

    records: list[WorkspaceRecord] = []
    ev = RigEvaluator(
        rig, preset("forward"), cycles=1, step_delay=0.1, prompt=user, record=records.append
    )
    result = ev(WALKER)
    assert len(pauses) == 1 and pauses[0].distance == pytest.approx(0.075)
    assert pauses[0].margin == 0.1 and records[0].action == "user"
    assert result.measurement.start.x == pytest.approx(0.05)
    assert result.measurement.start.y == pytest.approx(-0.02)


def test_workspace_without_any_recovery_stops_with_a_reason(config) -> None:  # type: ignore[no-untyped-def]
    rig = _stepper(Pose(0.0, 0.3, 0.0, 0.0), config)
    ev = RigEvaluator(rig, preset("forward"), cycles=1, step_delay=0.1)
    with pytest.raises(WorkspaceError, match="robot near the cage wall"):
        ev(WALKER)


@pytest.fixture(scope="module")
def sim_reference(tmp_path_factory):  # type: ignore[no-untyped-def]
    from hsagait.factory import make_sim_rig

    config = load_config(search_cwd=False).with_sim(seed=4, pose="truth")
    tmp = tmp_path_factory.mktemp("simref")
    return config, run_search(make_sim_rig(config), make_plan(tmp, config, name="right"))


@pytest.mark.parametrize("interrupt_at", [2, 430])
def test_on_the_simulator_resume_equals_uninterrupted(
    tmp_path, sim_reference, interrupt_at
) -> None:  # type: ignore[no-untyped-def]
    """A fresh simulator with the same seed, fast-forwarded through the logged evaluations
    (unlogged, unscored), is in exactly the state the interrupted one had."""
    from hsagait.factory import make_sim_rig

    config, reference = sim_reference
    plan = make_plan(tmp_path, config, name="right")
    rig = make_sim_rig(config)  # ground-truth poses (the CLI test goes through the tracker)
    rig = rig.with_(robot=Interrupting(rig.robot, interrupt_at))
    with pytest.raises(KeyboardInterrupt):
        run_search(rig, plan)
    log = read_log(plan.log)
    outcome = run_search(make_sim_rig(config), plan, resume=log)
    assert outcome.replay_mismatches == 0 and outcome.from_log == len(log.evaluations)
    assert outcome.result.pairs == reference.result.pairs
    assert outcome.result.reward == reference.result.reward
    assert [e["reward"] for e in evaluations(plan.log)] == [
        e["reward"] for e in evaluations(reference.log)
    ]


def test_a_two_round_refinement_resumes_across_the_round_boundary(tmp_path, config) -> None:  # type: ignore[no-untyped-def]
    start = {**neutral_pairs(config), "B": ("extend", "tilt_left")}
    kw = dict(start=start, rounds=2, command="refine", source_gait="gaits/x.yaml")
    whole = run_search(transition_rig(seed=5), make_plan(tmp_path / "a", config, **kw))
    plan = make_plan(tmp_path / "b", config, **kw)
    with pytest.raises(KeyboardInterrupt):
        run_search(transition_rig(seed=5, interrupt_at=3 * 196 + 40), plan)  # in round 2
    log = read_log(plan.log)
    assert 196 < len(log.evaluations) < 392
    resumed_plan = SearchPlan.from_log(log)
    assert resumed_plan.start == start and resumed_plan.rounds == 2
    assert resumed_plan.command == "refine"
    assert resumed_plan.source_gait == str(Path("gaits/x.yaml").absolute())  # stored absolute
    outcome = run_search(transition_rig(seed=5), resumed_plan, resume=log)
    assert outcome.result.pairs == whole.result.pairs
    assert outcome.round_rewards == whole.round_rewards
