"""The settings the methods read: the cage, search, trace, online adaptation, the files kept,
and the robot's mirror images (``symmetry``)."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Annotated, Any

from pydantic import Field, field_validator, model_validator
from pydantic.dataclasses import dataclass

from hsagait.config.validation import (
    SECTION,
    Invalid,
    Number,
    Pair,
    Positive,
    Whole,
    invalid,
    show,
)
from hsagait.errors import choices, did_you_mean


@dataclass(frozen=True, config=SECTION)
class WorkspaceConfig:
    center: Pair
    size: Positive
    margin: Annotated[Number, Field(ge=0.0, le=1.0)]

    @model_validator(mode="after")
    def _room(self) -> WorkspaceConfig:
        # Hand-written: a rule across two fields.
        if self.margin * 2 >= self.size:
            raise invalid(
                f"value {self.margin:g} leaves no room in a {self.size:g} m cage", "margin"
            )
        return self

    def distance_to_wall(self, x: float, y: float) -> float:
        """Distance (m) from (x, y) to the nearest cage wall; negative outside the cage."""
        half = self.size / 2
        return min(half - abs(x - self.center[0]), half - abs(y - self.center[1]))


@dataclass(frozen=True, config=SECTION)
class SearchConfig:
    settle_time: Annotated[Number, Field(ge=0.0, le=60.0)]
    cycles_translation: Annotated[Whole, Field(ge=1, le=1000)]
    cycles_rotation: Annotated[Whole, Field(ge=1, le=1000)]


@dataclass(frozen=True, config=SECTION)
class FilesConfig:
    history_versions: Annotated[Whole, Field(ge=1, le=10_000)]  # previous versions kept per
    # overwritten file (.history/)
    gaits_dir: Path = Path("gaits")  # the user's gaits (relative: to the working directory)
    logs_dir: Path = Path("logs")  # the user's search logs (relative: to the working directory)

    @field_validator("gaits_dir", "logs_dir", mode="before")
    @classmethod
    def _folder(cls, value: Any) -> Any:
        # Hand-written: pydantic takes "" for a Path (the working directory, unasked for).
        if not isinstance(value, (str, Path)) or str(value) == "":
            raise invalid(f"expected a folder name, got {show(value)}")
        return value


Tolerance = Annotated[Number, Field(ge=1e-4, le=10.0)]


@dataclass(frozen=True, config=SECTION)
class TraceConfig:
    tolerance: tuple[Tolerance, Tolerance, Tolerance]
    check_every: Annotated[Whole, Field(ge=1, le=1000)]


@dataclass(frozen=True, config=SECTION)
class DamageConfig:
    """``adapt.damage``: when a gait changed suddenly within one command (hsagait/damage.py)."""

    sigmas: Annotated[Number, Field(ge=0.1, le=1000.0)]  # combined deviations from the estimate
    relative: Annotated[Number, Field(ge=0.001, le=100.0)]  # ... and this fraction of its motion
    cycles: Annotated[Whole, Field(ge=1, le=1_000_000)]  # steady cycles the command needs


@dataclass(frozen=True, config=SECTION)
class AdaptConfig:
    """Online gait velocities (hsagait/adapt.py, docs/adaptation.md)."""

    half_life: Annotated[Number, Field(ge=1.0, le=1e6)]  # gait cycles to weigh a sample half
    min_cycles: Annotated[Whole, Field(ge=1, le=1_000_000)]  # steady cycles before use
    drift_sigmas: Annotated[Number, Field(ge=0.1, le=1000.0)]  # drift: online mean this many
    # deviations outside the measured band
    drift_relative: Annotated[Number, Field(ge=0.001, le=100.0)]  # ... or the primary axis
    # changed by this fraction
    drift_context: Annotated[Number, Field(ge=0.0, le=10.0)]  # in use a gait differs from
    # its clean measurement by about this fraction of its motion: part of the band
    damage: DamageConfig


# How each mirror image of the robot changes a body velocity (vx, vy, vtheta): reflected
# across the body x axis, sideways motion and turns change sign; turned half a turn, both
# translations do.
SYMMETRY_SIGNS: dict[str, tuple[int, int, int]] = {"mirror": (1, -1, -1), "rotate": (-1, -1, 1)}


@dataclass(frozen=True, config=SECTION)
class ImageSpec:
    """One entry of ``symmetry``: the legs and primitives it swaps (the rest map to themselves)."""

    legs: dict[str, str] | None = None
    primitives: dict[str, str] | None = None


@dataclasses.dataclass(frozen=True)
class Symmetry:
    """One mirror image of the robot (the config's ``symmetry``): the gait a leg plays
    moves to leg ``legs[leg]`` with each primitive renamed by ``primitives``, and the robot
    then moves at ``signs`` times the original body velocity."""

    name: str
    legs: dict[str, str]
    primitives: dict[str, str]
    signs: tuple[int, int, int]

    def then(self, other: Symmetry) -> Symmetry:
        """This image followed by ``other``."""
        return Symmetry(
            f"{self.name}+{other.name}",
            {leg: other.legs[to] for leg, to in self.legs.items()},
            {name: other.primitives[to] for name, to in self.primitives.items()},
            (
                self.signs[0] * other.signs[0],
                self.signs[1] * other.signs[1],
                self.signs[2] * other.signs[2],
            ),
        )


def symmetry_names(raw: Any) -> Any:
    """``symmetry`` before validation: a mapping of known image names (said here, as the
    names and the images' order matter)."""
    allowed = tuple(SYMMETRY_SIGNS)
    if raw is None:
        return {}
    if not isinstance(raw, dict):
        raise invalid(f"expected a mapping ({', '.join(allowed)}), got {show(raw)}")
    for name in raw:
        if name not in allowed:
            raise invalid(
                f"unknown image{did_you_mean(str(name), allowed)}; allowed: {', '.join(allowed)}",
                str(name),
            )
    return raw


def symmetries(
    specs: dict[str, ImageSpec | None], legs: tuple[str, ...], names: tuple[str, ...]
) -> tuple[Symmetry, ...]:
    """The configured mirror images, each completed to a map of the legs and primitives onto
    themselves. Hand-written: a map that must name this robot's own legs and map back."""
    return tuple(
        Symmetry(
            name,
            _image_map(spec.legs, f"symmetry.{name}.legs", legs, "leg"),
            _image_map(spec.primitives, f"symmetry.{name}.primitives", names, "primitive"),
            SYMMETRY_SIGNS[name],
        )
        for name, spec in specs.items()
        if spec is not None
    )


def _image_map(
    raw: dict[str, str] | None, where: str, items: tuple[str, ...], kind: str
) -> dict[str, str]:
    """``raw`` (a mapping of some of ``items`` to others) completed with each named pair's
    way back (``A: B`` maps B to A too) and the identity, refused unless it maps back."""
    raw = raw or {}
    full = {item: item for item in items}
    for key, value in raw.items():
        for item in (key, value):
            if item not in items:
                raise Invalid(
                    f"{where}.{key}",
                    f"unknown {kind} '{item}'{did_you_mean(item, items)}; "
                    f"{kind}s are {choices(items)} (map this robot's own, or set "
                    f"{where.rsplit('.', 1)[0]}: null)",
                )
        full[key] = value
    for key, value in raw.items():
        if value not in raw:
            full[value] = key  # the way back, when not named
    for key, value in full.items():
        if full[value] != key:
            raise Invalid(
                f"{where}.{key}",
                f"{key} -> {value} but {value} -> {full[value]}: an image must map back "
                f"({key} -> {value} -> {key})",
            )
    return full
