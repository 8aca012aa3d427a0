"""hsagait export and --record (hsagait.export): the files read back with the mcap reader and
rosbags, and checked against the run's own log."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any

import pytest

from hsagait.config import load_config
from hsagait.export import LAYOUTS, layout_path
from hsagait.export.model import (
    CAMERA,
    EVALUATION,
    LOG,
    POSE,
    SERVOS,
    TF,
    TRACE_ROW,
    TRUTH,
    nanoseconds,
)
from hsagait.export.record import Recording
from hsagait.interfaces import Pose
from hsagait.search.log import read_log
from hsagait.search.run import run_search
from hsagait.trace.log import CORRECTION, PRIMARY, START, PoseLog
from tests.cli import one_line_error, run
from tests.search_fakes import transition_rig
from tests.test_search_run import make_plan

mcap_reader = pytest.importorskip("mcap.reader")
messages = pytest.importorskip("foxglove.messages")
rosbag2 = pytest.importorskip("rosbags.rosbag2")
typesys = pytest.importorskip("rosbags.typesys")
from mcap.exceptions import McapError  # noqa: E402
from mcap.reader import NonSeekingReader, make_reader  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
TYPESTORE = typesys.get_typestore(typesys.Stores.ROS2_JAZZY)


@pytest.fixture(scope="module")
def searched(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """A whole search (Algorithm 1, 196 evaluations, workspace pauses) on the fake rig,
    recorded: its log and its recording."""
    tmp = tmp_path_factory.mktemp("searched")
    config = load_config(search_cwd=False)
    recording = Recording(tmp / "run.mcap", config)
    with recording:
        rig = recording.wrap(transition_rig())
        outcome = run_search(
            rig, make_plan(tmp, config), observer=recording.observer(lambda event: None)
        )
    return outcome.log, tmp / "run.mcap"


def read_mcap(path: Path) -> list[tuple[Any, Any, Any]]:
    """Every (schema, channel, message) of a complete MCAP file, in log-time order."""
    with open(path, "rb") as handle:
        return list(make_reader(handle).iter_messages())


def read_recovered(path: Path) -> list[tuple[Any, Any, Any]]:
    """The messages of an MCAP file cut short (no summary, a torn last record): read in file
    order up to the first record that is not whole."""
    out = []
    with open(path, "rb") as handle:
        try:
            for item in NonSeekingReader(handle).iter_messages(log_time_order=False):
                out.append(item)
        except (McapError, EOFError, ValueError):
            pass  # the torn end of a killed recording
    return out


def on(items: list[tuple[Any, Any, Any]], topic: str) -> list[tuple[Any, Any, Any]]:
    return [item for item in items if item[1].topic == topic]


def evaluations_of(log: Path) -> list[dict[str, Any]]:
    lines = [json.loads(x) for x in log.read_text().splitlines() if x.strip()]
    return [r for r in lines if r["type"] == "evaluation"]


def pose_bytes(x: float, y: float, theta: float, t: float) -> bytes:
    """foxglove.PoseInFrame of a logged pose, encoded as the export must write it."""
    ns = nanoseconds(t)
    return messages.PoseInFrame(
        timestamp=messages.Timestamp(sec=ns // 10**9, nsec=ns % 10**9),
        frame_id="table",
        pose=messages.Pose(
            position=messages.Vector3(x=x, y=y, z=0.0),
            orientation=messages.Quaternion(
                x=0.0, y=0.0, z=math.sin(theta / 2), w=math.cos(theta / 2)
            ),
        ),
    ).encode()


def export(*args: str) -> None:
    result = run("export", *args)
    assert result.exit_code == 0, result.output


def test_a_search_log_as_mcap_holds_every_evaluation_pose_and_pause(
    searched: tuple[Path, Path], tmp_path: Path
) -> None:
    log, _ = searched
    export(str(log), "--to", str(tmp_path / "s.mcap"))
    items = read_mcap(tmp_path / "s.mcap")
    evaluations = evaluations_of(log)
    schemas = {channel.topic: schema.name for schema, channel, _ in items}
    assert schemas == {
        POSE: "foxglove.PoseInFrame",
        TF: "foxglove.FrameTransform",
        EVALUATION: "hsagait.SearchEvaluation",
        LOG: "foxglove.Log",
    }
    rewards = on(items, EVALUATION)
    assert len(rewards) == len(evaluations) == 196
    for (schema, channel, message), logged in zip(rewards, evaluations, strict=True):
        data = json.loads(message.data)
        assert (data["n"], data["reward"], data["best_reward"]) == (
            logged["n"], logged["reward"], logged["best_reward"],
        )  # fmt: skip
        assert message.log_time == nanoseconds(logged["end"][3])  # the rig time it ended
        assert channel.message_encoding == "json" and schema.encoding == "jsonschema"
    # Every logged pose once (an evaluation starts where the last ended), bytes as Foxglove's.
    logged_poses = []
    for e in evaluations:
        for pose in (e["start"], e["end"]):
            if not logged_poses or logged_poses[-1] != pose:
                logged_poses.append(pose)
    poses = on(items, POSE)
    assert [m.data for _, _, m in poses] == [pose_bytes(*p) for p in logged_poses]
    assert [m.log_time for _, _, m in poses] == [nanoseconds(p[3]) for p in logged_poses]
    assert len(on(items, TF)) == len(poses)
    lines = [json.loads(x) for x in log.read_text().splitlines()]
    pauses = [r for r in lines if r["type"] == "workspace"]
    assert pauses, "the fake rig's search pauses at the walls"
    logs = [m.data for _, _, m in on(items, LOG)]
    assert sum(b"workspace pause" in d for d in logs) == len(pauses)
    assert any(b"done: reward" in d for d in logs)


def test_a_search_log_as_a_rosbag2_holds_the_same_messages(
    searched: tuple[Path, Path], tmp_path: Path
) -> None:
    log, _ = searched
    export(str(log), "--to", str(tmp_path / "s.mcap"))
    export(str(log), "--format", "rosbag2", "--to", str(tmp_path / "bag"))
    counts = Counter(channel.topic for _, channel, _ in read_mcap(tmp_path / "s.mcap"))
    evaluations = evaluations_of(log)
    with rosbag2.Reader(tmp_path / "bag") as bag:
        types = {c.topic: c.msgtype for c in bag.connections}
        assert types == {
            POSE: "geometry_msgs/msg/PoseStamped",
            TF: "tf2_msgs/msg/TFMessage",
            EVALUATION: "std_msgs/msg/String",
            LOG: "rcl_interfaces/msg/Log",
        }
        read = [
            (c.topic, stamp, TYPESTORE.deserialize_cdr(raw, c.msgtype))
            for c, stamp, raw in bag.messages()
        ]
    assert Counter(topic for topic, _, _ in read) == counts
    rewards = [(stamp, json.loads(m.data)) for topic, stamp, m in read if topic == EVALUATION]
    assert [d["reward"] for _, d in rewards] == [e["reward"] for e in evaluations]
    assert [stamp for stamp, _ in rewards] == [nanoseconds(e["end"][3]) for e in evaluations]
    first = next(m for topic, _, m in read if topic == POSE)
    x, y, theta, t = evaluations[0]["start"]
    assert first.header.frame_id == "table"
    assert first.header.stamp.sec * 10**9 + first.header.stamp.nanosec == nanoseconds(t)
    assert (first.pose.position.x, first.pose.position.y) == (x, y)
    assert 2 * math.atan2(first.pose.orientation.z, first.pose.orientation.w) == pytest.approx(
        theta
    )
    levels = {m.level for topic, _, m in read if topic == LOG}
    assert levels == {20, 30}  # info, and a warning per pause


def test_a_recording_holds_what_the_export_of_its_log_holds_and_the_servo_commands(
    searched: tuple[Path, Path], tmp_path: Path
) -> None:
    log, recorded = searched
    items = read_mcap(recorded)
    evaluations = evaluations_of(log)
    rewards = [json.loads(m.data) for _, _, m in on(items, EVALUATION)]
    assert [r["reward"] for r in rewards] == [e["reward"] for e in evaluations]
    assert [m.log_time for _, _, m in on(items, EVALUATION)] == [
        nanoseconds(e["end"][3]) for e in evaluations
    ]
    export(str(log), "--to", str(tmp_path / "s.mcap"))
    exported = {channel.topic for _, channel, _ in read_mcap(tmp_path / "s.mcap")}
    assert exported | {SERVOS} == {channel.topic for _, channel, _ in items}
    # Every logged pose was read through the recorded rig (and more: the pauses' readings).
    recorded_poses = {m.data for _, _, m in on(items, POSE)}
    assert all(pose_bytes(*e["end"]) in recorded_poses for e in evaluations)
    commands = on(items, SERVOS)
    assert {schema.name for schema, _, _ in commands} == {"foxglove.JointStates"}
    # An evaluation of one cycle sends its three steps (Algorithm 1's gaits), each a command.
    assert len(commands) >= 3 * len(evaluations)
    assert [m.log_time for _, _, m in commands] == sorted(m.log_time for _, _, m in commands)


def trace_log(path: Path, *, cut: bool = False) -> Path:
    """A trace's pose log: a start, primary and corrective rows, ground truth beside them."""
    log = PoseLog(path=((0.4, 0.0), (0.6, 0.0)), mode="closed loop")
    rows = [
        (START, 0.0, 0.40, ""),
        (PRIMARY, 1.5, 0.45, "forward"),
        (CORRECTION, 3.0, 0.47, "left"),
    ]
    for event, t, x, gait in rows:
        pose, truth = Pose(x, 0.002, 0.01, t), Pose(x + 0.001, 0.0025, 0.011, t)
        log.add(
            pose, event, phase="path", segment=0, kind="translate", gait=gait, cycles=2, truth=truth
        )
    text = log.to_csv()
    path.write_text(text[:-7] if cut else text)
    return path


def test_a_trace_log_exports_poses_truth_rows_and_corrections(tmp_path: Path) -> None:
    log = trace_log(tmp_path / "trace-N.csv")
    export(str(log))  # default: beside the log, .mcap
    items = read_mcap(tmp_path / "trace-N.mcap")
    assert Counter(c.topic for _, c, _ in items) == {
        POSE: 3, TRUTH: 3, TF: 6, TRACE_ROW: 3, LOG: 1,
    }  # fmt: skip
    rows = [json.loads(m.data) for _, _, m in on(items, TRACE_ROW)]
    assert [r["event"] for r in rows] == [START, PRIMARY, CORRECTION]
    assert rows[2]["cross_track_mm"] == pytest.approx(2.0)
    assert [m.log_time for _, _, m in on(items, POSE)] == [0, 1_500_000_000, 3_000_000_000]
    assert b"correction: left x 2" in on(items, LOG)[0][2].data
    export(str(log), "--format", "rosbag2")
    with rosbag2.Reader(tmp_path / "trace-N-rosbag2") as bag:
        assert {c.topic: c.msgcount for c in bag.connections} == {
            POSE: 3, TRUTH: 3, TF: 6, TRACE_ROW: 3, LOG: 1,
        }  # fmt: skip


def test_an_interrupted_log_exports_what_it_has(
    searched: tuple[Path, Path], tmp_path: Path
) -> None:
    log, _ = searched
    lines = log.read_bytes().splitlines(keepends=True)
    cut = tmp_path / "cut.jsonl"
    cut.write_bytes(b"".join(lines[:11]) + lines[11][:40])  # header + 10 lines, a torn 11th
    result = run("export", str(cut))
    assert result.exit_code == 0, result.output
    assert "cut short" in result.stderr
    expected = [r for r in map(json.loads, lines[:11]) if r["type"] == "evaluation"]
    items = read_mcap(tmp_path / "cut.mcap")
    assert [json.loads(m.data)["n"] for _, _, m in on(items, EVALUATION)] == [
        e["n"] for e in expected
    ]
    trace = trace_log(tmp_path / "t.csv", cut=True)
    export(str(trace))
    assert len(on(read_mcap(tmp_path / "t.mcap"), TRACE_ROW)) == 2


@pytest.mark.parametrize(
    ("content", "pattern"),
    [
        (b"hello, world\n", r"not an hsagait log"),
        (b"\x89PNG\r\n\x1a\n\x00\x00", r"not an hsagait log"),
        (b"", r"not an hsagait log"),
        (
            b'{"type": "header", "kind": "hsagait-search-log", "format": 3}\n',
            r"format 3 is not supported",
        ),
        (b"t,x,y,theta,event\n0.0,0.4,zero,0.0,start\n", r"line 2: not a pose-log row"),
    ],
)
def test_a_file_that_is_not_a_log_is_one_line(tmp_path: Path, content: bytes, pattern: str) -> None:
    path = tmp_path / "x.jsonl"
    path.write_bytes(content)
    one_line_error(run("export", str(path)), pattern)
    assert not (tmp_path / "x.mcap").exists()


def test_bad_destinations_are_one_line_before_anything_is_read(tmp_path: Path) -> None:
    log = trace_log(tmp_path / "t.csv")
    one_line_error(
        run("export", str(log), "--to", str(tmp_path / "t.bag")), r"--to .*must end in \.mcap"
    )
    (tmp_path / "bag").mkdir()
    one_line_error(
        run("export", str(log), "--format", "rosbag2", "--to", str(tmp_path / "bag")),
        r"--to .*already exists",
    )
    one_line_error(run("export", str(log), "--format", "ros"), r"--format: unknown format 'ros'")
    one_line_error(run("export", str(tmp_path / "missing.csv")), r"log not found")


def test_a_replaced_export_is_kept_in_history(tmp_path: Path) -> None:
    log = trace_log(tmp_path / "t.csv")
    export(str(log))
    result = run("export", str(log))
    assert result.exit_code == 0 and "previous kept as" in result.output
    assert len(list((tmp_path / ".history").glob("t.*.mcap"))) == 1


def layout_topics(layout: Any) -> set[str]:
    """Every topic a Foxglove layout names: 3D panel topic keys, a Log or Raw Messages
    panel's topic, the topic of each plotted message path (``/topic.field``)."""
    found: set[str] = set()

    def walk(node: Any) -> None:
        if isinstance(node, dict):
            for key, value in node.items():
                if isinstance(key, str) and key.startswith("/"):
                    found.add(key)
                walk(value)
        elif isinstance(node, list):
            for value in node:
                walk(value)
        elif isinstance(node, str) and node.startswith("/"):
            found.add(node.split(".", 1)[0].split("{", 1)[0])

    walk(layout)
    return found


def test_the_shipped_layouts_name_only_topics_the_export_writes(
    searched: tuple[Path, Path], tmp_path: Path
) -> None:
    log, _ = searched
    export(str(log), "--to", str(tmp_path / "s.mcap"))
    export(str(trace_log(tmp_path / "t.csv")))
    written = {
        "search": {c.topic for _, c, _ in read_mcap(tmp_path / "s.mcap")},
        "trace": {c.topic for _, c, _ in read_mcap(tmp_path / "t.mcap")},
    }
    for kind in LAYOUTS:
        layout = json.loads(layout_path(kind).read_text())
        assert layout["version"] == 1 and layout["content"]["type"] == "split"
        named = layout_topics(layout)
        assert {POSE, LOG} <= named
        assert named <= written[kind], (kind, named - written[kind])
    assert EVALUATION in layout_topics(json.loads(layout_path("search").read_text()))
    assert TRACE_ROW in layout_topics(json.loads(layout_path("trace").read_text()))


def test_a_recording_killed_with_sigkill_opens_with_everything_up_to_the_kill(
    tmp_path: Path,
) -> None:
    (tmp_path / "gaits").mkdir()
    env = dict(os.environ, PYTHONPATH=str(REPO), HSAGAIT_WIDTH="200")
    command = [
        sys.executable, "-m", "hsagait", "search", "--reward", "forward", "--cycles", "1",
        "--log", "run.jsonl", "--record", "run.mcap",
    ]  # fmt: skip
    process = subprocess.Popen(
        command, cwd=tmp_path, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    try:
        deadline = time.monotonic() + 60
        seen = 0
        while seen < 3:
            assert process.poll() is None, "the search ended before it was killed"
            assert time.monotonic() < deadline, "no evaluation recorded within 60 s"
            time.sleep(0.05)
            if (tmp_path / "run.mcap").exists():
                seen = len(on(read_recovered(tmp_path / "run.mcap"), EVALUATION))
    finally:
        process.send_signal(signal.SIGKILL)
        process.wait()
    assert process.returncode == -signal.SIGKILL
    items = read_recovered(tmp_path / "run.mcap")
    recorded = [json.loads(m.data) for _, _, m in on(items, EVALUATION)]
    logged = evaluations_of(tmp_path / "run.jsonl")
    assert len(recorded) >= seen
    # Each evaluation is logged, then recorded: the recording holds every logged one but at
    # most the one the kill fell between.
    assert len(logged) - 1 <= len(recorded) <= len(logged)
    assert [r["reward"] for r in recorded] == [e["reward"] for e in logged[: len(recorded)]]
    assert [m.log_time for _, _, m in on(items, EVALUATION)] == [
        nanoseconds(e["end"][3]) for e in logged[: len(recorded)]
    ]
    assert on(items, POSE) and on(items, SERVOS)
    # The simulated camera's frames, JPEG, each stamped with the rig time it was rendered at;
    # a pose is stamped with its frame's time, so each frame's time is a pose's.
    frames = on(items, CAMERA)
    assert frames and {s.name for s, _, _ in frames} == {"foxglove.CompressedImage"}
    assert all(b"\xff\xd8\xff" in m.data for _, _, m in frames)  # a JPEG inside
    pose_times = {m.log_time for _, _, m in on(items, POSE)}
    assert {m.log_time for _, _, m in frames} <= pose_times
    # Killed before the end: no footer (a finished file ends with the magic after it).
    assert not (tmp_path / "run.mcap").read_bytes().endswith(b"\x89MCAP0\r\n")
    assert read_log(tmp_path / "run.jsonl").evaluations  # the search log survives too


def test_record_takes_one_search(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    one_line_error(
        run("search", "--reward", "all", "--record", "all.mcap"),
        r"--record records one search; with --reward all record each preset on its own",
    )
    one_line_error(
        run("search", "--reward", "forward", "--record", "run.txt"),
        r"--record run\.txt: a recording must end in \.mcap",
    )
    assert (
        not (tmp_path / "all.mcap").exists() and not (tmp_path / "gaits" / "forward.yaml").exists()
    )


def test_without_the_extra_export_and_record_are_one_line_naming_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    log = trace_log(tmp_path / "t.csv")
    monkeypatch.setitem(sys.modules, "rosbags", None)  # as if not installed
    one_line_error(
        run("export", str(log), "--format", "rosbag2"),
        r"export needs rosbags: install the 'export' extra \(pip install -e '\.\[export\]'\)",
    )
    monkeypatch.setitem(sys.modules, "mcap", None)
    one_line_error(run("export", str(log)), r"export needs mcap: install the 'export' extra")
    monkeypatch.chdir(tmp_path)
    one_line_error(
        run("search", "--reward", "forward", "--record", "r.mcap"), r"needs mcap.*'export' extra"
    )
    assert not (tmp_path / "t.mcap").exists() and not (tmp_path / "r.mcap").exists()


def test_a_track_csv_exports_its_poses(tmp_path: Path) -> None:
    log = tmp_path / "track.csv"
    log.write_text(
        "frame,t,x,y,theta,quality\n0,0.000,0.45,0.0,0.0,0.99\n3,0.200,0.46,0.01,0.1,0.98\n"
    )
    export(str(log))
    items = read_mcap(tmp_path / "track.mcap")
    assert Counter(c.topic for _, c, _ in items) == {POSE: 2, TF: 2}
    assert [m.data for _, _, m in on(items, POSE)] == [
        pose_bytes(0.45, 0.0, 0.0, 0.0),
        pose_bytes(0.46, 0.01, 0.1, 0.2),
    ]
