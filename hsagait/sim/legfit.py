"""Fit the simulated leg (``sim.leg``) to a measured sweep table.

The fit adjusts some of ``sim.leg``'s parameters so that the leg bench
(:mod:`hsagait.sim.legbench`) reproduces the table: ``scipy.optimize.least_squares`` (trust
region, bounds from the config's own ranges) on the bench's residuals, the simulated minus the
measured displacement of every row, x, y and z, in mm. It starts from the config's leg. The
bench is deterministic (noise, variation and wear off), so a two-point Jacobian is exact
enough. Lengths are fitted in mm, so each parameter's finite-difference step is a sensible
size. The table's two swept pairs, the front HSAs 0, 1 and the back HSAs 2, 3, each get one
contraction limit, and the front pair a strength relative to the back pair's: the table cannot
tell the two HSAs of a pair apart.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from hsagait.config import (
    LegConfig,
    RobotConfig,
    config_section,
    read_config_file,
    write_config_file,
)
from hsagait.config.sim import (
    LEG_BENDING_STIFFNESS_RANGE,
    LEG_CONTRACTION_RANGE,
    LEG_HSA_STIFFNESS_RANGE,
    LEG_LEVER_RANGE,
    LEG_STRENGTH_RANGE,
    LEG_STROKE_RANGE,
)
from hsagait.errors import ConfigError
from hsagait.sim.legbench import BenchReport, LegBench, LegTable, LegTableError, compare

MM = 1000.0
# A freed contraction limit starts here when the config has no stops (a stop the leg never
# reaches has no gradient); a pair whose limit is not fitted then keeps the farthest one.
START_CONTRACTION = 0.001  # m
NO_STOP = LEG_CONTRACTION_RANGE[1]  # m: a stop at the range's end, never reached
DIFF_STEP = 1e-3  # relative finite-difference step (of a fit unit where the value is < 1)
TOLERANCE = 1e-6  # least_squares' ftol and xtol
SIGNIFICANT = 5  # digits the fitted values are written with
AT_BOUND = 1e-6  # of a parameter's range: a fitted value this close to a bound is the bound
# A residual the simulation could not give (a leg that blew up): a large finite error (mm).
BLOWN_UP = 1e3


@dataclass(frozen=True)
class Parameter:
    """One fitted parameter: the ``key`` of ``sim.leg`` it sets (the HSAs ``hsas`` of a
    four-value key), shown in ``unit`` (``scale`` fit units per SI unit), within ``bounds``."""

    name: str
    key: str
    unit: str
    scale: float
    bounds: tuple[float, float]
    hsas: tuple[int, ...] = ()

    def get(self, leg: LegConfig) -> float:
        """The parameter's value (SI) in ``leg``."""
        value = getattr(leg, self.key)
        if not self.hsas:
            return float(value)
        if value is None:  # no contraction stops yet
            return START_CONTRACTION
        return float(value[self.hsas[0]])

    def set(self, leg: LegConfig, value: float) -> LegConfig:
        """``leg`` with this parameter at ``value`` (SI)."""
        changes: dict[str, Any]
        if not self.hsas:
            changes = {self.key: value}
        else:
            current = getattr(leg, self.key)
            values = list(current) if current is not None else [NO_STOP] * 4
            for i in self.hsas:
                values[i] = value
            changes = {self.key: tuple(values)}
        return dataclasses.replace(leg, **changes)


PARAMETERS = (
    Parameter("stroke", "stroke", "mm", MM, LEG_STROKE_RANGE),
    Parameter("lever", "lever", "mm", MM, LEG_LEVER_RANGE),
    Parameter(
        "bending_stiffness", "bending_stiffness", "N·m/rad", 1.0, LEG_BENDING_STIFFNESS_RANGE
    ),
    Parameter("contraction_front", "contraction", "mm", MM, LEG_CONTRACTION_RANGE, (0, 1)),
    Parameter("contraction_back", "contraction", "mm", MM, LEG_CONTRACTION_RANGE, (2, 3)),
    Parameter("strength_front", "strength", "", 1.0, LEG_STRENGTH_RANGE, (0, 1)),
    Parameter("strength_back", "strength", "", 1.0, LEG_STRENGTH_RANGE, (2, 3)),
    Parameter("hsa_stiffness", "hsa_stiffness", "N/m", 1.0, LEG_HSA_STIFFNESS_RANGE),
)
BY_NAME = {p.name: p for p in PARAMETERS}
# Fitted unless asked otherwise: the HSA stiffness is identified only weakly by a loaded
# quasi-static table (docs/simulator.md, *Fitting the leg*), and the back pair's strength is
# the reference the front pair's is relative to.
DEFAULT_FREE = (
    "stroke",
    "lever",
    "bending_stiffness",
    "contraction_front",
    "contraction_back",
    "strength_front",
)


class LegFitError(LegTableError):
    """The fit cannot run on this table or with these parameters."""


@dataclass(frozen=True)
class Fitted:
    """One parameter after the fit: its start and fitted value and 1-sigma (SI), and whether it
    ended at a bound (``'lower'``/``'upper'``, or ``''``)."""

    parameter: Parameter
    start: float
    value: float
    sigma: float
    at_bound: str


@dataclass(frozen=True)
class FitResult:
    """The fitted leg, its parameters, and the bench's errors before and after."""

    leg: LegConfig
    parameters: tuple[Fitted, ...]
    before: BenchReport
    after: BenchReport
    simulated: np.ndarray  # (n, 3) m: the fitted leg's displacements, table frame
    evaluations: int
    cpu_seconds: float

    def leg_section(self) -> dict[str, object]:
        """The fitted leg as a config's ``sim.leg`` mapping (every key)."""
        data = dataclasses.asdict(self.leg)
        return {k: list(v) if isinstance(v, tuple) else v for k, v in data.items()}


def parameters(names: Sequence[str]) -> tuple[Parameter, ...]:
    """The parameters called ``names``; a :class:`LegFitError` for an unknown or repeated one."""
    chosen: list[Parameter] = []
    for name in names:
        if name not in BY_NAME:
            raise LegFitError(
                f"{{free}}: unknown parameter {name!r} (choose from {', '.join(BY_NAME)})",
                fields=("free",),
            )
        if BY_NAME[name] in chosen:
            raise LegFitError(f"{{free}}: {name} is given twice", fields=("free",))
        chosen.append(BY_NAME[name])
    if not chosen:
        raise LegFitError("{free}: no parameters to fit", fields=("free",))
    return tuple(chosen)


def check_points(table: LegTable, free: Sequence[Parameter]) -> None:
    """Refuse a table with fewer points than the fit has parameters."""
    if len(table) < len(free):
        raise LegFitError(
            f"{table.name}: {len(table)} point{'s' if len(table) != 1 else ''}, fewer than the "
            f"{len(free)} parameters the fit adjusts ({', '.join(p.name for p in free)})"
        )


def simulate(config: RobotConfig, leg: LegConfig, table: LegTable) -> np.ndarray:
    """The bench's displacements (n, 3, m) of ``leg`` on ``config``'s robot at ``table``'s rows."""
    return LegBench(config.with_sim(leg=leg)).measure(table.angles)


def fit_leg(
    config: RobotConfig,
    table: LegTable,
    free: Sequence[str] = DEFAULT_FREE,
    *,
    bench: Callable[[RobotConfig, LegConfig, LegTable], np.ndarray] = simulate,
) -> FitResult:
    """Fit the ``free`` parameters of ``config.sim.leg`` to ``table``."""
    chosen = parameters(free)
    check_points(table, chosen)
    cpu0 = time.process_time()
    start_leg = config.sim.leg
    before = compare(bench(config, start_leg, table), table)
    start = np.array([p.get(start_leg) for p in chosen])
    low = np.array([p.bounds[0] for p in chosen])
    high = np.array([p.bounds[1] for p in chosen])
    scale = np.array([p.scale for p in chosen])
    evaluations = 0

    def leg_at(values: np.ndarray) -> LegConfig:
        leg = start_leg
        for p, v in zip(chosen, values, strict=True):
            leg = p.set(leg, float(v))
        return leg

    def residuals(q: np.ndarray) -> np.ndarray:
        nonlocal evaluations
        evaluations += 1
        try:
            error = (bench(config, leg_at(q / scale), table) - table.displacement) * MM
        except ConfigError:  # a leg too stiff to simulate (servo.check_leg)
            return np.full(table.displacement.size, BLOWN_UP)
        return np.where(np.isfinite(error), error, BLOWN_UP).ravel()

    result = least_squares(
        residuals,
        np.clip(start, low, high) * scale,
        bounds=(low * scale, high * scale),
        x_scale="jac",
        diff_step=DIFF_STEP,
        ftol=TOLERANCE,
        xtol=TOLERANCE,
    )
    values = np.array([_snap(v, p.bounds) for v, p in zip(result.x / scale, chosen, strict=True)])
    sigma = _sigma(result.jac, result.fun, len(chosen)) / scale
    leg = leg_at(values)
    simulated = bench(config, leg, table)
    fitted = tuple(
        Fitted(p, float(s), float(v), float(e), _bound(v, p.bounds))
        for p, s, v, e in zip(chosen, start, values, sigma, strict=True)
    )
    return FitResult(
        leg=leg,
        parameters=fitted,
        before=before,
        after=compare(simulated, table),
        simulated=simulated,
        evaluations=evaluations + 2,
        cpu_seconds=time.process_time() - cpu0,
    )


def read_out_file(path: Path) -> dict[str, Any]:
    """The user config already at ``path`` ({} if none), read before the fit so a file the fit
    could not update is refused first."""
    data = read_config_file(path, missing_ok=True)
    config_section(path, data, "sim")
    return data


def save_fit(path: Path, existing: dict[str, Any], result: FitResult) -> Path | None:
    """Write the fitted leg as ``sim.leg`` into the user config ``existing`` at ``path``
    (atomically, its other settings kept); return where its previous version was kept."""
    sim = config_section(path, existing, "sim")
    sim["leg"] = result.leg_section()
    return write_config_file(path, {**existing, "sim": sim})


def _round(value: float) -> float:
    return float(f"{value:.{SIGNIFICANT}g}")


def _snap(value: float, bounds: tuple[float, float]) -> float:
    """``value`` rounded to SIGNIFICANT digits, or the bound it is within AT_BOUND of."""
    span = bounds[1] - bounds[0]
    for bound in bounds:
        if abs(value - bound) <= AT_BOUND * span:
            return bound
    return min(max(_round(value), bounds[0]), bounds[1])


def _bound(value: float, bounds: tuple[float, float]) -> str:
    return "lower" if value == bounds[0] else "upper" if value == bounds[1] else ""


def _sigma(jac: np.ndarray, fun: np.ndarray, n: int) -> np.ndarray:
    """1-sigma of each parameter (fit units) from the Jacobian: sqrt(diag(inv(JᵀJ)) s²)."""
    dof = len(fun) - n
    if dof <= 0:
        return np.full(n, math.nan)
    s2 = float(fun @ fun) / dof
    cov = np.linalg.pinv(jac.T @ jac) * s2
    return np.sqrt(np.maximum(np.diag(cov), 0.0))
