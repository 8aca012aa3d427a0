"""The settings hsagait/sim reads: the simulator, its servo model and its overhead camera.

(They live here, not in hsagait/sim, because the config layer sits below the devices: the
method layers read the config but may not import a device package.)
"""

from __future__ import annotations

import typing
from typing import Annotated, Literal

from pydantic import Field, Strict, ValidationError, model_validator
from pydantic.dataclasses import dataclass

from hsagait.config.tracking import Distortion, Tilt
from hsagait.config.validation import SECTION, Flag, Number, Positive, Unit, Whole, invalid
from hsagait.errors import ConfigError

MAX_SEED = 1_000_000
ServoModel = Literal["datasheet", "lag"]
SERVO_MODELS: tuple[str, ...] = typing.get_args(ServoModel)
SERVO_VOLTAGE_RANGE = (4.8, 6.0)  # V: the Power HD 1440A datasheet's two operating points
Image = Annotated[Whole, Field(ge=16, le=8192)]
Seconds = Annotated[Number, Field(ge=1e-3, le=10.0)]
# sim.leg's ranges (SI units); `hsagait sim fit` keeps its fitted values inside them.
LEG_STROKE_RANGE = (0.0005, 0.05)  # m
LEG_LEVER_RANGE = (0.002, 0.05)  # m
LEG_HSA_STIFFNESS_RANGE = (10.0, 10000.0)  # N/m
LEG_BENDING_STIFFNESS_RANGE = (0.0, 100.0)  # N·m/rad
LEG_STRENGTH_RANGE = (0.2, 3.0)
LEG_CONTRACTION_RANGE = (0.0, 0.02)  # m
LEG_TIME_CONSTANT_RANGE = (0.0, 2.0)  # s
# Today's leg: a full tilt pattern tilts the unloaded leg 0.05 rad against 10 N·m/rad, so
# lever = 0.05 x 10 / (4 x 600 N/m x 7 mm) and the leg's own bending stiffness is what the
# four HSA springs at that lever leave of the 10 (written out exactly: the defaults reproduce
# the earlier constants bit for bit).
LEG_LEVER = 0.02976190476190476
LEG_BENDING_STIFFNESS = 7.874149659863946


LegStrength = Annotated[Number, Field(ge=LEG_STRENGTH_RANGE[0], le=LEG_STRENGTH_RANGE[1])]
LegContraction = Annotated[Number, Field(ge=LEG_CONTRACTION_RANGE[0], le=LEG_CONTRACTION_RANGE[1])]
LegName = Literal["A", "B", "C", "D"]


@dataclass(frozen=True, config=SECTION)
class SimCameraConfig:
    """The simulated overhead camera's own lens and mount (``sim.camera``).

    It renders ``width`` x ``height`` frames at ``fps`` through the pinhole ``fx``, ``fy``,
    ``cx``, ``cy`` with ``distortion``, hanging ``mount_height`` (m) above the cage centre,
    turned by ``tilt`` (rad, the convention of :class:`CameraConfig`). The tracker reading its
    frames assumes exactly this camera (:meth:`RobotConfig.with_sim_camera`); a real
    camera's config never inherits it.
    """

    width: Image
    height: Image
    fps: Annotated[Number, Field(ge=0.1, le=1000.0)]
    fx: Positive
    fy: Positive
    cx: Number
    cy: Number
    distortion: Distortion
    tilt: Tilt
    mount_height: Annotated[Number, Field(ge=0.2, le=10.0)]


@dataclass(frozen=True, config=SECTION)
class ServoConfig:
    """``sim.servo``: how the simulated servos move (see hsagait/sim/servo.py)."""

    model: ServoModel = "datasheet"  # datasheet (slew and torque limited) or
    # lag (first-order lag)
    voltage: Annotated[Number, Field(ge=SERVO_VOLTAGE_RANGE[0], le=SERVO_VOLTAGE_RANGE[1])] = 4.8
    speed_s_per_60deg: Seconds | None = None  # s per 60° at no load; None: datasheet at voltage
    stall_torque: Seconds | None = None  # N·m (same range); None: datasheet at voltage
    time_constant: Seconds = 0.02  # s, lag model


@dataclass(frozen=True, config=SECTION)
class LegConfig:
    """``sim.leg``: the datasheet model's HSA leg (hsagait/sim/servo.py; fitted to a measured
    sweep by ``hsagait sim fit``). HSAs are numbered as a leg's actuators: 0 front-left,
    1 front-right, 2 back-right, 3 back-left. The lag model ignores this section."""

    stroke: Annotated[Number, Field(ge=LEG_STROKE_RANGE[0], le=LEG_STROKE_RANGE[1])] = 0.007
    # m: an HSA's free extension at 72° of twist (state 0.5 -> 1)
    lever: Annotated[Number, Field(ge=LEG_LEVER_RANGE[0], le=LEG_LEVER_RANGE[1])] = LEG_LEVER
    # m: each HSA's distance from the leg's bending axes
    hsa_stiffness: Annotated[
        Number, Field(ge=LEG_HSA_STIFFNESS_RANGE[0], le=LEG_HSA_STIFFNESS_RANGE[1])
    ] = 600.0  # N/m per HSA (four in parallel)
    bending_stiffness: Annotated[
        Number, Field(ge=LEG_BENDING_STIFFNESS_RANGE[0], le=LEG_BENDING_STIFFNESS_RANGE[1])
    ] = LEG_BENDING_STIFFNESS  # N·m/rad: the leg's own, beyond its HSAs'
    strength: tuple[LegStrength, LegStrength, LegStrength, LegStrength] = (1.0, 1.0, 1.0, 1.0)
    # each HSA's stroke relative to ``stroke``
    contraction: tuple[LegContraction, LegContraction, LegContraction, LegContraction] | None = (
        None  # m: how far each HSA can shorten below its neutral length; None: no stop
    )
    time_constant: Annotated[
        Number, Field(ge=LEG_TIME_CONSTANT_RANGE[0], le=LEG_TIME_CONSTANT_RANGE[1])
    ] = 0.0  # s: the leg's viscous lag, damping = this x the leg joints' stiffness; 0: none
    turned: tuple[LegName, ...] = ()
    # legs mounted half a turn about their axis: the swept HSA i sits at position
    # TURNED[i] (0 <-> 2, 1 <-> 3), so ``strength`` and ``contraction`` apply turned


ServoId = Annotated[str, Strict(), Field(pattern=r"^[A-D][0-3]$")]  # leg and actuator: A0-D3
FaultKind = Literal["dead", "limp", "stuck", "weak", "torn"]
FAULT_KINDS: tuple[str, ...] = typing.get_args(FaultKind)
# What each kind names (besides ``kind``): dead (holds its last angle), limp (unpowered),
# stuck (at ``state``) and torn (its HSA loses its stiffness) a servo; weak a leg at
# ``strength`` (a fraction of its strokes).
FAULT_FIELDS = {
    "dead": ("servo",),
    "limp": ("servo",),
    "stuck": ("servo", "state"),
    "torn": ("servo",),
    "weak": ("leg", "strength"),
}


@dataclass(frozen=True, config=SECTION)
class SimFault:
    """One fault of the simulated robot (``sim.faults``; docs/simulator.md, *Faults*)."""

    kind: FaultKind
    servo: ServoId | None = None
    leg: LegName | None = None
    state: Unit | None = None
    strength: Annotated[Number, Field(ge=0.0, lt=1.0)] | None = None

    @model_validator(mode="after")
    def _fields_of_kind(self) -> SimFault:
        # Hand-written: which fields a fault needs depends on its kind.
        needs = FAULT_FIELDS[self.kind]
        for name in ("servo", "leg", "state", "strength"):
            given = getattr(self, name) is not None
            if given != (name in needs):
                verb = "takes no" if given else "needs"
                kinds = describe_fault_fields()
                raise invalid(f"a {self.kind} fault {verb} {name} ({kinds})", name)
        return self

    def spec(self) -> str:
        """The fault as :func:`parse_fault` reads it: ``dead A1``, ``weak B 0.4``."""
        if self.kind == "weak":
            return f"weak {self.leg} {self.strength:g}"
        if self.kind == "stuck":
            return f"stuck {self.servo} {self.state:g}"
        return f"{self.kind} {self.servo}"

    def describe(self) -> str:
        """``dead A1``, ``stuck C2 at 0.8``, ``weak B at 40 %``: for messages."""
        if self.kind == "weak":
            return f"weak {self.leg} at {100 * (self.strength or 0.0):g} %"
        if self.kind == "stuck":
            return f"stuck {self.servo} at {self.state:g}"
        return f"{self.kind} {self.servo}"


def parse_fault(text: str) -> SimFault:
    """A fault written as on the command line: ``dead A1``, ``limp A1``, ``torn C2``,
    ``stuck A1 0.8`` or ``weak B 0.4`` (a :class:`ConfigError`-style one line otherwise)."""
    words = text.replace(":", " ").split()
    usage = (
        f"fault {text!r}: expected KIND SERVO (dead, limp, torn: e.g. 'dead A1'), "
        "'stuck SERVO STATE' or 'weak LEG STRENGTH' (e.g. 'weak B 0.4')"
    )
    if not words or words[0] not in FAULT_KINDS:
        raise ConfigError(usage)
    kind = words[0]
    needs = FAULT_FIELDS[kind]
    if len(words) != 1 + len(needs):
        raise ConfigError(usage)
    values: dict[str, object] = {"kind": kind}
    for name, word in zip(needs, words[1:], strict=True):
        if name in ("state", "strength"):
            try:
                values[name] = float(word)
            except ValueError:
                raise ConfigError(f"fault {text!r}: {name} {word!r} is not a number") from None
        else:
            values[name] = word.upper()
    try:
        return SimFault(**values)  # type: ignore[arg-type]
    except ValidationError as exc:
        detail = exc.errors()[0]
        where = ".".join(str(p) for p in detail["loc"]) or kind
        raise ConfigError(f"fault {text!r}: {where}: {detail['msg']}") from None


def describe_fault_fields() -> str:
    """The kinds and what each needs, for messages."""
    return "; ".join(f"{kind}: {', '.join(names)}" for kind, names in FAULT_FIELDS.items())


@dataclass(frozen=True, config=SECTION)
class SimConfig:
    seed: Annotated[Whole, Field(ge=0, le=MAX_SEED)]
    variation: Annotated[Number, Field(ge=0.0, le=0.9)]
    wear_rate: Annotated[Number, Field(ge=0.0, le=1e6)]
    fast_wear: Flag
    noise: Annotated[Number, Field(ge=0.0, le=100.0)]
    tether: Flag
    realtime: Flag
    pose: Literal["tracker", "truth"]
    camera: SimCameraConfig
    servo: ServoConfig
    leg: LegConfig
    faults: tuple[SimFault, ...] = ()
