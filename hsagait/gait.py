"""Gaits: primitive pairs per leg (plus the neutral third step) or raw 16-state steps.

File format (YAML, ``format: 1``; see docs/file-formats.md)::

    format: 1
    name: forward
    legs: {A: [extend, tilt_front], B: [...], C: [...], D: [...]}   # searched form
    steps: [[16 states], [16 states], [16 states]]                 # always written
    step_delay: 0.1
    reward: {preset: forward, coefficients: {a: 1, ..., f: -0.1}}
    velocity: {mean: [x, y, theta], std: [...], cycles: 15, repeats: 5, step_delay: 0.1}
    online: {steady: {mean: [...], std: [...], cycles: 143, weight: 98.2},      # hsagait/adapt.py
             interleaved: {...}, covers: {first: ..., last: ...}, updated: ...}
    provenance: {robot: sim, seed: 0, date: ..., evaluations: 196, rounds: 1, log: ...}

Velocities are per gait cycle: metres (x, y, body frame) and radians (theta); a written file
says so in a comment (:data:`VELOCITY_UNITS`).
When both ``legs`` and ``steps`` are given they must agree.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, TypedDict, cast

from hsagait.config import N_SERVOS, STEP_DELAY_RANGE, RobotConfig
from hsagait.errors import ConfigError, GaitError, choices, did_you_mean
from hsagait.fileio import (
    HISTORY_VERSIONS,
    atomic_write_text,
    check_folder,
    dump_yaml,
    keep_previous,
    read_yaml,
)
from hsagait.interfaces import check_states

GAIT_FORMAT = 1
NEUTRAL_NAME = "neutral"
_FIELDS = (
    "format",
    "name",
    "legs",
    "steps",
    "step_delay",
    "reward",
    "velocity",
    "online",
    "provenance",
)
_ONLINE_FIELDS = ("steady", "interleaved", "covers", "updated")
_ESTIMATE_FIELDS = ("mean", "std", "cycles", "weight")

Pair = tuple[str, str]
Step = tuple[float, ...]


@dataclass(frozen=True)
class Velocity:
    """Measured velocity per gait cycle: mean and spread of (x m, y m, theta rad).

    ``std`` is the sample standard deviation over the repeats; None when it is unknown (one
    run has no spread)."""

    mean: tuple[float, float, float]
    std: tuple[float, float, float] | None
    cycles: int
    repeats: int = 1
    step_delay: float | None = None

    def __post_init__(self) -> None:
        if self.repeats < 2:  # one run has no spread, whatever was given (old files: zeros)
            object.__setattr__(self, "std", None)

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"mean": [float(v) for v in self.mean]}
        if self.std is not None:
            out["std"] = [float(v) for v in self.std]
        out["cycles"] = self.cycles
        out["repeats"] = self.repeats
        if self.step_delay is not None:
            out["step_delay"] = self.step_delay
        return out


@dataclass(frozen=True)
class Estimate:
    """One running velocity estimate per cycle (body frame): ``std`` is the per-cycle spread
    (None until two samples), ``cycles`` the cycles folded in so far, ``weight`` what they
    weigh now after forgetting (effective cycles)."""

    mean: tuple[float, float, float]
    std: tuple[float, float, float] | None
    cycles: int
    weight: float

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"mean": [float(v) for v in self.mean]}
        if self.std is not None:
            out["std"] = [float(v) for v in self.std]
        out["cycles"] = self.cycles
        out["weight"] = round(float(self.weight), 3)
        return out


@dataclass(frozen=True)
class OnlineVelocity:
    """The running estimates of a gait's velocity from every run of it (hsagait/adapt.py
    folds samples in; docs/adaptation.md): ``steady`` over the cycles that continue a run of
    the gait (what ``hsagait measure`` measures), ``interleaved`` over every cycle, the first
    after another gait included (what the predictive tracer sees); ``first`` and ``last`` the
    times of the first and the latest sample, ``updated`` when it was last written (UTC)."""

    steady: Estimate | None
    interleaved: Estimate | None
    first: datetime
    last: datetime
    updated: datetime

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        if self.steady is not None:
            out["steady"] = self.steady.to_dict()
        if self.interleaved is not None:
            out["interleaved"] = self.interleaved.to_dict()
        out["covers"] = {"first": iso_time(self.first), "last": iso_time(self.last)}
        out["updated"] = iso_time(self.updated)
        return out


def iso_time(when: datetime) -> str:
    """A time as the gait file writes it: ISO 8601, UTC, to the second."""
    return when.astimezone(timezone.utc).isoformat(timespec="seconds")


class GaitReward(TypedDict, total=False):
    """A searched gait's ``reward:``, as the search wrote it (hsagait.reward's
    ``Reward.to_dict``; ``reward_from_dict`` reads it back into a Reward). A plain mapping,
    because the gait sits beside the reward module, not above it (pyproject.toml's layers)."""

    preset: str
    coefficients: dict[str, float]


@dataclass(frozen=True)
class Gait:
    """A gait: its steps (always resolved) and, for searched gaits, the primitive pair per leg.

    ``online`` is the running velocity estimate (the file's ``online:`` section); a gait
    loaded with ``online=False`` keeps that section unread in ``ignored_online`` so that
    writing the gait back leaves it as it was."""

    name: str
    steps: tuple[Step, ...]
    legs: Mapping[str, Pair] | None = None
    step_delay: float | None = None
    reward: GaitReward | None = None
    velocity: Velocity | None = None
    provenance: Mapping[str, Any] = field(default_factory=dict)
    online: OnlineVelocity | None = None
    ignored_online: Any = field(default=None, compare=False)

    def same_motion(self, other: Gait) -> bool:
        """True when both play the same steps (the searched fields may differ in provenance)."""
        return self.steps == other.steps and self.legs == other.legs

    @property
    def searched(self) -> bool:
        """True for the primitive-pair form (the form search and refine work on)."""
        return self.legs is not None

    def with_(self, **changes: Any) -> Gait:
        return replace(self, **changes)


def check_step_delay(value: float, where: str = "{step_delay}") -> float:
    """A step delay in seconds, finite and within STEP_DELAY_RANGE; else a one-line GaitError
    (``where`` names it: the ``step_delay`` setting, or a file's field)."""
    low, high = STEP_DELAY_RANGE
    fields = ("step_delay",)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise GaitError(f"{where}: expected seconds per step, got {value!r}", fields=fields)
    if not low <= value <= high:  # also refuses nan and inf
        raise GaitError(
            f"{where}: value {value:g} s is outside [{low:g}, {high:g}] s per step", fields=fields
        )
    return float(value)


def steps_from_pairs(config: RobotConfig, pairs: Mapping[str, Pair]) -> tuple[Step, ...]:
    """Two primitive steps from the per-leg pairs, then the all-neutral step."""
    first = [0.5] * N_SERVOS
    second = [0.5] * N_SERVOS
    for leg in config.legs:
        a, b = pairs[leg]
        for slot, servo in enumerate(config.leg_servos(leg)):
            first[servo] = config.primitive(leg, a)[slot]
            second[servo] = config.primitive(leg, b)[slot]
    return (tuple(first), tuple(second), (0.5,) * N_SERVOS)


def gait_from_pairs(
    config: RobotConfig, pairs: Mapping[str, Pair], name: str = "gait", **extra: Any
) -> Gait:
    """A searched gait from a primitive pair per leg."""
    ordered = {leg: (str(pairs[leg][0]), str(pairs[leg][1])) for leg in config.legs}
    return Gait(name=name, steps=steps_from_pairs(config, ordered), legs=ordered, **extra)


def neutral_pairs(config: RobotConfig) -> dict[str, Pair]:
    """Every leg at (neutral, neutral): the search's start gait."""
    return {leg: (NEUTRAL_NAME, NEUTRAL_NAME) for leg in config.legs}


def _fail(source: str, where: str, message: str) -> GaitError:
    return GaitError(f"{source}: field '{where}': {message}")


def _number(source: str, where: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or math.isnan(value):
        raise _fail(source, where, f"expected a number, got {value!r}")
    return float(value)


def _triple(source: str, where: str, value: Any) -> tuple[float, float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise _fail(source, where, f"expected [x, y, theta], got {value!r}")
    a, b, c = (_number(source, f"{where}[{i}]", v) for i, v in enumerate(value))
    return (a, b, c)


def parse_steps(source: str, raw: Any, where: str = "steps") -> tuple[Step, ...]:
    """Validate raw steps: a non-empty list of 16-state rows, states in [0, 1]
    (:func:`~hsagait.interfaces.check_states` checks each row, as it checks a robot command)."""
    if not isinstance(raw, list) or not raw:
        raise _fail(source, where, f"expected a non-empty list of {N_SERVOS}-state rows")
    steps = []
    for k, row in enumerate(raw):
        if not isinstance(row, list):
            raise _fail(source, f"{where}[{k}]", f"expected {N_SERVOS} servo states, got {row!r}")

        def fault(servo: int | None, problem: str, row_at: str = f"{where}[{k}]") -> GaitError:
            return _fail(source, row_at if servo is None else f"{row_at}[{servo}]", problem)

        steps.append(tuple(check_states(row, fault)))
    return tuple(steps)


ONLINE_HINT = (
    "the online velocity estimate is corrupt: delete the 'online' section (the searched gait "
    "is unchanged) or run with {ignore_online}"
)


def _online_fail(source: str, where: str, message: str) -> GaitError:
    return GaitError(
        f"{source}: field '{where}': {message}; {ONLINE_HINT}", fields=("ignore_online",)
    )


def _time(source: str, where: str, value: Any) -> datetime:
    if isinstance(value, datetime):
        when = value
    elif isinstance(value, str):
        try:
            when = datetime.fromisoformat(value)
        except ValueError:
            raise _online_fail(source, where, f"expected an ISO 8601 time, got {value!r}") from None
    else:
        raise _online_fail(source, where, f"expected an ISO 8601 time, got {value!r}")
    return when if when.tzinfo is not None else when.replace(tzinfo=timezone.utc)


def _estimate(source: str, where: str, raw: Any) -> Estimate:
    if not isinstance(raw, dict):
        raise _online_fail(
            source, where, f"expected a mapping {{mean, std, cycles, weight}}, got {raw!r}"
        )
    for key in raw:
        if key not in _ESTIMATE_FIELDS:
            raise _online_fail(
                source,
                f"{where}.{key}",
                f"unknown field{did_you_mean(str(key), _ESTIMATE_FIELDS)}; "
                f"allowed: {', '.join(_ESTIMATE_FIELDS)}",
            )
    for key in ("mean", "cycles", "weight"):
        if key not in raw:
            raise _online_fail(source, f"{where}.{key}", "missing")

    def triple(field: str, value: Any, low: float | None = None) -> tuple[float, float, float]:
        if not isinstance(value, (list, tuple)) or len(value) != 3:
            raise _online_fail(source, field, f"expected [x, y, theta], got {value!r}")
        out = []
        for i, v in enumerate(value):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise _online_fail(source, f"{field}[{i}]", f"expected a number, got {v!r}")
            if low is not None and v < low:
                raise _online_fail(source, f"{field}[{i}]", f"value {v:g} must be >= {low:g}")
            out.append(float(v))
        return (out[0], out[1], out[2])

    cycles = raw["cycles"]
    if isinstance(cycles, bool) or not isinstance(cycles, int) or cycles < 1:
        raise _online_fail(
            source, f"{where}.cycles", f"expected a whole number >= 1, got {cycles!r}"
        )
    weight = raw["weight"]
    if (
        isinstance(weight, bool)
        or not isinstance(weight, (int, float))
        or not 0 < weight <= cycles + 1e-6
    ):
        raise _online_fail(
            source,
            f"{where}.weight",
            f"expected a number in (0, cycles = {cycles}], got {weight!r}",
        )
    std = None if raw.get("std") is None else triple(f"{where}.std", raw["std"], low=0.0)
    return Estimate(triple(f"{where}.mean", raw["mean"]), std, cycles, float(weight))


def parse_online(source: str, raw: Any) -> OnlineVelocity:
    """Validate a gait file's ``online:`` section; every error names the field and says how to
    go on without it."""
    if not isinstance(raw, dict):
        raise _online_fail(source, "online", f"expected a mapping, got {raw!r}")
    for key in raw:
        if key not in _ONLINE_FIELDS:
            raise _online_fail(
                source,
                f"online.{key}",
                f"unknown field{did_you_mean(str(key), _ONLINE_FIELDS)}; "
                f"allowed: {', '.join(_ONLINE_FIELDS)}",
            )
    for key in ("covers", "updated"):
        if key not in raw:
            raise _online_fail(source, f"online.{key}", "missing")
    if raw.get("steady") is None and raw.get("interleaved") is None:
        raise _online_fail(source, "online", "has neither 'steady' nor 'interleaved'")
    covers = raw["covers"]
    if not isinstance(covers, dict) or set(covers) != {"first", "last"}:
        raise _online_fail(
            source, "online.covers", f"expected {{first: TIME, last: TIME}}, got {covers!r}"
        )
    first = _time(source, "online.covers.first", covers["first"])
    last = _time(source, "online.covers.last", covers["last"])
    if last < first:
        raise _online_fail(source, "online.covers", "'last' is before 'first'")
    return OnlineVelocity(
        steady=None
        if raw.get("steady") is None
        else _estimate(source, "online.steady", raw["steady"]),
        interleaved=None
        if raw.get("interleaved") is None
        else _estimate(source, "online.interleaved", raw["interleaved"]),
        first=first,
        last=last,
        updated=_time(source, "online.updated", raw["updated"]),
    )


def parse_gait(data: Any, config: RobotConfig, source: str, *, online: bool = True) -> Gait:
    """Validate gait data (as loaded from YAML) against the robot config.

    With ``online=False`` the ``online:`` section is neither read nor checked (a corrupt one
    cannot stop the gait from being used); it is kept in ``Gait.ignored_online``."""
    fields = _gait_fields(data, source)
    name = fields.get("name", Path(source).stem)
    if not isinstance(name, str) or not name:
        raise _fail(source, "name", f"expected text, got {name!r}")
    legs = None if fields.get("legs") is None else _legs(source, fields["legs"], config)
    steps = _steps(source, fields.get("steps"), legs, config)
    step_delay = None
    if fields.get("step_delay") is not None:
        step_delay = check_step_delay(
            _number(source, "step_delay", fields["step_delay"]), f"{source}: field 'step_delay'"
        )
    reward = None if fields.get("reward") is None else _reward(source, fields["reward"])
    velocity = None if fields.get("velocity") is None else _velocity(source, fields["velocity"])
    provenance = fields.get("provenance") or {}
    if not isinstance(provenance, dict):
        raise _fail(source, "provenance", "expected a mapping")
    raw_online = fields.get("online")
    return Gait(
        name=name,
        steps=steps,
        legs=legs,
        step_delay=step_delay,
        reward=reward,
        velocity=velocity,
        provenance=provenance,
        online=parse_online(source, raw_online) if online and raw_online is not None else None,
        ignored_online=None if online else raw_online,
    )


def _gait_fields(data: Any, source: str) -> dict[str, Any]:
    """The file's fields: a mapping of known fields, of the format this hsagait reads."""
    if data is None:
        raise GaitError(f"{source}: the file is empty; a gait needs 'format', 'legs' or 'steps'")
    if not isinstance(data, dict):
        raise GaitError(f"{source}: expected a mapping of gait fields, got {type(data).__name__}")
    for key in data:
        if key not in _FIELDS:
            raise _fail(
                source,
                str(key),
                f"unknown field{did_you_mean(str(key), _FIELDS)}; allowed: {', '.join(_FIELDS)}",
            )
    if "format" not in data:
        raise _fail(
            source,
            "format",
            f"missing; a gait file starts with 'format: {GAIT_FORMAT}' (the version this "
            "hsagait reads)",
        )
    fmt = data.get("format")
    if fmt != GAIT_FORMAT:
        raise _fail(
            source, "format", f"version {fmt!r} is not supported; this hsagait reads {GAIT_FORMAT}"
        )
    return data


def _legs(source: str, raw: Any, config: RobotConfig) -> dict[str, Pair]:
    """The ``legs:`` section: a primitive pair of the config for each of its legs."""
    if not isinstance(raw, dict):
        raise _fail(source, "legs", "expected a mapping leg -> [primitive, primitive]")
    for leg in raw:
        if leg not in config.legs:
            raise _fail(
                source,
                f"legs.{leg}",
                f"unknown leg{did_you_mean(str(leg), config.legs)}; "
                f"legs are {choices(config.legs)}",
            )
    missing = [leg for leg in config.legs if leg not in raw]
    if missing:
        raise _fail(
            source,
            "legs",
            f"missing leg(s) {', '.join(missing)}; a searched gait names all {len(config.legs)}",
        )
    legs = {}
    for leg in config.legs:
        pair = raw[leg]
        if not isinstance(pair, list) or len(pair) != 2:
            raise _fail(source, f"legs.{leg}", f"expected two primitive names, got {pair!r}")
        for k, prim in enumerate(pair):
            try:
                config.primitive(leg, str(prim))
            except ConfigError as exc:
                raise _fail(source, f"legs.{leg}[{k}]", str(exc)) from None
        legs[leg] = (str(pair[0]), str(pair[1]))
    return legs


def _steps(
    source: str, raw: Any, legs: Mapping[str, Pair] | None, config: RobotConfig
) -> tuple[Step, ...]:
    """The steps: the file's ``steps:`` (which must agree with its legs), else the legs'."""
    if raw is None:
        if legs is None:
            raise GaitError(
                f"{source}: a gait needs 'legs' (primitive pairs) or 'steps' (raw rows)"
            )
        return steps_from_pairs(config, legs)
    steps = parse_steps(source, raw)
    if legs is not None:
        expected = steps_from_pairs(config, legs)
        if steps != expected:
            diff = next(
                (k, i)
                for k in range(max(len(steps), len(expected)))
                for i in range(N_SERVOS)
                if k >= len(steps) or k >= len(expected) or steps[k][i] != expected[k][i]
            )
            raise _fail(
                source,
                "steps",
                f"disagrees with 'legs' (first at step {diff[0]}, servo {diff[1]}); "
                "remove one of the two forms or make them match",
            )
    return steps


def _reward(source: str, raw: Any) -> GaitReward:
    """The ``reward:`` section of a searched gait, as the search wrote it."""
    if not isinstance(raw, dict):
        raise _fail(source, "reward", "expected a mapping {preset, coefficients}")
    preset = raw.get("preset")
    if preset is not None and not isinstance(preset, str):
        raise _fail(source, "reward.preset", f"expected text, got {preset!r}")
    coefficients = raw.get("coefficients")
    if coefficients is not None:
        if not isinstance(coefficients, dict):
            raise _fail(
                source, "reward.coefficients", f"expected a mapping a..f, got {coefficients!r}"
            )
        for key, value in coefficients.items():
            _number(source, f"reward.coefficients.{key}", value)
    return cast(GaitReward, raw)  # its two known keys are checked above


def _velocity(source: str, raw: Any) -> Velocity:
    """The ``velocity:`` section: the measured mean (and spread) per cycle."""
    if not isinstance(raw, dict) or "mean" not in raw:
        raise _fail(source, "velocity", "expected a mapping with 'mean' [x, y, theta] per cycle")
    cycles = raw.get("cycles", 1)
    repeats = raw.get("repeats", 1)
    for key, value in (("cycles", cycles), ("repeats", repeats)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise _fail(source, f"velocity.{key}", f"expected a whole number >= 1, got {value!r}")
    delay = raw.get("step_delay")
    return Velocity(
        mean=_triple(source, "velocity.mean", raw["mean"]),
        std=None if raw.get("std") is None else _triple(source, "velocity.std", raw["std"]),
        cycles=cycles,
        repeats=repeats,
        step_delay=None if delay is None else _number(source, "velocity.step_delay", delay),
    )


def load_gait(path: Path, config: RobotConfig, *, online: bool = True) -> Gait:
    """Load and validate a gait file (``online=False``: leave its online section unread)."""
    return parse_gait(read_yaml(Path(path), GaitError), config, str(path), online=online)


def gait_to_dict(gait: Gait) -> dict[str, Any]:
    """Plain data for YAML; the inverse of :func:`parse_gait`."""
    out: dict[str, Any] = {"format": GAIT_FORMAT, "name": gait.name}
    if gait.legs is not None:
        out["legs"] = {leg: list(pair) for leg, pair in gait.legs.items()}
    out["steps"] = [[float(s) for s in step] for step in gait.steps]
    if gait.step_delay is not None:
        out["step_delay"] = gait.step_delay
    if gait.reward is not None:
        out["reward"] = dict(gait.reward)
    if gait.velocity is not None:
        out["velocity"] = gait.velocity.to_dict()
    if gait.online is not None:
        out["online"] = gait.online.to_dict()
    elif gait.ignored_online is not None:
        out["online"] = gait.ignored_online
    if gait.provenance:
        out["provenance"] = dict(gait.provenance)
    return out


# Written above a gait file's velocity (else its online section): the units of their numbers,
# where a person reading the file looks (docs/file-formats.md).
VELOCITY_UNITS = (
    "# velocity (and the online estimates): per gait cycle, in the body frame at its start;\n"
    "# each triple (mean, spread) is [x m (forward), y m (left), theta rad (counter-clockwise)]\n"
)


def gait_text(gait: Gait) -> str:
    """A gait file's text: :func:`gait_to_dict` as YAML, with :data:`VELOCITY_UNITS` above
    the velocity (or online) section when it has one."""
    text = dump_yaml(gait_to_dict(gait))
    for key in ("velocity", "online"):
        at = text.find(f"\n{key}:")
        if at >= 0:
            return text[: at + 1] + VELOCITY_UNITS + text[at + 1 :]
    return text


def save_gait(gait: Gait, path: Path) -> None:
    """Write a gait file atomically (:func:`gait_text`)."""
    path = Path(path)
    check_folder(path, str(path), GaitError)
    try:
        atomic_write_text(path, gait_text(gait))
    except OSError as exc:
        raise GaitError(f"{path}: cannot write ({exc.strerror or exc})") from None


def save_with_backup(gait: Gait, out: Path, keep: int = HISTORY_VERSIONS) -> Path | None:
    """Write ``gait`` to ``out``; an existing file is first copied to ``.history/`` (the
    newest ``keep`` copies are kept)."""
    backup = keep_previous(Path(out), GaitError, keep=keep)
    save_gait(gait, out)
    return backup


def gait_files(folder: Path) -> list[Path]:
    """The gait files (*.yaml) of a folder, sorted by name without the suffix (so
    ``forward.yaml`` comes before ``forward-robust.yaml``)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise GaitError(f"{folder}: not a folder")
    return sorted((p for p in folder.glob("*.yaml") if p.is_file()), key=lambda p: p.stem)


def describe_pairs(pairs: Mapping[str, Sequence[str]]) -> str:
    """'A: extend>tilt_front  B: ...' for tables and logs."""
    return "  ".join(f"{leg}: {a}>{b}" for leg, (a, b) in pairs.items())
