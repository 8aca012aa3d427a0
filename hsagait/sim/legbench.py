"""The leg bench: the simulated HSA leg against a measured quasi-static sweep table.

A table (docs/simulator.md, *The leg bench*) has 7 numbers a row: four servo angles in degrees
(channels 0-3 of one leg, i.e. actuators 0-3 of a leg here) and the foot's displacement x, y,
z in metres in the table's frame (x the bend, y out of plane, z along the leg, negative =
longer). The bench welds the simulated body in the air with contacts off and gravity on,
pushes each foot up by a quarter of the robot's weight (the fixture's load), commands each
row's angles as states ``angle / 180``, settles, and reads the foot's displacement from its
neutral position in the body frame, turned into the table's frame (a half turn about the leg:
x and y change sign). The table is quasi-static, so the bench leaves out the legs' viscous lag
(``sim.leg.time_constant``): damping changes how fast a leg settles, not where.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import mujoco
import numpy as np

from hsagait.config import RobotConfig
from hsagait.errors import ConfigError, HsagaitError
from hsagait.sim.params import N_LEGS
from hsagait.sim.servo import TURNED
from hsagait.sim.world import LEG_BODIES, SimWorld

COLUMNS = 7  # a0..a3 (degrees), x, y, z (metres)
ANGLE_MAX = 180.0  # degrees: angle / ANGLE_MAX is the servo state
SETTLE = 1.5  # s of simulated time at each table point (the sweep's own settling time)
NEUTRAL = 0.5  # the state of a leg that is not benched
BENCH_LEG = 0  # leg A: the leg benched alone when the legs differ (``varied``)
# Body frame -> table frame: a half turn about the leg's axis (x and y change sign); a leg
# mounted turned (``sim.leg.turned``) is already turned so, and its HSAs are commanded in the
# swept leg's order.
TABLE_FRAME = np.array([-1.0, -1.0, 1.0])
HALF_TURN = np.array([-1.0, -1.0, 1.0])
WELD_SOLREF = (0.005, 1.0)
# The table's extremes (channel angles) and the component each is judged by (None: |d|).
EXTREMES: tuple[tuple[str, tuple[float, float, float, float], int | None], ...] = (
    ("full bend (40, 180) x", (40.0, 140.0, 180.0, 0.0), 0),
    ("full bend (180, 40) x", (180.0, 0.0, 40.0, 140.0), 0),
    ("full extension (180, 180) z", (180.0, 0.0, 180.0, 0.0), 2),
    ("contraction (40, 40) |d|", (40.0, 140.0, 40.0, 140.0), None),
)


class LegBenchError(HsagaitError):
    """The leg bench cannot run: its table or its plot path is at fault."""


class LegTableError(LegBenchError):
    """A leg sweep table is missing, unreadable or malformed."""


@dataclass(frozen=True)
class LegTable:
    """A sweep: ``angles`` (n, 4) in degrees, ``displacement`` (n, 3) in metres, and the file
    line of each row (``rows``, for messages)."""

    name: str
    angles: np.ndarray
    displacement: np.ndarray
    rows: tuple[int, ...]

    def __len__(self) -> int:
        return len(self.rows)


def shipped_table() -> Path:
    """The packaged measured table (hsagait/data/hsa-leg-sweep.csv)."""
    return Path(str(resources.files("hsagait") / "data" / "hsa-leg-sweep.csv"))


def read_table(path: Path) -> LegTable:
    """The table in ``path``; a :class:`LegTableError` naming the row and the problem."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise LegTableError(f"{path}: file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else exc
        raise LegTableError(f"{path}: cannot read the table ({reason})") from None
    return parse_table(text, str(path))


def parse_table(text: str, name: str) -> LegTable:
    """Parse a table's text: comma-separated rows of 7 numbers; blank lines and lines
    starting with ``#`` are skipped. A row is named by its line in the file."""
    values: list[list[float]] = []
    rows: list[int] = []
    for line_no, cells in _data_lines(text):
        where = f"{name} row {line_no}"
        if len(cells) != COLUMNS:
            raise LegTableError(
                f"{where}: {len(cells)} values, expected {COLUMNS} "
                "(4 servo angles in degrees, then x, y, z in metres)"
            )
        row = [_number(cell, f"{where}, column {k}") for k, cell in enumerate(cells, 1)]
        for k, angle in enumerate(row[:4], 1):
            if not 0.0 <= angle <= ANGLE_MAX:
                raise LegTableError(
                    f"{where}, column {k}: angle {angle:g} is outside 0-{ANGLE_MAX:g} degrees"
                )
        values.append(row)
        rows.append(line_no)
    if not values:
        raise LegTableError(
            f"{name}: no rows (expected {COLUMNS} comma-separated numbers a row: "
            "4 servo angles in degrees, then x, y, z in metres)"
        )
    data = np.array(values)
    return LegTable(name, data[:, :4], data[:, 4:], tuple(rows))


def _data_lines(text: str) -> Iterator[tuple[int, list[str]]]:
    for line_no, line in enumerate(text.splitlines(), 1):
        stripped = line.strip()
        if stripped and not stripped.startswith("#"):
            yield line_no, [cell.strip() for cell in stripped.split(",")]


def _number(cell: str, where: str) -> float:
    if not cell:
        raise LegTableError(f"{where}: empty, expected a number")
    try:
        value = float(cell)
    except ValueError:
        raise LegTableError(f"{where}: {cell!r} is not a number") from None
    if not math.isfinite(value):
        raise LegTableError(f"{where}: {cell!r} is not a finite number")
    return value


def table_states(angles: np.ndarray) -> np.ndarray:
    """Servo states of table angles: ``angle / 180`` (0 deg = state 0, 90 = neutral 0.5,
    180 = state 1), each angle commanded to its own actuator."""
    return np.asarray(angles, dtype=float) / ANGLE_MAX


class LegBench:
    """The simulated legs of ``config`` on the bench.

    By default the nominal leg (no robot-to-robot variation): all four legs are the same, so
    four table points are benched at once, one a leg. ``varied`` keeps ``sim.variation`` (the
    robot of ``sim.seed``) and benches its leg A alone. Noise and wear are always off.
    """

    def __init__(
        self, config: RobotConfig, *, varied: bool = False, settle: float = SETTLE
    ) -> None:
        if config.sim.servo.model != "datasheet":
            raise ConfigError(
                f"sim.servo.model: the {config.sim.servo.model} model has no HSA legs to "
                "bench; the leg bench needs the datasheet model"
            )
        changes: dict[str, object] = {
            "noise": 0.0,
            "wear_rate": 0.0,
            "tether": False,
            "leg": dataclasses.replace(config.sim.leg, time_constant=0.0),  # (quasi-static)
        }
        if not varied:
            changes["variation"] = 0.0
        self.varied = varied
        self.settle = settle
        self.world = SimWorld(config.with_sim(**changes), customize=_bench_fixture)
        m = self.world.model
        self._body = m.body("body").id
        self._feet = np.array([m.geom(f"foot_{leg}").id for leg in "ABCD"])
        legs = [m.body(name).id for name in LEG_BODIES]
        weight = float(m.body_subtreemass[self._body]) * -float(m.opt.gravity[2])
        self.world.data.xfrc_applied[legs, 2] = weight / N_LEGS
        turned = np.array([name in config.sim.leg.turned for name in "ABCD"])
        self._turned = turned
        self._frame = np.where(turned[:, None], TABLE_FRAME * HALF_TURN, TABLE_FRAME)
        self._neutral = self._settled(np.full((N_LEGS, 4), NEUTRAL))

    def measure(self, angles: np.ndarray) -> np.ndarray:
        """Foot displacement (n, 3) in metres, in the table's frame, at each row's angles."""
        states = table_states(np.asarray(angles, dtype=float).reshape(-1, 4))
        legs = [BENCH_LEG] if self.varied else list(range(N_LEGS))
        out = np.zeros((len(states), 3))
        for start in range(0, len(states), len(legs)):
            chunk = states[start : start + len(legs)]
            used = legs[: len(chunk)]
            grid = np.full((N_LEGS, 4), NEUTRAL)
            for leg, row in zip(used, chunk, strict=True):
                grid[leg] = row[TURNED] if self._turned[leg] else row
            feet = (self._settled(grid) - self._neutral)[used]
            out[start : start + len(chunk)] = feet * self._frame[used]
        return out

    def _settled(self, grid: np.ndarray) -> np.ndarray:
        """Command ``grid`` (4 legs x 4 states), settle, and return the feet (4, 3) in the
        body frame."""
        world = self.world
        world.set_states(grid.ravel())
        world.advance_to(world.time + self.settle, pace=False)
        data = world.data
        rotation = data.xmat[self._body].reshape(3, 3)
        return (data.geom_xpos[self._feet] - data.xpos[self._body]) @ rotation


def _bench_fixture(spec: mujoco.MjSpec) -> None:
    """The bench's edits to the robot: no contacts, the body welded to the world."""
    spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    weld = spec.add_equality()
    weld.type = mujoco.mjtEq.mjEQ_WELD
    weld.objtype = mujoco.mjtObj.mjOBJ_BODY
    weld.name1 = "body"
    weld.solref = list(WELD_SOLREF)


@dataclass(frozen=True)
class ErrorStats:
    """RMS and largest absolute error (m) of one component, or of the 3-D distance."""

    rms: float
    max: float

    @classmethod
    def of(cls, errors: np.ndarray) -> ErrorStats:
        e = np.abs(np.asarray(errors, dtype=float))
        return cls(float(np.sqrt(np.mean(e**2))), float(np.max(e)))


@dataclass(frozen=True)
class Extreme:
    """One of the table's extreme points: measured and simulated value (m) of its component."""

    label: str
    measured: float
    simulated: float

    @property
    def relative_error(self) -> float:
        """|simulated - measured| / |measured| (inf if the measurement is 0)."""
        if self.measured == 0.0:
            return math.inf
        return abs(self.simulated - self.measured) / abs(self.measured)


@dataclass(frozen=True)
class BenchReport:
    """How far the simulated displacements are from the table's, over all (3-D distance) and
    per component: bend x, axial z, out of plane y; with the measured span of x and z."""

    points: int
    all: ErrorStats
    bend: ErrorStats
    axial: ErrorStats
    out_of_plane: ErrorStats
    bend_span: float
    axial_span: float
    extremes: tuple[Extreme, ...]
    missing: tuple[str, ...]  # the extremes the table has no row for


def compare(simulated: np.ndarray, table: LegTable) -> BenchReport:
    """The errors of ``simulated`` (n, 3) in metres against ``table``."""
    sim = np.asarray(simulated, dtype=float)
    meas = table.displacement
    error = sim - meas
    extremes: list[Extreme] = []
    missing: list[str] = []
    for label, angles, component in EXTREMES:
        hits = np.flatnonzero(np.all(table.angles == np.array(angles), axis=1))
        if not len(hits):
            missing.append(label)
            continue
        i = int(hits[0])
        if component is None:
            extremes.append(
                Extreme(label, float(np.linalg.norm(meas[i])), float(np.linalg.norm(sim[i])))
            )
        else:
            extremes.append(Extreme(label, float(meas[i, component]), float(sim[i, component])))
    return BenchReport(
        points=len(table),
        all=ErrorStats.of(np.linalg.norm(error, axis=1)),
        bend=ErrorStats.of(error[:, 0]),
        axial=ErrorStats.of(error[:, 2]),
        out_of_plane=ErrorStats.of(error[:, 1]),
        bend_span=float(np.ptp(meas[:, 0])),
        axial_span=float(np.ptp(meas[:, 2])),
        extremes=tuple(extremes),
        missing=tuple(missing),
    )


def bench_table(
    config: RobotConfig, table: LegTable, *, varied: bool = False
) -> tuple[np.ndarray, BenchReport]:
    """Bench ``config``'s simulated leg at every row of ``table``: the simulated displacements
    (n, 3) in metres, table frame, and their errors against the table."""
    simulated = LegBench(config, varied=varied).measure(table.angles)
    return simulated, compare(simulated, table)
