"""Fitting the simulated leg to a sweep table: a table the simulator made with known parameters
is fitted back to them; too few points, unknown parameters and bad tables get one line; the
command writes a config that loads and benches as the fit says."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from hsagait.config import ConfigError, LegConfig, RobotConfig, load_config
from hsagait.sim.legbench import LegTable, compare, read_table
from hsagait.sim.legfit import DEFAULT_FREE, LegFitError, fit_leg, parameters, simulate
from tests.cli import one_line_error, run

# A 4 x 4 grid of the sweep's pattern (M, 180 - M, N, 180 - N): 16 rows, both pairs extended,
# neutral and contracted, as the shipped table has them.
GRID = (40.0, 90.0, 140.0, 180.0)
# The leg the synthetic table is made with: every fitted parameter moved from the default,
# none at a bound (a value at a bound would only show the bound).
TRUE = {
    "stroke": 0.0075,
    "lever": 0.014,
    "bending_stiffness": 0.05,
    "contraction_front": 0.0003,
    "contraction_back": 0.0012,
    "strength_front": 0.95,
}
TOLERANCE = 0.01  # relative, on every fitted parameter


def grid_angles() -> np.ndarray:
    return np.array([[m, 180.0 - m, n, 180.0 - n] for m in GRID for n in GRID])


def true_leg(config: RobotConfig) -> LegConfig:
    leg = config.sim.leg
    for p in parameters(list(TRUE)):
        leg = p.set(leg, TRUE[p.name])
    return leg


def synthetic_table(config: RobotConfig, leg: LegConfig) -> LegTable:
    angles = grid_angles()
    blank = LegTable("synthetic.csv", angles, np.zeros((len(angles), 3)), tuple(range(len(angles))))
    return dataclasses.replace(blank, displacement=simulate(config, leg, blank))


def table_text(table: LegTable) -> str:
    rows = ["# made by the simulator (tests/sim/test_legfit.py)"]
    for a, d in zip(table.angles, table.displacement, strict=True):
        rows.append(",".join(f"{v:g}" for v in a) + "," + ",".join(repr(float(v)) for v in d))
    return "\n".join(rows) + "\n"


def test_a_table_the_simulator_made_is_fitted_back_to_its_parameters(config) -> None:
    """From today's leg (lever 30 mm, bending stiffness 7.9, no contraction stops), all six
    default parameters come back within 1 %, and the residual vanishes."""
    table = synthetic_table(config, true_leg(config))
    result = fit_leg(config, table, DEFAULT_FREE)
    found = {f.parameter.name: f.value for f in result.parameters}
    for name, value in TRUE.items():
        assert found[name] == pytest.approx(value, rel=TOLERANCE), name
    assert result.after.all.rms < 1e-5  # m: 10 µm, against 1.5 mm before
    assert result.before.all.rms > 1e-3
    assert not any(f.at_bound for f in result.parameters)


def test_a_parameter_that_ends_at_its_bound_is_reported_so(config) -> None:
    """A leg with no bending stiffness of its own fits it at the range's bound, 0, and says so;
    the other parameter is found as it was."""
    leg = dataclasses.replace(config.sim.leg, bending_stiffness=0.0)
    table = synthetic_table(config, leg)
    result = fit_leg(config, table, ("bending_stiffness", "lever"))
    bend, lever = result.parameters
    assert bend.value == 0.0 and bend.at_bound == "lower"
    assert lever.value == pytest.approx(config.sim.leg.lever, rel=TOLERANCE)
    assert lever.at_bound == ""


def test_fewer_points_than_parameters_is_one_line(config) -> None:
    table = synthetic_table(config, config.sim.leg)
    few = LegTable("few.csv", table.angles[:5], table.displacement[:5], table.rows[:5])
    with pytest.raises(LegFitError, match=r"^few.csv: 5 points, fewer than the 6 parameters "):
        fit_leg(config, few)


def test_unknown_or_repeated_parameters_are_refused() -> None:
    with pytest.raises(LegFitError, match=r"unknown parameter 'stiffness' \(choose from stroke"):
        parameters(["stroke", "stiffness"])
    with pytest.raises(LegFitError, match=r"lever is given twice"):
        parameters(["lever", "lever"])


def test_sim_fit_writes_a_config_that_loads_and_benches_as_the_fit_says(
    config, tmp_path: Path, monkeypatch
) -> None:
    monkeypatch.chdir(tmp_path)
    leg = dataclasses.replace(config.sim.leg, stroke=0.0065, lever=0.02)
    (tmp_path / "leg.csv").write_text(table_text(synthetic_table(config, leg)))
    (tmp_path / "fitted").mkdir()
    (tmp_path / "fitted" / "leg.yaml").write_text("sim:\n  noise: 0.5  # mine\n")
    result = run("sim", "fit", "leg.csv", "--free", "stroke,lever", "--out", "fitted/leg.yaml")
    assert result.exit_code == 0, result.output
    out = result.stdout.splitlines()
    assert out[0].startswith("fitted 2 parameters of sim.leg to 16 points of leg.csv")
    assert out[1] == "before (the config's leg):" and out[2].startswith("  all: RMS ")
    assert out[-1].startswith("wrote the fitted sim.leg to fitted/leg.yaml (use it with --config ")
    assert "(previous version kept as " in out[-1]
    assert len(list((tmp_path / "fitted" / ".history").iterdir())) == 1
    loaded = load_config(tmp_path / "fitted" / "leg.yaml")
    assert loaded.sim.noise == 0.5  # the file is updated in place, its own settings kept
    assert loaded.sim.leg.stroke == pytest.approx(0.0065, rel=TOLERANCE)
    assert loaded.sim.leg.lever == pytest.approx(0.02, rel=TOLERANCE)
    table = read_table(tmp_path / "leg.csv")
    report = compare(simulate(loaded, loaded.sim.leg, table), table)
    after = out[out.index("after (the fitted leg):") + 1]
    assert after == f"  all: RMS {report.all.rms * 1e3:.2f} mm, max {report.all.max * 1e3:.2f} mm"


@pytest.mark.parametrize(
    ("args", "pattern"),
    [
        (("sim", "fit", "few.csv"), r"few.csv: 3 points, fewer than the 6 parameters"),
        (
            ("sim", "fit", "few.csv", "--free", "contraction_front,nope"),
            r"--free: unknown parameter 'nope'",
        ),
        (("sim", "fit", "bad.csv"), r"bad.csv row 1, column 5: 'x' is not a number"),
        (("sim", "fit", "few.csv", "--free", "lever", "--out", "few.csv/x.yaml"), r"--out "),
    ],
)
def test_sim_fit_bad_input_gets_one_line(tmp_path, monkeypatch, args, pattern) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "few.csv").write_text(
        "90,90,90,90,0,0,0\n180,0,180,0,0,0,-0.007\n40,140,40,140,0,0,0\n"
    )
    (tmp_path / "bad.csv").write_text("90,90,90,90,x,0,0\n")
    one_line_error(run(*args), pattern)


def test_the_default_config_reads_sim_leg_as_the_earlier_constants() -> None:
    leg = load_config(search_cwd=False).sim.leg
    assert leg == LegConfig()
    assert leg.contraction is None and leg.strength == (1.0, 1.0, 1.0, 1.0)
    full = 0.007 / (0.4 * math.pi) * 0.4 * math.pi  # the earlier leg_lever(), exactly
    assert leg.lever == 0.05 * 10.0 / (4 * 600.0 * full)
    assert leg.bending_stiffness == 10.0 - 4 * 600.0 * leg.lever**2


def test_contraction_stops_turn_with_the_mount_and_sit_below_the_rest_length(config) -> None:
    """A stop has its HSA's lever terms (turned by the leg's mount error, as the HSA is) and
    holds the HSA's length on the leg at least ``contraction`` below its rest length."""
    from hsagait.sim import servo
    from hsagait.sim.world import SimWorld

    leg = dataclasses.replace(config.sim.leg, contraction=(0.001, 0.002, 0.003, 0.004))
    world = SimWorld(config.with_sim(leg=leg, seed=3))  # variation on: mount yaw, rest length
    drive, m = world.drive, world.model
    assert isinstance(drive, servo.DatasheetDrive) and drive.stop is not None
    hsa_terms = m.wrap_prm[drive.wrap[:, :3]]
    assert np.array_equal(m.wrap_prm[drive.stop_wrap], hsa_terms)
    assert np.ptp(hsa_terms[:, 1] / leg.lever) > 0.01  # the mounts differ: the test can fail
    rest = np.repeat(world.params.rest_length, 4)
    assert np.allclose(m.tendon_range[drive.stop, 0], rest - np.tile(leg.contraction, 4))
    plain = SimWorld(config.with_sim(seed=3))
    names = [plain.model.tendon(i).name for i in range(plain.model.ntendon)]
    assert plain.model.ntendon == 16 and not any(n.startswith("A_c") for n in names)


@pytest.mark.parametrize(
    ("leg", "message"),
    [
        ("{lever: 0.5}", r"field 'sim.leg.lever'.*0.5"),
        ("{contraction: [0.001, 0.001, 0.001]}", r"field 'sim.leg.contraction'.*expected 4"),
        ("{strength: [1, 1, 1, 9]}", r"field 'sim.leg.strength\[3\]'"),
        ("{stiffness: 200}", r"sim.leg.stiffness"),
    ],
)
def test_a_bad_sim_leg_gets_one_line_naming_the_field(tmp_path: Path, leg, message) -> None:
    path = tmp_path / "robot.yaml"
    path.write_text(f"sim:\n  leg: {leg}\n")
    with pytest.raises(ConfigError, match=message) as caught:
        load_config(path)
    assert "\n" not in str(caught.value)


def test_a_leg_too_stiff_for_the_timestep_gets_one_line(tmp_path: Path, monkeypatch) -> None:
    """k 2000 N/m blows the bench up at a 10 ms step (k 1800 still holds): refused, in one line,
    by `sim legs` as by every simulated world; today's leg is well inside."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "stiff.yaml").write_text("sim:\n  leg: {hsa_stiffness: 2000.0}\n")
    one_line_error(
        run("--config", "stiff.yaml", "sim", "legs"),
        r"sim.leg: the leg's extension mode \(hsa_stiffness 2000 N/m\) rings at 40 Hz, faster "
        r"than the 10 ms step holds \(at most 32 Hz\)",
    )
    (tmp_path / "bendy.yaml").write_text("sim:\n  leg: {bending_stiffness: 99.0}\n")
    one_line_error(run("--config", "bendy.yaml", "sim", "legs"), r"the leg's tilt mode")


def test_a_turned_leg_carries_the_swept_hsas_half_a_turn_round(config) -> None:
    """``sim.leg.turned``: on a turned leg the HSA at position p is the swept leg's HSA
    ``[2, 3, 0, 1][p]`` (its strength and contraction stop), the other legs keep the order."""
    from hsagait.sim import servo
    from hsagait.sim.world import SimWorld

    leg = dataclasses.replace(
        config.sim.leg, strength=(0.8, 0.9, 1.0, 1.1), contraction=(0.001, 0.002, 0.003, 0.004)
    )
    nominal = config.with_sim(variation=0.0)
    plain = SimWorld(nominal.with_sim(leg=leg))
    turned = SimWorld(nominal.with_sim(leg=dataclasses.replace(leg, turned=("C", "D"))))
    for world in (plain, turned):
        assert isinstance(world.drive, servo.DatasheetDrive) and world.drive.stop is not None
    stroke = [w.model.wrap_prm[w.drive.wrap[:, 3]].reshape(4, 4) for w in (plain, turned)]
    stop = [w.model.tendon_range[w.drive.stop, 0].reshape(4, 4) for w in (plain, turned)]
    for a, b in (stroke, stop):
        assert np.array_equal(b[:2], a[:2])  # A and B as swept
        assert np.array_equal(b[2:], a[2:][:, [2, 3, 0, 1]])  # C and D turned
        assert not np.array_equal(b[2:], a[2:])  # (the arrays differ: the test can fail)
