"""The whole robot description: the config file's shape (:class:`ConfigFile`, checked by
pydantic) resolved into a :class:`RobotConfig` (the per-leg primitive tables, each servo's
calibration, the mirror images)."""

from __future__ import annotations

import dataclasses
import typing
from dataclasses import field
from typing import Annotated, Any, Literal

from pydantic import AfterValidator, Field, TypeAdapter, ValidationError, field_validator
from pydantic.dataclasses import dataclass

from hsagait.config.hardware import (
    N_SERVOS,
    SERVOS_PER_LEG,
    BodyConfig,
    SerialConfig,
    ServoCalibration,
    ServoDefaults,
    ServoOverride,
    resolve_servos,
)
from hsagait.config.method import (
    AdaptConfig,
    FilesConfig,
    ImageSpec,
    SearchConfig,
    Symmetry,
    TraceConfig,
    WorkspaceConfig,
    symmetries,
    symmetry_names,
)
from hsagait.config.sim import SimConfig
from hsagait.config.tracking import CameraConfig, TagsConfig
from hsagait.config.validation import (
    SECTION,
    Invalid,
    Number,
    Text,
    Unit,
    Whole,
    change_error,
    config_error,
    describe,
    invalid,
)
from hsagait.errors import ConfigError, choices, did_you_mean

CONFIG_FORMAT = 1
RobotKind = Literal["sim", "hsabot"]
ROBOT_KINDS: tuple[str, ...] = typing.get_args(RobotKind)
STEP_DELAY_RANGE = (0.005, 10.0)  # s per gait step that hsagait accepts anywhere

State = Annotated[tuple[Unit, ...], Field(min_length=SERVOS_PER_LEG, max_length=SERVOS_PER_LEG)]


def _four_legs(legs: tuple[str, ...]) -> tuple[str, ...]:
    # Hand-written: distinct items are no Field constraint (and one message says both rules).
    if len(legs) * SERVOS_PER_LEG != N_SERVOS or len(set(legs)) != len(legs):
        raise invalid(f"expected 4 distinct leg names (16 servos / 4 per leg), got {list(legs)}")
    return legs


@dataclass(frozen=True, config=SECTION)
class ConfigFile:
    """The config file as written (the packaged default merged with a user's): every key."""

    format: Whole
    robot: RobotKind
    body: BodyConfig
    legs: Annotated[tuple[Text, ...], AfterValidator(_four_legs)]
    primitives: Annotated[dict[Text, State], Field(min_length=1)]
    leg_primitives: dict[Text, dict[Text, State]] | None
    symmetry: dict[str, ImageSpec | None]
    travel_limit: Annotated[Number, Field(ge=0.05, le=1.0)]
    servo_defaults: ServoDefaults
    servos: dict[Whole, ServoOverride | None] | None
    step_delay: Annotated[Number, Field(ge=STEP_DELAY_RANGE[0], le=STEP_DELAY_RANGE[1])]
    serial: SerialConfig
    camera: CameraConfig
    tags: TagsConfig
    workspace: WorkspaceConfig
    search: SearchConfig
    trace: TraceConfig
    sim: SimConfig
    files: FilesConfig
    adapt: AdaptConfig

    @field_validator("format")
    @classmethod
    def _format(cls, value: int) -> int:
        # Hand-written (not Literal[1]): the message says which version this hsagait reads.
        if value != CONFIG_FORMAT:
            raise invalid(f"version {value} is not supported; this hsagait reads {CONFIG_FORMAT}")
        return value

    @field_validator("symmetry", mode="before")
    @classmethod
    def _symmetry(cls, value: Any) -> Any:
        return symmetry_names(value)


_FILE = TypeAdapter(ConfigFile)


@dataclasses.dataclass(frozen=True)
class RobotConfig:
    """The whole robot description. Build with :func:`load_config`."""

    source: str
    robot: str
    body: BodyConfig
    legs: tuple[str, ...]
    primitive_names: tuple[str, ...]
    primitives: dict[str, dict[str, tuple[float, ...]]]  # leg -> name -> 4 states
    travel_limit: float
    servos: tuple[ServoCalibration, ...]
    step_delay: float
    serial: SerialConfig
    camera: CameraConfig
    tags: TagsConfig
    workspace: WorkspaceConfig
    search: SearchConfig
    trace: TraceConfig
    sim: SimConfig
    files: FilesConfig
    adapt: AdaptConfig
    symmetries: tuple[Symmetry, ...] = ()
    raw: dict[str, Any] = field(repr=False, compare=False, default_factory=dict)

    @property
    def body_length(self) -> float:
        """m, along body x: the paper's body length (BL) unit."""
        return self.body.length

    @property
    def body_width(self) -> float:
        return self.body.width

    def primitive(self, leg: str, name: str) -> tuple[float, ...]:
        """The four servo states of primitive ``name`` on ``leg``."""
        if leg not in self.primitives:
            raise ConfigError(
                f"unknown leg '{leg}'{did_you_mean(leg, self.legs)}; legs are {choices(self.legs)}"
            )
        table = self.primitives[leg]
        if name not in table:
            raise ConfigError(
                f"unknown primitive '{name}'{did_you_mean(name, table)}; "
                f"primitives are {choices(table)}"
            )
        return table[name]

    def leg_servos(self, leg: str) -> range:
        """Servo indices owned by ``leg`` (leg L owns 4L..4L+3)."""
        index = self.legs.index(leg)
        return range(SERVOS_PER_LEG * index, SERVOS_PER_LEG * (index + 1))

    def with_robot(self, robot: str) -> RobotConfig:
        """A copy with another rig kind."""
        if robot not in ROBOT_KINDS:
            raise ConfigError(
                f"{{robot}}: unknown robot '{robot}'{did_you_mean(robot, ROBOT_KINDS)}; "
                f"allowed: {choices(ROBOT_KINDS)}",
                fields=("robot",),
            )
        return dataclasses.replace(self, robot=robot)

    def with_sim(self, **changes: Any) -> RobotConfig:
        """A copy with some simulator fields changed (e.g. ``seed``, ``realtime``), checked as
        the file's are (an error names the field as ``{seed}``, for the CLI's flag)."""
        try:
            sim = dataclasses.replace(self.sim, **changes)
        except ValidationError as exc:
            raise change_error(exc, SimConfig) from None
        return dataclasses.replace(self, sim=sim)

    def with_sim_camera(self) -> RobotConfig:
        """A copy whose ``camera`` is the simulated camera (``sim.camera``), calibrated exactly.

        The tracker reading rendered frames uses this: the simulator knows its own lens,
        tilt and image size, as a perfectly calibrated lab camera would.
        """
        sim = self.sim.camera
        camera = CameraConfig(
            device="sim",
            width=sim.width,
            height=sim.height,
            fps=sim.fps,
            max_frame_age=self.camera.max_frame_age,
            fx=sim.fx,
            fy=sim.fy,
            cx=sim.cx,
            cy=sim.cy,
            distortion=sim.distortion,
            tilt=sim.tilt,
        )
        return dataclasses.replace(self, camera=camera)


def parse_config(data: Any, source: str) -> RobotConfig:
    """Validate merged config data into a :class:`RobotConfig`; a bad field raises
    :class:`ConfigError` naming ``source``, the field, its value and what is allowed."""
    try:
        file = _FILE.validate_python(data)
        names = tuple(file.primitives)
        return RobotConfig(
            source=source,
            robot=file.robot,
            body=file.body,
            legs=file.legs,
            primitive_names=names,
            primitives=_leg_tables(file),
            travel_limit=file.travel_limit,
            servos=resolve_servos(file.servo_defaults, file.servos),
            step_delay=file.step_delay,
            serial=file.serial,
            camera=file.camera,
            tags=file.tags,
            workspace=file.workspace,
            search=file.search,
            trace=file.trace,
            sim=file.sim,
            files=file.files,
            adapt=file.adapt,
            symmetries=symmetries(file.symmetry, file.legs, names),
            raw=data,
        )
    except ValidationError as exc:
        raise config_error(source, *describe(exc, ConfigFile)) from None
    except Invalid as exc:
        raise config_error(source, exc.where, exc.message) from None


def _leg_tables(file: ConfigFile) -> dict[str, dict[str, tuple[float, ...]]]:
    """Each leg's primitive table: ``primitives`` with the leg's ``leg_primitives``.
    Hand-written: the overrides must name this robot's legs and primitives."""
    names = tuple(file.primitives)
    tables = {leg: dict(file.primitives) for leg in file.legs}
    for leg, table in (file.leg_primitives or {}).items():
        if leg not in tables:
            raise Invalid(
                f"leg_primitives.{leg}",
                f"unknown leg{did_you_mean(leg, file.legs)}; legs are {choices(file.legs)}",
            )
        for name, states in table.items():
            if name not in file.primitives:
                raise Invalid(
                    f"leg_primitives.{leg}.{name}",
                    f"unknown primitive{did_you_mean(name, names)}; primitives are "
                    f"{choices(names)}",
                )
            tables[leg][name] = states
    return tables
