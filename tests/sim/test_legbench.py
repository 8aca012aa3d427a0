"""The leg bench (hsagait/sim/legbench.py, `hsagait sim legs`): the sweep table's reader and
its one-line errors, the angle -> state mapping and the table frame's signs on a few rows,
the fixture's load, the error summary, and the command's output and plot."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from hsagait.config import RobotConfig, ServoConfig
from hsagait.errors import ConfigError
from hsagait.sim.legbench import (
    LegBench,
    LegTableError,
    bench_table,
    compare,
    parse_table,
    read_table,
    shipped_table,
    table_states,
)
from tests.cli import one_line_error, run

GOOD = "90,90,90,90,0,0,0"
# (M, N) as the shipped sweep commands them: channels M, 180-M, N, 180-N.
NEUTRAL, FRONT, BACK, EXTEND, CONTRACT = range(5)
SMALL = [
    (90, 90, 90, 90),  # neutral
    (180, 0, 90, 90),  # the front pair (HSAs 0, 1) extended
    (90, 90, 180, 0),  # the back pair (HSAs 2, 3) extended
    (180, 0, 180, 0),  # both: the extend primitive
    (0, 180, 0, 180),  # the contract primitive
]


def small_table_text() -> str:
    return "\n".join(",".join(str(a) for a in row) + ",0,0,0" for row in SMALL) + "\n"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (f"{GOOD}\n90,90,90,90,0,0\n", "T.csv row 2: 6 values, expected 7 (4 servo angles"),
        (f"{GOOD}\n{GOOD},1\n", "T.csv row 2: 8 values, expected 7"),
        (f"{GOOD}\n90,90,abc,90,0,0,0\n", "T.csv row 2, column 3: 'abc' is not a number"),
        (f"{GOOD}\n90,90,90,90,0,,0\n", "T.csv row 2, column 6: empty, expected a number"),
        (
            f"# note\n\n{GOOD}\n90,90,90,90,nan,0,0\n",
            "T.csv row 4, column 5: 'nan' is not a finite",
        ),
        (f"{GOOD}\n90,190,90,90,0,0,0\n", "T.csv row 2, column 2: angle 190 is outside 0-180"),
        ("-5,90,90,90,0,0,0\n", "T.csv row 1, column 1: angle -5 is outside 0-180 degrees"),
        ("# only a comment\n\n", "T.csv: no rows (expected 7 comma-separated numbers a row"),
        ("", "T.csv: no rows"),
    ],
)
def test_a_bad_table_gets_one_line_naming_the_row(text: str, message: str) -> None:
    with pytest.raises(LegTableError) as caught:
        parse_table(text, "T.csv")
    assert str(caught.value).startswith(message), str(caught.value)
    assert "\n" not in str(caught.value)


def test_the_reader_skips_comments_and_names_rows_by_their_line(tmp_path: Path) -> None:
    path = tmp_path / "t.csv"
    path.write_text(f"# provenance\n{GOOD}\n\n180, 0, 40, 140, 0.01, -0.002, 0.003\n")
    table = read_table(path)
    assert table.rows == (2, 4) and len(table) == 2
    np.testing.assert_array_equal(table.angles[1], [180, 0, 40, 140])
    np.testing.assert_array_equal(table.displacement[1], [0.01, -0.002, 0.003])
    with pytest.raises(LegTableError, match=r"missing.csv: file not found$"):
        read_table(tmp_path / "missing.csv")


def test_the_shipped_table_is_the_measured_sweep() -> None:
    table = read_table(shipped_table())
    assert len(table) == 225
    m, n = table.angles[:, 0], table.angles[:, 2]
    np.testing.assert_array_equal(table.angles[:, 1], 180 - m)
    np.testing.assert_array_equal(table.angles[:, 3], 180 - n)
    assert len({(a, b) for a, b in zip(m, n, strict=True)}) == 225  # every pair once


def test_angles_map_to_states_so_the_extremes_are_the_primitives(config: RobotConfig) -> None:
    """a / 180: (180, 0, 180, 0) is `extend`, (0, 180, 0, 180) `contract`, 90 neutral."""
    states = table_states(np.array(SMALL, dtype=float))
    np.testing.assert_array_equal(states[NEUTRAL], config.primitive("A", "neutral"))
    np.testing.assert_array_equal(states[EXTEND], config.primitive("A", "extend"))
    np.testing.assert_array_equal(states[CONTRACT], config.primitive("A", "contract"))


@pytest.fixture(scope="module")
def small_bench(config: RobotConfig) -> tuple[LegBench, np.ndarray]:
    bench = LegBench(config)
    return bench, bench.measure(np.array(SMALL, dtype=float))


def test_the_bench_loads_each_foot_with_a_quarter_of_the_weight(small_bench) -> None:
    bench, _ = small_bench
    m = bench.world.model
    weight = m.body_subtreemass[m.body("body").id] * 9.81
    legs = [m.body(f"leg_{leg}").id for leg in "ABCD"]
    np.testing.assert_allclose(
        bench.world.data.xfrc_applied[legs], [[0, 0, weight / 4, 0, 0, 0]] * 4
    )
    assert not np.any(bench.world.data.xfrc_applied[m.body("body").id])


def test_the_benched_leg_moves_as_the_mapping_says(small_bench) -> None:
    """Table frame: the front pair extended bends the foot to +x (back in the body), the back
    pair to -x; both extended lengthen the leg (-z) and bend it little; contracting does not
    lengthen it."""
    _, sim = small_bench
    mm = sim * 1000.0
    assert np.all(np.isfinite(mm))
    np.testing.assert_allclose(mm[NEUTRAL], 0.0, atol=0.05)
    assert mm[FRONT, 0] > 0.5 and mm[BACK, 0] < -0.5
    assert mm[FRONT, 0] == pytest.approx(-mm[BACK, 0], rel=0.25)  # about as far both ways
    assert mm[EXTEND, 2] < -3.0 and abs(mm[EXTEND, 0]) < abs(mm[FRONT, 0]) / 3
    assert mm[CONTRACT, 2] > 0.0
    assert np.all(np.abs(mm[:, 1]) < 0.2)  # a symmetric leg moves in the swept plane


def test_the_summary_is_the_rms_and_max_per_component(small_bench) -> None:
    table = parse_table(small_table_text(), "t.csv")
    off = table.displacement + np.array([0.003, 0.0, -0.004])
    off[0] = table.displacement[0] + [0.0, 0.012, 0.0]
    report = compare(off, table)
    assert report.points == 5
    assert report.all.max == pytest.approx(0.012) and report.all.rms == pytest.approx(
        np.sqrt((4 * 0.005**2 + 0.012**2) / 5)
    )
    assert report.bend.max == pytest.approx(0.003) and report.axial.max == pytest.approx(0.004)
    assert report.out_of_plane.rms == pytest.approx(0.012 / np.sqrt(5))
    labels = [e.label for e in report.extremes]
    assert labels == ["full extension (180, 180) z"] and len(report.missing) == 3


def test_a_varied_leg_differs_from_the_nominal_one(config: RobotConfig, small_bench) -> None:
    _, nominal = small_bench
    table = parse_table(small_table_text(), "t.csv")
    varied, _ = bench_table(config.with_sim(seed=4), table, varied=True)
    assert np.all(np.isfinite(varied))
    assert np.max(np.abs(varied - nominal)) > 1e-5
    assert np.sign(varied[FRONT, 0]) == np.sign(nominal[FRONT, 0])


def test_the_lag_model_has_no_legs_to_bench(config: RobotConfig) -> None:
    with pytest.raises(ConfigError, match=r"^sim.servo.model: the lag model has no HSA legs"):
        LegBench(config.with_sim(servo=ServoConfig(model="lag")))


def test_sim_legs_prints_the_all_line_first_and_writes_the_plot(tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "small.csv").write_text(small_table_text())
    result = run("sim", "legs", "small.csv", "--plot", "out/legs.png")
    assert result.exit_code == 0, result.output
    lines = result.stdout.splitlines()
    assert re.fullmatch(r"all: RMS \d+\.\d\d mm, max \d+\.\d\d mm", lines[0]), lines[0]
    assert lines[1].startswith("bend (x): RMS ") and lines[2].startswith("axial (z): RMS ")
    assert lines[3].startswith("out of plane (y): RMS ")
    assert "5 points of small.csv, the nominal leg" in result.stdout
    assert (tmp_path / "out" / "legs.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "plot: out/legs.png" in result.stdout


def test_sim_legs_defaults_to_the_shipped_table(tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    result = run("sim", "legs")
    assert result.exit_code == 0, result.output
    assert result.stdout.startswith("all: RMS ")
    assert "225 points of hsa-leg-sweep.csv" in result.stdout
    assert "full bend (40, 180) x" in result.stdout


@pytest.mark.parametrize(
    ("args", "pattern"),
    [
        (("sim", "legs", "bad.csv"), r"bad.csv row 2: 3 values, expected 7"),
        (("sim", "legs", "nope.csv"), r"nope.csv: file not found"),
        (("sim", "legs", "bad.csv", "--plot", "p.pdf"), r"--plot: p.pdf must end in .png"),
    ],
)
def test_sim_legs_bad_input_gets_one_line(tmp_path, monkeypatch, args, pattern) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "bad.csv").write_text(f"{GOOD}\n1,2,3\n")
    one_line_error(run(*args), pattern)


def test_a_turned_leg_benches_as_the_swept_leg(config: RobotConfig) -> None:
    """The bench commands a turned leg's HSAs in the swept order and turns its foot back, so
    an asymmetric leg benches the same on every leg, turned or not."""
    import dataclasses

    leg = dataclasses.replace(config.sim.leg, strength=(0.7, 0.8, 1.0, 1.2))
    rows = np.array(SMALL[1:5], dtype=float)  # four rows: one on each leg
    plain = LegBench(config.with_sim(leg=leg)).measure(rows)
    turned = LegBench(config.with_sim(leg=dataclasses.replace(leg, turned=("C", "D"))))
    assert np.allclose(turned.measure(rows), plain, atol=2e-5)
    # The order matters: the same rows with the HSAs taken turned bench otherwise.
    assert (
        np.max(np.abs(LegBench(config.with_sim(leg=leg)).measure(rows[:, [2, 3, 0, 1]]) - plain))
        > 1e-3
    )
