"""`hsagait goto` and `hsagait trace shape` end to end on the fake rig (drifting forward gait,
at the cage centre)."""

from __future__ import annotations

from pathlib import Path

import pytest

from hsagait.interfaces import NEUTRAL
from hsagait.trace.log import read_log_csv
from tests.cli import one_line_error, run
from tests.trace.fakerig import CLEAN, fake_command_rigs
from tests.trace.test_cli_trace import PNG


@pytest.fixture
def fake(monkeypatch, tmp_path: Path):
    """Commands in tmp_path on a fake rig (drifting forward gait) at the cage centre."""
    return fake_command_rigs(monkeypatch, tmp_path, dict(CLEAN, forward=(0.002, 0.0004, 0.002)))


def test_goto_arrives_and_reports_the_error(fake, tmp_path: Path):
    result = run("goto", "0.51", "0.04", "--theta", "1.2", "--gaits", "gaits")
    assert result.exit_code == 0, result.output
    line = next(ln for ln in result.stdout.splitlines() if ln.startswith("arrived at"))
    error_mm = float(line.split("position error ")[1].split(" mm")[0])
    heading = float(line.split("heading error ")[1].split(" rad")[0])
    assert error_mm <= 5 and heading <= 0.05, line
    rows = read_log_csv(tmp_path / "logs" / "goto.csv")
    assert len(rows) > 10 and (tmp_path / "logs" / "goto.png").read_bytes().startswith(PNG)
    assert fake[0].robot.applied[-1] == NEUTRAL


@pytest.mark.parametrize(
    ("args", "pattern"),
    [
        (["goto", "0.8", "0"], r"target \(0\.800, 0\.000\) m is outside the workspace"),
        (["goto", "0", "0", "--theta", "nan"], r"--theta: value nan must be a finite angle"),
        (["trace", "shape", "circel"], r"unknown shape 'circel' \(did you mean 'circle'\?\)"),
        (["trace", "shape", "S", "--size", "-1"], r"--size: value -1 must be a radius"),
        (["trace", "shape", "circle", "--size", "0.4"], r"larger than the workspace"),
        (
            ["trace", "shape", "circle", "--size", "0.02"],
            r"circle: a left curve of radius \d+ mm is tighter than this gait library can "
            r"follow; the smallest left radius it can do is \d+ mm",
        ),
    ],
)
def test_bad_targets_and_shapes_are_refused_before_moving(fake, args, pattern):
    one_line_error(run(*args, "--gaits", "gaits"), pattern)
    assert all(not rig.robot.applied for rig in fake)  # nothing moved


def test_trace_shape_follows_the_curve(fake, tmp_path: Path):
    result = run("trace", "shape", "circle", "--size", "0.035", "--gaits", "gaits")
    assert result.exit_code == 0, result.output
    assert "closed loop (predictive)" in result.stderr
    rows = read_log_csv(tmp_path / "logs" / "trace-circle.csv")
    cross = [float(r["cross_track"]) for r in rows if r["cross_track"]]
    assert cross and max(cross) < 0.01
    assert (tmp_path / "logs" / "trace-circle.png").read_bytes().startswith(PNG)
