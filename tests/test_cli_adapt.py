"""Online velocities through the commands (docs/adaptation.md): play, measure, trace and goto
fold their runs into the gait files, `hsagait gaits` shows and marks them, a corrupt online
section is refused (and `--ignore-online` goes on without it), `hsagait maintain` re-learns
the gaits that drifted. On the fake rig of tests/trace/fakerig.py."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from hsagait.adapt import fold
from hsagait.config import RobotConfig
from hsagait.gait import Velocity, gait_from_pairs, load_gait, save_gait
from hsagait.search import publish as search_publish
from hsagait.search.run import MEASURED_NOW, Comparison
from tests.cli import one_line_error, run
from tests.test_adapt import FORWARD, sample
from tests.trace.fakerig import CLEAN, fake_command_rigs, write_library


@pytest.fixture
def fake(monkeypatch, tmp_path: Path):
    """Commands run in tmp_path on a fake rig at the cage centre whose forward gait moves
    30 % slower than the library's stored 2 mm per cycle (a worn leg)."""
    return fake_command_rigs(monkeypatch, tmp_path, dict(CLEAN, forward=(0.0014, 0.0, 0.0)))


def _online(path: Path, config: RobotConfig):  # type: ignore[no-untyped-def]
    return load_gait(path, config).online


def test_play_folds_its_run_into_the_gait_file(fake, tmp_path: Path, config: RobotConfig):
    gait = tmp_path / "gaits" / "forward.yaml"
    result = run("play", str(gait), "--cycles", "12")
    assert result.exit_code == 0, result.output
    assert "online velocities updated (steady/all cycles added): forward +11/12" in result.stderr
    online = _online(gait, config)
    assert online is not None and online.steady is not None and online.steady.cycles == 11
    assert online.steady.mean[0] == pytest.approx(0.0014)
    # 11 cycles is enough (adapt.min_cycles 10): the next play warns that it drifted (-30 %).
    again = run("play", str(gait), "--cycles", "1")
    warnings = [ln for ln in again.stderr.splitlines() if ln.startswith("warning: gait forward")]
    assert len(warnings) == 1 and "-30 %" in warnings[0], again.stderr


def test_ignore_online_neither_reads_nor_writes_it(fake, tmp_path: Path):
    gait = tmp_path / "gaits" / "forward.yaml"
    before = gait.read_bytes()
    result = run("play", str(gait), "--cycles", "3", "--ignore-online")
    assert result.exit_code == 0, result.output
    assert "online velocities" not in result.output and gait.read_bytes() == before
    measured = run("measure", str(gait), "-n", "2", "-r", "2", "--ignore-online")
    assert measured.exit_code == 0, measured.output
    assert "online:" not in gait.read_text()


def test_measure_folds_its_runs_in_when_it_stores_and_no_store_writes_nothing(
    fake, tmp_path: Path, config: RobotConfig
):
    gait = tmp_path / "gaits" / "left.yaml"
    before = gait.read_bytes()
    result = run("measure", str(gait), "-n", "3", "-r", "2", "--no-store")
    assert result.exit_code == 0, result.output
    # --no-store writes nothing, not even the online estimate (issue 33.3; it wrote that)
    assert gait.read_bytes() == before and "online" not in result.output
    assert not (tmp_path / "gaits" / ".history").exists()
    stored = run("measure", str(gait), "-n", "3", "-r", "2")
    assert stored.exit_code == 0, stored.output
    assert "online estimate now 5 steady cycles" in stored.stdout  # 2 x 3, the first fresh
    assert list((tmp_path / "gaits" / ".history").glob("left.*.yaml"))


def _drifted_library(folder: Path, config: RobotConfig) -> None:
    """The fake library plus a searched forward gait whose online estimate is 30 % slow."""
    write_library(folder)
    gait = gait_from_pairs(
        config,
        {leg: ("neutral", "neutral") for leg in config.legs},
        name="forward",
        step_delay=0.1,
        reward={"preset": "forward", "coefficients": FORWARD},
        velocity=Velocity((0.002, 0.0, 0.0), (0.0001, 0.0001, 0.001), 10, 5, 0.1),
        provenance={"robot": "sim", "evaluations": 196},
    )
    online = fold(None, [sample((0.0014, 0.0, 0.0), 30)], half_life=100)
    save_gait(gait.with_(online=online), folder / "forward.yaml")


def test_gaits_lists_the_velocity_in_use_and_marks_drift(
    tmp_path: Path, monkeypatch, config: RobotConfig
):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("COLUMNS", "160")
    _drifted_library(tmp_path / "gaits", config)
    result = run("gaits", "gaits")
    assert result.exit_code == 0, result.output
    row = next(ln for ln in result.stdout.splitlines() if ln.startswith("│ forward"))
    assert "online (30 cycles)" in row and "DRIFTED x -30 %" in row
    assert "+0.0093" in row  # 1.4 mm per cycle in body lengths: the online estimate in use
    assert "drifted from the measured velocity: forward (re-learn with `hsagait maintain" in (
        result.stdout
    )
    left = next(ln for ln in result.stdout.splitlines() if ln.startswith("│ left"))
    assert "measured" in left and "DRIFTED" not in left
    plain = run("gaits", "gaits", "--ignore-online")
    row = next(ln for ln in plain.stdout.splitlines() if ln.startswith("│ forward"))
    assert "+0.0133" in row and "DRIFTED" not in row  # the measured 2 mm per cycle


def test_gaits_in_a_narrow_terminal_splits_the_table_instead_of_hiding_the_drift(
    tmp_path: Path, monkeypatch, config: RobotConfig
):
    """In 80 columns the nine columns do not fit: Rich would squeeze the text ones to "…"
    (the drift verdict among them); the velocities and the status come as two tables."""
    from hsagait.cli import common

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(common.console, "width", 80)
    _drifted_library(tmp_path / "gaits", config)
    result = run("gaits", "gaits")
    assert result.exit_code == 0, result.output
    assert "…" not in result.stdout
    tables = [ln for ln in result.stdout.splitlines() if ln[:1] in "┏┃┡│└"]
    assert tables and all(len(line) <= 80 for line in tables)
    # (the shipped gaits the folder lacks are listed after its own: forward-robust, ...)
    rows = [ln for ln in result.stdout.splitlines() if ln.startswith("│ forward ")]
    assert len(rows) == 2 and "+0.0093" in rows[0]
    assert "online (30 cycles)" in rows[1] and "DRIFTED x -30 %" in rows[1]


def test_a_corrupt_online_section_is_refused_with_the_way_out(fake, tmp_path: Path):
    gait = tmp_path / "gaits" / "forward.yaml"
    assert run("play", str(gait), "--cycles", "4").exit_code == 0
    gait.write_text(gait.read_text().replace("weight: 3.0", "weight: lots"))
    corrupt = gait.read_text()
    line = one_line_error(
        run("play", str(gait), "--cycles", "1"),
        r"gaits/forward.yaml: field 'online.steady.weight': expected a number",
    )
    assert "delete the 'online' section" in line and "run with --ignore-online" in line
    one_line_error(run("trace", "letter", "N", "--size", "0.1"), r"online.steady.weight")
    listed = run("gaits", "gaits")
    assert listed.exit_code == 1 and "INVALID" in listed.stdout
    assert "online.steady.weight" in listed.stderr
    # The searched gait stays usable without it; the corrupt section is left for the user.
    ok = run("play", str(gait), "--cycles", "1", "--ignore-online")
    assert ok.exit_code == 0, ok.output
    assert gait.read_text() == corrupt


def test_trace_and_goto_fold_every_reading_in_and_then_use_the_estimates(
    fake, tmp_path: Path, config: RobotConfig
):
    first = run("trace", "letter", "N", "--size", "0.1")
    assert first.exit_code == 0, first.output
    assert "online velocities updated" in first.stderr
    online = _online(tmp_path / "gaits" / "forward.yaml", config)
    assert online is not None and online.interleaved is not None
    assert online.interleaved.mean[0] == pytest.approx(0.0014, rel=0.05)
    cx, cy = config.workspace.center
    goto = run("goto", f"{cx + 0.05:.3f}", f"{cy:.3f}")
    assert goto.exit_code == 0, goto.output
    using = [ln for ln in goto.stderr.splitlines() if ln.startswith("using online velocities")]
    assert len(using) == 1 and "forward (" in using[0]
    drifted = [ln for ln in goto.stderr.splitlines() if ln.startswith("warning: gait forward")]
    assert len(drifted) <= 2  # before (library notes) and after (the updated estimate)


def test_maintain_refines_and_remeasures_the_drifted_gaits(
    fake, tmp_path: Path, config: RobotConfig
):
    folder = tmp_path / "gaits"
    _drifted_library(folder, config)
    # The raw-steps turn gait drifted too (its stored turn rate is 0.05 rad per cycle).
    raw = load_gait(folder / "turn-left.yaml", config)
    slow = fold(None, [sample((0.0, 0.0, 0.02), 30)], half_life=100)
    save_gait(raw.with_(online=slow), folder / "turn-left.yaml")
    history = folder / ".history"
    kept = set(history.glob("*.yaml"))
    check = run("maintain", "gaits", "--check")
    assert check.exit_code == 0, check.output
    assert "2 drifted gait(s) in gaits:" in check.stdout
    assert "forward: refine (4 evaluations" not in check.stdout  # no budget given: a round
    assert set(history.glob("*.yaml")) == kept
    result = run(
        "maintain", "gaits", "--budget", "4", "--cycles", "1",
        "--measure-cycles", "2", "--measure-repeats", "2", "--logs-dir", "logs",
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    assert "forward: refine (4 evaluations, then 2 x 2 cycles measured)" in result.stdout
    assert "turn-left: re-measure (raw steps: nothing to refine)" in result.stdout
    # On the fake robot the old forward gait moves nothing now, as the refined one: measured
    # beside it, it is no better, so the refined gait replaces it (the old one to .history/).
    assert "forward: re-learned" in result.stdout
    new = sorted(p.name.split(".")[0] for p in set(history.glob("*.yaml")) - kept)
    assert new == ["forward", "turn-left"]  # the previous versions
    for name in ("forward", "turn-left"):
        gait = load_gait(folder / f"{name}.yaml", config)
        assert gait.velocity is not None and gait.velocity.repeats == 2
        assert gait.online is not None and gait.online.steady is not None
    assert load_gait(folder / "forward.yaml", config).provenance["command"] == "refine"
    turn = load_gait(folder / "turn-left.yaml", config).online
    assert turn is not None and turn.steady is not None and turn.steady.cycles == 3  # afresh
    assert list((tmp_path / "logs").glob("refine-forward-*.jsonl"))
    again = run("maintain", "gaits")
    assert again.exit_code == 0 and "no gait in gaits has drifted" in again.stdout


def test_maintain_keeps_an_old_gait_that_walks_better_than_its_refinement(
    fake, tmp_path: Path, config: RobotConfig, monkeypatch: pytest.MonkeyPatch
):
    folder = tmp_path / "gaits"
    _drifted_library(folder, config)
    old = load_gait(folder / "forward.yaml", config)
    measured = search_publish.compare_existing
    seen: list[Comparison] = []

    def old_walks_better(plan, gait, evaluator):  # type: ignore[no-untyped-def]
        # The real comparison (the old gait measured beside the refined one, here told apart
        # from it; both move nothing on the fake robot), the old one's reward made the better.
        real = measured(plan, gait.with_(legs={**gait.legs, "A": ("extend", "extend")}), evaluator)
        assert real is not None and real.basis == MEASURED_NOW and real.velocity is not None
        marked = dataclasses.replace(real.velocity, mean=(0.0009, 0.0, 0.0))  # told apart
        seen.append(
            dataclasses.replace(real, existing_reward=real.new_reward + 0.01, velocity=marked)
        )
        return seen[-1]

    monkeypatch.setattr(search_publish, "compare_existing", old_walks_better)
    result = run(
        "maintain", "gaits", "--budget", "4", "--cycles", "1",
        "--measure-cycles", "2", "--measure-repeats", "2", "--logs-dir", "logs",
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    assert (
        "forward: the refined gait scored worse than the old one (measured now, beside the new "
        "one; kept as" in result.stdout
    )
    history = sorted(p.name.split(".")[0] for p in (folder / ".history").glob("*.yaml"))
    assert history == ["forward", "forward"]  # the refined candidate, the previous version
    gait = load_gait(folder / "forward.yaml", config)
    assert gait.legs == old.legs and gait.provenance == {"robot": "sim", "evaluations": 196}
    # Stored as measured beside the refined gait (not measured a third time).
    assert gait.velocity == seen[0].velocity and gait.velocity.repeats == 2
    assert gait.online is not None and gait.online.steady is not None
    assert gait.online.steady.cycles == 3  # started afresh from that measurement's runs
