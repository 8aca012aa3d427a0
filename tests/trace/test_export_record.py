"""`--record` on goto, trace and play (hsagait.export.record) on the fake rig: the recording
holds the pose log's rows at its times, the target, the poses and the servo commands, and
the export of the pose log writes the same rows."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
import yaml

from hsagait.export.model import LOG, POSE, SERVOS, TARGET, TF, TRACE_ROW, nanoseconds
from hsagait.trace.log import read_log_csv
from tests.cli import one_line_error, run
from tests.trace.fakerig import CLEAN, fake_command_rigs

mcap_reader = pytest.importorskip("mcap.reader")


@pytest.fixture
def fake(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> Any:
    return fake_command_rigs(monkeypatch, tmp_path, dict(CLEAN, forward=(0.002, 0.0004, 0.002)))


def read(path: Path) -> list[tuple[Any, Any, Any]]:
    with open(path, "rb") as handle:
        return list(mcap_reader.make_reader(handle).iter_messages())


def on(items: list[tuple[Any, Any, Any]], topic: str) -> list[Any]:
    return [m for _, c, m in items if c.topic == topic]


def test_a_recorded_goto_holds_its_pose_log_rows_target_and_commands(
    fake: Any, tmp_path: Path
) -> None:
    result = run("goto", "0.47", "0.01", "--gaits", "gaits", "--record", "out/goto.mcap")
    assert result.exit_code == 0, result.output
    assert "created folder out" in result.output
    rows = read_log_csv(tmp_path / "logs" / "goto.csv")
    items = read(tmp_path / "out" / "goto.mcap")
    recorded = on(items, TRACE_ROW)
    assert [json.loads(m.data)["event"] for m in recorded] == [r["event"] for r in rows]
    # The CSV keeps t to 0.1 ms; the recording the pose's own time.
    assert [m.log_time for m in recorded] == pytest.approx(
        [nanoseconds(float(r["t"])) for r in rows], abs=1e5
    )
    assert len(on(items, TARGET)) == 1 and on(items, SERVOS) and on(items, TF)
    assert len(on(items, POSE)) >= len(rows)
    assert b"run finished" in on(items, LOG)[-1].data
    # The export of the pose log writes the same rows (the recording adds target, commands).
    assert run("export", "logs/goto.csv").exit_code == 0
    exported = read(tmp_path / "logs" / "goto.mcap")
    ours = [json.loads(m.data) for m in recorded]
    theirs = [json.loads(m.data) for m in on(exported, TRACE_ROW)]
    for mine, logged in zip(ours, theirs, strict=True):  # the CSV keeps 0.01 mm
        assert mine.pop("cross_track_mm", 0) == pytest.approx(
            logged.pop("cross_track_mm", 0), abs=0.01
        )
        assert mine == logged
    assert {c.topic for _, c, _ in exported} <= {c.topic for _, c, _ in items}


def test_a_recorded_trace_and_play(fake: Any, tmp_path: Path) -> None:
    (tmp_path / "line.csv").write_text("0.0,0.0\n0.06,0.0\n")
    result = run(
        "trace", "path", "line.csv", "--place", "robot", "--gaits", "gaits", "--record", "c.mcap"
    )
    assert result.exit_code == 0, result.output
    items = read(tmp_path / "c.mcap")
    assert len(on(items, TRACE_ROW)) == len(read_log_csv(tmp_path / "logs" / "trace-line.csv"))
    assert len(on(items, TARGET)) == 1
    result = run("play", "gaits/forward.yaml", "--cycles", "2", "--record", "p.mcap")
    assert result.exit_code == 0, result.output
    steps = yaml.safe_load((tmp_path / "gaits" / "forward.yaml").read_text())["steps"]
    commands = on(read(tmp_path / "p.mcap"), SERVOS)
    assert len(commands) == 2 * len(steps) + 1  # two cycles, then neutral


def test_a_recording_must_be_an_mcap_file(fake: Any, tmp_path: Path) -> None:
    one_line_error(
        run("goto", "0.51", "0.04", "--gaits", "gaits", "--record", "g.rrd"),
        r"--record g\.rrd: a recording must end in \.mcap",
    )
    assert not (tmp_path / "logs").exists()
