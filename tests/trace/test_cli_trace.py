"""`hsagait trace` and `hsagait measure` end to end: on the fake rig, and on the simulator."""

from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest

from hsagait.cli import common
from hsagait.config import load_config
from hsagait.gait import load_gait
from hsagait.interfaces import NEUTRAL
from hsagait.trace.log import read_log_csv
from tests.cli import one_line_error, run
from tests.conftest import SHIPPED
from tests.trace.fakerig import CLEAN, fake_command_rigs, write_library

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture
def fake(monkeypatch, tmp_path: Path):
    """Run commands in tmp_path on a fake rig (drifting forward gait) at the cage centre."""
    return fake_command_rigs(monkeypatch, tmp_path, dict(CLEAN, forward=(0.002, 0.0004, 0.002)))


def test_trace_letter_n_closed_loop(fake, tmp_path: Path):
    result = run("trace", "letter", "N", "--size", "0.2")
    assert result.exit_code == 0, result.output
    assert "cross-track error: RMS" in result.stdout
    assert "corrective gaits:" in result.stdout
    rows = read_log_csv(tmp_path / "logs" / "trace-N.csv")
    assert {r["event"] for r in rows} >= {"start", "primary", "correction"}
    assert (tmp_path / "logs" / "trace-N.png").read_bytes().startswith(PNG)
    assert fake[0].robot.applied[-1] == NEUTRAL
    assert fake[0].robot.closed


def test_trace_open_loop_and_options(fake, tmp_path: Path):
    result = run(
        "trace",
        "letter",
        "n",
        "--open-loop",
        "--size",
        "0.2",
        "--log",
        "out.csv",
        "--plot",
        "out.png",
    )
    assert result.exit_code == 0, result.output
    assert "mode: open loop" in result.stdout
    assert "corrective gaits: 0" in result.stdout
    assert (tmp_path / "out.csv").is_file() and (tmp_path / "out.png").is_file()


def test_trace_path_with_tolerance(fake, tmp_path: Path):
    (tmp_path / "line.csv").write_text("x,y\n0,0\n0.15,0\n", encoding="utf-8")
    result = run(
        "trace", "path", "line.csv", "--place", "robot", "--tolerance", "0.01", "0.01", "0.02"
    )
    assert result.exit_code == 0, result.output
    rows = read_log_csv(tmp_path / "logs" / "trace-line.csv")
    assert max(float(r["cross_track"]) for r in rows if r["cross_track"]) <= 0.012
    assert "correction" in {r["event"] for r in rows}


def test_trace_stop_is_reported_with_the_log(fake, tmp_path: Path):
    # Placed at the robot (cage centre), a 0.2 m line; the forward gait veers left so hard
    # that, with a tolerance too loose to correct, the robot crosses the cage margin.
    fake.motions["forward"] = (0.002, 0.003, 0.0)
    (tmp_path / "long.csv").write_text("0,0\n0.2,0\n", encoding="utf-8")
    result = run("trace", "path", "long.csv", "--place", "robot", "--tolerance", "1", "1", "1")
    assert result.exit_code == 1
    assert "trace stopped:" in result.stderr and "cage wall" in result.stderr
    assert "pose log saved to logs/trace-long.csv" in result.stderr
    assert "Traceback" not in result.output
    assert (tmp_path / "logs" / "trace-long.csv").is_file() and (
        tmp_path / "logs" / "trace-long.png"
    ).is_file()
    assert fake[0].robot.applied[-1] == NEUTRAL


@pytest.mark.parametrize(
    ("args", "pattern"),
    [
        (["trace", "letter", "Q"], r"unknown letter 'Q'; known letters: 'C', .*'N'"),
        (
            ["trace", "letter", "N", "--size", "0.6"],
            r"--size: a letter N 0.6 m tall cannot be traced: .*use a height in \[0.050, 0.450\] m",
        ),
        (["trace", "letter", "N", "--place", "middle"], r"--place: unknown placement"),
        (["trace", "letter", "N", "--check-every", "0"], r"--check-every: value 0"),
        (["trace", "letter", "N", "--tolerance", "0", "0.05", "0.05"], r"--tolerance: x"),
        (["trace", "path", "empty.csv"], r"empty.csv: the path is empty"),
        (["trace", "path", "one.csv"], r"one.csv: the path has only 1 distinct point"),
        (["trace", "path", "bad.csv"], r"bad.csv: line 3: expected two numbers 'x,y'"),
        (["trace", "path", "none.csv"], r"none.csv: file not found"),
        (["trace", "path", "far.yaml"], r"point 2 .* from the cage wall"),
    ],
)
def test_bad_input_is_one_line(fake, tmp_path: Path, args: list[str], pattern: str):
    (tmp_path / "empty.csv").write_text("x,y\n", encoding="utf-8")
    (tmp_path / "one.csv").write_text("0.4,0\n", encoding="utf-8")
    (tmp_path / "bad.csv").write_text("x,y\n0.4,0\n0.5;0\n", encoding="utf-8")
    (tmp_path / "far.yaml").write_text("points: [[0.45, 0], [0.8, 0]]\n", encoding="utf-8")
    one_line_error(run(*args), pattern)
    assert fake == []  # refused before any rig was built


def test_age_is_for_the_simulator_only(fake, tmp_path: Path):
    result = run("trace", "letter", "N", "--age", "2")
    assert result.exit_code == 1
    assert "--age: only the simulated robot can be aged" in result.stderr
    assert fake[0].robot.closed


def test_missing_gait_names_the_command(fake, tmp_path: Path):
    """A folder named with --gaits is read as it is (only the gaits folder falls back to the
    shipped library)."""
    (tmp_path / "gaits").rename(tmp_path / "mine")
    (tmp_path / "mine" / "left.yaml").unlink()
    one_line_error(
        run("trace", "letter", "N", "--gaits", "mine"),
        r"gait 'left' is missing .*mine/left.yaml not found; make it with "
        r"`hsagait search --reward left`",
    )
    # The (primary-only) open loop does not need the shuffles; its model plan does.
    result = run("trace", "letter", "N", "--open-loop", "--size", "0.1", "--gaits", "mine")
    assert result.exit_code == 0, result.output
    one_line_error(
        run("trace", "letter", "N", "--open-loop", "--plan", "model", "--gaits", "mine"),
        r"gait 'left' is missing",
    )


def test_the_gaits_folder_takes_a_gait_it_lacks_from_the_shipped_library(
    fake, tmp_path: Path, config
):
    """Issue 33: a missing gait of the gaits folder (config files.gaits_dir) is the shipped
    one, said in one line; the shipped file is read, never written."""
    from hsagait.trace import load_library

    (tmp_path / "gaits" / "left.yaml").unlink()
    library = load_library(Path("gaits"), config)
    assert library.path("left") == SHIPPED / "left.yaml"
    assert library.path("right") == Path("gaits") / "right.yaml"
    assert library.notes(config).lines() == [
        f"gaits lacks left: using the shipped library's ({SHIPPED})"
    ]
    result = run("trace", "letter", "N", "--open-loop", "--plan", "model", "--size", "0.1")
    assert result.exit_code == 0, result.output
    assert f"gaits lacks left: using the shipped library's ({SHIPPED})" in result.stderr


def test_open_loop_needs_stored_velocities(fake, tmp_path: Path):
    write_library(tmp_path / "gaits", {"turn-right": None})
    one_line_error(
        run("trace", "letter", "N", "--open-loop"),
        r"gait 'turn-right' .* has no stored velocity; .*run `hsagait measure .*turn-right.yaml`",
    )


def test_measure_stores_velocity_and_plots(fake, tmp_path: Path):
    write_library(tmp_path / "gaits", {"forward": None, "left": None})
    result = run(
        "measure",
        "gaits/forward.yaml",
        "gaits/left.yaml",
        "--cycles",
        "4",
        "--repeats",
        "3",
        "--plot",
        "v.png",
    )
    assert result.exit_code == 0, result.output
    assert "forward" in result.stdout and "± " in result.stdout
    assert (tmp_path / "v.png").read_bytes().startswith(PNG)
    gait = load_gait(tmp_path / "gaits" / "left.yaml", load_config(search_cwd=False))
    assert gait.velocity is not None
    assert gait.velocity.mean[1] == pytest.approx(0.002)
    assert (gait.velocity.cycles, gait.velocity.repeats) == (4, 3)


def test_measure_bad_input(fake, tmp_path: Path):
    one_line_error(run("measure", "gaits/forward.yaml", "--repeats", "0"), r"--repeats: value 0")
    one_line_error(run("measure", "nope.yaml"), r"nope.yaml: file not found")


def test_trace_on_the_simulator(tmp_path: Path, monkeypatch):
    """A short closed-loop line on the simulated robot in a fresh folder (issue 33): the
    shipped library, said so; the gaits it played are copied to gaits/ for their online
    estimates, the shipped files left as they are."""
    monkeypatch.chdir(tmp_path)
    shipped = {p.name: p.read_bytes() for p in SHIPPED.glob("*.yaml")}
    (tmp_path / "short.csv").write_text("x,y\n0,0\n0.03,0\n", encoding="utf-8")
    result = run("trace", "path", "short.csv", "--place", "robot")
    assert result.exit_code == 0, result.output
    assert f"gaits lacks all: using the shipped library's ({SHIPPED})" in result.stderr
    rows = read_log_csv(tmp_path / "logs" / "trace-short.csv")
    assert len(rows) >= 3
    assert "final position error" in result.stdout
    assert (tmp_path / "logs" / "trace-short.png").read_bytes().startswith(PNG)
    copies = sorted((tmp_path / "gaits").glob("*.yaml"))
    assert copies and "shipped gaits copied first: " in result.stderr
    for copy in copies:
        gait = load_gait(copy, load_config(search_cwd=False))
        assert gait.online is not None and copy.name in shipped
    assert {p.name: p.read_bytes() for p in SHIPPED.glob("*.yaml")} == shipped


def _interrupt_after(monkeypatch, plays: int) -> None:
    """Ctrl-C during the ``plays``-th gait played by the trace driver."""
    from hsagait.trace import session as driver

    calls = {"n": 0}
    real = driver.play_steps

    def play(*args, **kwargs):
        calls["n"] += 1
        if calls["n"] >= plays:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(driver, "play_steps", play)


def test_interrupted_trace_keeps_the_previous_log_and_plots_the_partial(
    fake, tmp_path: Path, monkeypatch
):
    assert run("trace", "letter", "N", "--size", "0.2").exit_code == 0
    old_csv = (tmp_path / "logs" / "trace-N.csv").read_bytes()
    old_png = (tmp_path / "logs" / "trace-N.png").read_bytes()
    _interrupt_after(monkeypatch, 3)
    result = run("trace", "letter", "N", "--size", "0.2")
    assert result.exit_code == 130, result.output
    assert "Traceback" not in result.output
    history = tmp_path / "logs" / ".history"
    kept_csv = sorted(history.glob("trace-N.*.csv"))
    kept_png = sorted(history.glob("trace-N.*.png"))
    assert len(kept_csv) == 1 and kept_csv[0].read_bytes() == old_csv
    assert len(kept_png) == 1 and kept_png[0].read_bytes() == old_png
    # One line says what was kept where, then the app's interrupt line.
    lines = [ln for ln in result.stderr.splitlines() if ln.startswith(("partial", "interrupted"))]
    assert lines[0] == (
        "partial pose log: logs/trace-N.csv "
        f"(previous kept as {kept_csv[0].relative_to(tmp_path)}), "
        f"plot logs/trace-N.png (previous kept as {kept_png[0].relative_to(tmp_path)})"
    )
    assert lines[1].startswith("interrupted")
    partial = read_log_csv(tmp_path / "logs" / "trace-N.csv")
    assert 1 <= len(partial) < len(read_log_csv(kept_csv[0]))
    new_png = (tmp_path / "logs" / "trace-N.png").read_bytes()
    assert new_png.startswith(PNG) and new_png != old_png  # no stale plot beside the log
    assert fake[-1].robot.applied[-1] == NEUTRAL


def test_interrupt_before_anything_logged_writes_nothing(fake, tmp_path: Path, monkeypatch):
    from hsagait.trace import session as driver

    def no_pose(self):
        raise KeyboardInterrupt

    monkeypatch.setattr(driver.TraceSession, "read_pose", no_pose)
    result = run("trace", "letter", "N", "--size", "0.2")
    assert result.exit_code == 130
    assert "nothing logged yet; no files written" in result.stderr
    assert (
        not (tmp_path / "logs" / "trace-N.csv").exists()
        and not (tmp_path / "logs" / "trace-N.png").exists()
    )


def test_written_files_get_the_usual_mode(fake, tmp_path: Path):
    old = os.umask(0o022)
    try:
        assert run("trace", "letter", "N", "--size", "0.2").exit_code == 0
        assert run("measure", "gaits/forward.yaml", "-n", "2", "-r", "2", "--plot", "v.png")
    finally:
        os.umask(old)
    for name in ("logs/trace-N.csv", "logs/trace-N.png", "v.png", "gaits/forward.yaml"):
        assert stat.S_IMODE((tmp_path / name).stat().st_mode) == 0o644, name


def test_plan_needs_open_loop(fake, tmp_path: Path):
    for plan in ("model", "primary"):
        one_line_error(
            run("trace", "letter", "N", "--plan", plan),
            rf"--plan {plan}: --plan applies to --open-loop only",
        )
    assert fake == []


@pytest.mark.parametrize("command", [["measure", "gaits/forward.yaml"], ["trace", "letter", "N"]])
def test_plot_must_be_png(fake, tmp_path: Path, command: list[str]):
    one_line_error(run(*command, "--plot", "v.txt"), r"--plot: v.txt must end in .png")
    assert not (tmp_path / "v.txt").exists()
    assert fake == []


@pytest.mark.parametrize("open_loop", [[], ["--open-loop"]])
def test_stop_reason_is_printed_once(fake, tmp_path: Path, open_loop: list[str]):
    fake.motions["forward"] = (0.002, 0.003, 0.0)
    (tmp_path / "long.csv").write_text("0,0\n0.2,0\n", encoding="utf-8")
    result = run(
        "trace", "path", "long.csv", "--place", "robot", "--tolerance", "1", "1", "1", *open_loop
    )
    assert result.exit_code == 1, result.output
    assert result.stdout.count("cage wall") == 0 and "stopped early" not in result.stdout
    assert result.stderr.count("cage wall") == 1
    assert "final position error" in result.stdout  # the figures of the partial run
    stem = "trace-long-open" if open_loop else "trace-long"
    assert f"pose log: logs/{stem}.csv" in result.stdout
    assert (tmp_path / "logs" / f"{stem}.png").read_bytes().startswith(PNG)


def test_measure_keeps_the_previous_gait_version(fake, tmp_path: Path):
    before = (tmp_path / "gaits" / "forward.yaml").read_bytes()
    result = run("measure", "gaits/forward.yaml", "-n", "2", "-r", "2")
    assert result.exit_code == 0, result.output
    kept = sorted((tmp_path / "gaits" / ".history").glob("forward.*.yaml"))
    assert len(kept) == 1 and kept[0].read_bytes() == before
    assert (
        f"stored in gaits/forward.yaml (previous version kept as {kept[0].relative_to(tmp_path)})"
        in (result.stdout.replace("\n", ""))
    )
    # --no-store writes nothing and keeps nothing.
    assert run("measure", "gaits/forward.yaml", "-n", "2", "-r", "2", "--no-store").exit_code == 0
    assert len(list((tmp_path / "gaits" / ".history").iterdir())) == 1


def test_measure_labels_by_file_stem(fake, tmp_path: Path, monkeypatch):
    monkeypatch.setattr(common.console, "width", 160)  # one table row per gait
    long = tmp_path / "long"
    long.mkdir()
    (long / "b.yaml").write_bytes((tmp_path / "gaits" / "backward.yaml").read_bytes())
    (long / "forward.yaml").write_bytes((tmp_path / "gaits" / "forward.yaml").read_bytes())
    result = run("measure", "long/b.yaml", "long/forward.yaml", "-n", "2", "-r", "2")
    assert result.exit_code == 0, result.output
    labels = [ln.split("│")[1].strip() for ln in result.stdout.splitlines() if ln.count("│") > 2]
    assert labels == ["b (backward)", "forward"]
    assert "measuring b (backward):" in result.stderr
