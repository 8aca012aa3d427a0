"""Robot config: the packaged default merged with a user file, resolved once into frozen objects.

Every error names the file, the field (dotted path), the bad value and what is allowed.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from hsagait.errors import ConfigError, choices, did_you_mean
from hsagait.fileio import atomic_write_text, keep_previous, read_yaml, update_yaml_document

CONFIG_FORMAT = 1
N_SERVOS = 16
SERVOS_PER_LEG = 4
USER_CONFIG_NAME = "hsagait.yaml"
STEP_DELAY_RANGE = (0.005, 10.0)  # s per gait step that hsagait accepts anywhere
MAX_SEED = 1_000_000
ROBOT_KINDS = ("sim", "hsabot")


def default_config_path() -> Path:
    """Path of the packaged HSABot config."""
    return Path(str(resources.files("hsagait") / "data" / "hsabot.yaml"))


@dataclass(frozen=True)
class BodyConfig:
    length: float  # m, along body x (1 BL)
    width: float  # m, along body y


@dataclass(frozen=True)
class ServoCalibration:
    """One servo: PCA9685 channel, pulse widths (µs) at states 0 / 0.5 / 1, direction."""

    channel: int
    pulse_us: tuple[float, float, float]
    direction: int


# ``servo_defaults`` sets every servo's fields but its channel (servo index = channel).
SERVO_DEFAULT_FIELDS = ("pulse_us", "direction")


@dataclass(frozen=True)
class SerialConfig:
    port: str
    baudrate: int
    timeout: float
    retries: int
    watchdog: float
    watchdog_action: str
    pca9685_oscillator_hz: int


# The calibrated intrinsics of a camera: all five come from `hsagait calibrate camera` together.
INTRINSICS = ("fx", "fy", "cx", "cy", "distortion")
MAX_TILT = 0.35  # rad (about 20 degrees) of mount tilt that hsagait accepts


@dataclass(frozen=True)
class CameraConfig:
    """The overhead camera the tracker reads: the device, the mode asked of it, its lens, tilt.

    ``fx``, ``fy``, ``cx``, ``cy`` (px) and ``distortion`` (OpenCV's k1, k2, p1, p2[, k3, ...])
    are this camera's calibrated intrinsics. They come together from
    ``hsagait calibrate camera`` and are all None until then (:attr:`calibrated`): the
    tracker refuses an uncalibrated camera rather than assume some other lens.

    ``tilt`` (rad, both components) is how far the camera is turned from looking straight
    down, as a turn about the camera's own x axis (image right), then its y axis (image
    down). Sign: ``tilt[0] > 0`` shifts the view towards the bottom edge of the image (the
    point straight below the camera appears above the image centre, ``fx * tan(tilt[0])``
    px up); ``tilt[1] > 0`` shifts it towards the left edge (that point appears right of the
    centre). ``hsagait calibrate tags`` reports a measured tilt in this convention.

    A copy describing the simulated camera (device "sim", always calibrated) comes
    from :meth:`RobotConfig.with_sim_camera`.
    """

    device: str | int
    width: int
    height: int
    fps: float
    max_frame_age: float
    fx: float | None
    fy: float | None
    cx: float | None
    cy: float | None
    distortion: tuple[float, ...] | None
    tilt: tuple[float, float]  # rad, about camera x then y; see the class docstring

    @property
    def calibrated(self) -> bool:
        """Whether the intrinsics are set (the loader allows all five or none)."""
        return all(getattr(self, key) is not None for key in INTRINSICS)


@dataclass(frozen=True)
class SimCameraConfig:
    """The simulated overhead camera's own lens and mount (``sim.camera``).

    It renders ``width`` x ``height`` frames at ``fps`` through the pinhole ``fx``, ``fy``,
    ``cx``, ``cy`` with ``distortion``, hanging ``mount_height`` (m) above the cage centre,
    turned by ``tilt`` (rad, the convention of :class:`CameraConfig`). The tracker reading its
    frames assumes exactly this camera (:meth:`RobotConfig.with_sim_camera`); a real
    camera's config never inherits it.
    """

    width: int
    height: int
    fps: float
    fx: float
    fy: float
    cx: float
    cy: float
    distortion: tuple[float, ...]
    tilt: tuple[float, float]
    mount_height: float


@dataclass(frozen=True)
class TagsConfig:
    family: str
    origin_id: int
    origin_size: float
    robot_id: int
    robot_size: float
    robot_height: float
    robot_offset: tuple[float, float]
    decimate: float
    threads: int
    frames_per_measurement: int
    lost_tag_timeout: float
    max_blur: float  # px, Gaussian sigma of a tag's edges beyond which a frame is refused
    origin_hold: float  # s the averaged table frame is kept while the origin tag is unseen


@dataclass(frozen=True)
class WorkspaceConfig:
    center: tuple[float, float]
    size: float
    margin: float

    def distance_to_wall(self, x: float, y: float) -> float:
        """Distance (m) from (x, y) to the nearest cage wall; negative outside the cage."""
        half = self.size / 2
        return min(half - abs(x - self.center[0]), half - abs(y - self.center[1]))


@dataclass(frozen=True)
class SearchConfig:
    settle_time: float
    cycles_translation: int
    cycles_rotation: int


@dataclass(frozen=True)
class FilesConfig:
    history_versions: int  # previous versions kept per overwritten file (.history/)
    gaits_dir: Path  # the user's gaits (relative: to the working directory)
    logs_dir: Path  # the user's search logs (relative: to the working directory)


@dataclass(frozen=True)
class TraceConfig:
    tolerance: tuple[float, float, float]
    check_every: int


SERVO_MODELS = ("datasheet", "lag")
SERVO_VOLTAGE_RANGE = (4.8, 6.0)  # V: the Power HD 1440A datasheet's two operating points


@dataclass(frozen=True)
class ServoConfig:
    """``sim.servo``: how the simulated servos move (see hsagait/sim/servo.py)."""

    model: str = "datasheet"  # datasheet (slew and torque limited) or lag (first-order lag)
    voltage: float = 4.8  # V, datasheet model
    speed_s_per_60deg: float | None = None  # s per 60° at no load; None: datasheet at voltage
    stall_torque: float | None = None  # N·m; None: datasheet at voltage
    time_constant: float = 0.02  # s, lag model


@dataclass(frozen=True)
class AdaptConfig:
    """Online gait velocities (hsagait/adapt.py, docs/adaptation.md)."""

    half_life: float  # gait cycles after which a sample weighs half as much
    min_cycles: int  # steady cycles an online estimate needs before it is used
    drift_sigmas: float  # drift: online mean this many deviations outside the measured band
    drift_relative: float  # ... or the primary axis changed by this fraction


@dataclass(frozen=True)
class SimConfig:
    seed: int
    variation: float
    wear_rate: float
    fast_wear: bool
    noise: float
    tether: bool
    realtime: bool
    pose: str
    camera: SimCameraConfig
    servo: ServoConfig


# How each mirror image of the robot changes a body velocity (vx, vy, vtheta): reflected
# across the body x axis, sideways motion and turns change sign; turned half a turn, both
# translations do.
SYMMETRY_SIGNS: dict[str, tuple[int, int, int]] = {"mirror": (1, -1, -1), "rotate": (-1, -1, 1)}


@dataclass(frozen=True)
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


@dataclass(frozen=True)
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
        return _replace(self, robot=robot)

    def with_sim(self, **changes: Any) -> RobotConfig:
        """A copy with some simulator fields changed (e.g. ``seed``, ``realtime``)."""
        seed = changes.get("seed")
        if seed is not None and (
            isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= MAX_SEED
        ):
            raise ConfigError(
                f"{{seed}}: value {seed} is outside [0, {MAX_SEED}]", fields=("seed",)
            )
        return _replace(self, sim=_replace(self.sim, **changes))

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
        return _replace(self, camera=camera)


def _replace(obj: Any, **changes: Any) -> Any:
    return dataclasses.replace(obj, **changes)


def merge(base: dict[str, Any], override: dict[str, Any]) -> dict[str, Any]:
    """Deep-merge ``override`` into a copy of ``base``: mappings merge, the rest replaces."""
    out = copy.deepcopy(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


class _Reader:
    """Typed access to nested config fields with precise error messages."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, where: str, message: str) -> ConfigError:
        return ConfigError(f"{self.source}: field '{where}': {message}")

    def section(self, data: Any, where: str, cls: type) -> dict[str, Any]:
        """``data`` as the mapping of section ``where``, whose keys are ``cls``'s fields."""
        return self.keys(data, where, tuple(f.name for f in dataclasses.fields(cls)))

    def keys(self, data: Any, where: str, allowed: tuple[str, ...]) -> dict[str, Any]:
        """``data`` as a mapping with exactly the keys ``allowed`` (say which is wrong)."""
        if not isinstance(data, dict):
            raise self.fail(where, f"expected a mapping, got {_show(data)}")
        for key in data:
            if key not in allowed:
                raise self.fail(
                    f"{where}.{key}" if where else str(key),
                    f"unknown field{did_you_mean(str(key), allowed)}; "
                    f"allowed: {', '.join(allowed)}",
                )
        missing = [k for k in allowed if k not in data]
        if missing:
            raise self.fail(where or "(top level)", f"missing field(s): {', '.join(missing)}")
        return data

    def number(
        self,
        value: Any,
        where: str,
        *,
        low: float | None = None,
        high: float | None = None,
        positive: bool = False,
    ) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or math.isnan(value):
            raise self.fail(where, f"expected a number, got {_show(value)}")
        value = float(value)
        if positive and value <= 0:
            raise self.fail(where, f"value {value:g} must be greater than 0")
        if (low is not None and value < low) or (high is not None and value > high):
            raise self.fail(where, f"value {value:g} is outside [{low:g}, {high:g}]")
        return value

    def integer(
        self, value: Any, where: str, *, low: int | None = None, high: int | None = None
    ) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(where, f"expected a whole number, got {_show(value)}")
        if (low is not None and value < low) or (high is not None and value > high):
            if high is None:
                raise self.fail(where, f"value {value} must be >= {low}")
            raise self.fail(where, f"value {value} is outside [{low}, {high}]")
        return value

    def boolean(self, value: Any, where: str) -> bool:
        if not isinstance(value, bool):
            raise self.fail(where, f"expected true or false, got {_show(value)}")
        return value

    def text(self, value: Any, where: str, allowed: tuple[str, ...] | None = None) -> str:
        if not isinstance(value, str) or not value:
            raise self.fail(where, f"expected text, got {_show(value)}")
        if allowed is not None and value not in allowed:
            raise self.fail(
                where,
                f"value '{value}'{did_you_mean(value, allowed)} is not allowed; "
                f"allowed: {choices(allowed)}",
            )
        return value

    def numbers(
        self,
        value: Any,
        where: str,
        length: int | None = None,
        *,
        low: float | None = None,
        high: float | None = None,
    ) -> tuple[float, ...]:
        if not isinstance(value, (list, tuple)):
            raise self.fail(where, f"expected a list of numbers, got {_show(value)}")
        if length is not None and len(value) != length:
            raise self.fail(where, f"expected {length} numbers, got {len(value)}")
        if low is not None and high is not None:
            return tuple(
                self.number(v, f"{where}[{i}]", low=low, high=high) for i, v in enumerate(value)
            )
        return tuple(self.number(v, f"{where}[{i}]") for i, v in enumerate(value))


def _pair(values: tuple[float, ...]) -> tuple[float, float]:
    """Two numbers already checked to be two."""
    return (values[0], values[1])


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def find_user_config(explicit: Path | None) -> Path | None:
    """The user config: ``explicit`` if given, else ./hsagait.yaml if it exists."""
    if explicit is not None:
        return Path(explicit)
    local = Path.cwd() / USER_CONFIG_NAME
    if local.exists() and not local.is_file():
        raise ConfigError(
            f"{local}: is a folder, not a config file; rename it, or give {{config}} FILE",
            fields=("config",),
        )
    return local if local.is_file() else None


def load_config(path: Path | None = None, *, search_cwd: bool = True) -> RobotConfig:
    """Load the packaged default, overridden field by field by the user config if any."""
    default_path = default_config_path()
    data = read_yaml(default_path, ConfigError)
    user = find_user_config(path) if (path is not None or search_cwd) else None
    source = str(default_path)
    if user is not None:
        override = read_config_file(user)
        packaged = data
        data = merge(data, override)
        data["symmetry"] = _merged_symmetry(packaged, override)
        source = str(user)
    return parse_config(data, source)


def _merged_symmetry(packaged: dict[str, Any], override: dict[str, Any]) -> Any:
    """The ``symmetry`` a user config gets: each image it names replaces the packaged one
    whole (a map is a permutation: merging two key by key would mix them; null drops it);
    and the packaged images, which name the packaged legs and primitives, are left out when
    the user config renames either without giving its own."""
    base = copy.deepcopy(packaged.get("symmetry"))
    mine = override.get("symmetry", {})
    if "symmetry" in override and not isinstance(mine, dict):
        return copy.deepcopy(mine)  # null (no images), or a wrong type the parser refuses
    renamed = ("legs" in override and override["legs"] != packaged.get("legs")) or (
        isinstance(override.get("primitives"), dict)
        and set(override["primitives"]) != set(packaged.get("primitives") or {})
    )
    if renamed or not isinstance(base, dict):
        base = {}
    base.update(copy.deepcopy(mine))
    return base


def read_config_file(path: Path, *, missing_ok: bool = False) -> dict[str, Any]:
    """A user config file as a mapping: {} if it is empty (or missing, with ``missing_ok``)."""
    path = Path(path)
    if missing_ok and not path.exists():
        return {}
    data = read_yaml(path, ConfigError)
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping of config fields, got {_show(data)}")
    return data


def config_section(path: Path, data: dict[str, Any], section: str) -> dict[Any, Any]:
    """A copy of section ``section`` of user config ``data`` (read from ``path``); {} if unset."""
    part = data.get(section) or {}
    if not isinstance(part, dict):
        raise ConfigError(f"{path}: field '{section}' is not a mapping; fix it by hand first")
    return dict(part)


def write_config_file(path: Path, data: dict[str, Any]) -> Path | None:
    """Write user config ``data`` to ``path`` atomically, refusing what the loader would reject;
    return the copy of the previous version kept in ``<folder>/.history/`` (None if there was
    no file, or nothing changed).

    The file is written by hand too: when it exists, it is updated in place as a document
    (ruamel.yaml round trip), so its comments, key order and layout survive and only the
    values that changed are rewritten; the previous version is kept as gaits' are (the newest
    ``files.history_versions`` copies).
    """
    parsed = parse_config(merge(read_yaml(default_config_path(), ConfigError), data), str(path))
    path = Path(path)
    exists = path.is_file()
    try:
        text = path.read_text(encoding="utf-8") if exists else ""
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: cannot read ({exc.__class__.__name__}: {exc})") from None
    updated = update_yaml_document(text, data)
    if exists and updated == text:
        return None
    backup = keep_previous(path, ConfigError, keep=parsed.files.history_versions)
    try:
        atomic_write_text(path, updated)
    except OSError as exc:
        raise ConfigError(f"{path}: cannot write ({exc.strerror or exc})") from None
    return backup


# The file's top level: scalars and lists, then one section per config dataclass.
TOP_LEVEL = (
    "format",
    "robot",
    "body",
    "legs",
    "primitives",
    "leg_primitives",
    "symmetry",
    "travel_limit",
    "servo_defaults",
    "servos",
    "step_delay",
    "serial",
    "camera",
    "tags",
    "workspace",
    "search",
    "trace",
    "sim",
    "files",
    "adapt",
)
TAG_FAMILIES = ("tag36h11", "tag25h9", "tag16h5", "tagStandard41h12", "tagCircle21h7")


def parse_config(data: Any, source: str) -> RobotConfig:
    """Validate merged config data into a :class:`RobotConfig`."""
    r = _Reader(source)
    top = r.keys(data, "", TOP_LEVEL)
    fmt = r.integer(top["format"], "format")
    if fmt != CONFIG_FORMAT:
        raise r.fail(
            "format", f"version {fmt} is not supported; this hsagait reads {CONFIG_FORMAT}"
        )
    legs = _legs(r, top["legs"])
    names, primitives = _primitives(r, top["primitives"], top["leg_primitives"], legs)
    return RobotConfig(
        source=source,
        robot=r.text(top["robot"], "robot", ROBOT_KINDS),
        body=_body(r, top["body"]),
        legs=legs,
        primitive_names=names,
        primitives=primitives,
        travel_limit=r.number(top["travel_limit"], "travel_limit", low=0.05, high=1.0),
        servos=_servos(r, top["servo_defaults"], top["servos"]),
        step_delay=r.number(
            top["step_delay"], "step_delay", low=STEP_DELAY_RANGE[0], high=STEP_DELAY_RANGE[1]
        ),
        serial=_serial(r, top["serial"]),
        camera=_camera(r, top["camera"]),
        tags=_tags(r, top["tags"]),
        workspace=_workspace(r, top["workspace"]),
        search=_search(r, top["search"]),
        trace=_trace(r, top["trace"]),
        sim=_sim(r, top["sim"]),
        files=_files(r, top["files"]),
        adapt=_adapt(r, top["adapt"]),
        symmetries=_symmetries(r, top["symmetry"], legs, names),
        raw=data,
    )


def _body(r: _Reader, data: Any) -> BodyConfig:
    b = r.section(data, "body", BodyConfig)
    return BodyConfig(
        length=r.number(b["length"], "body.length", positive=True),
        width=r.number(b["width"], "body.width", positive=True),
    )


def _legs(r: _Reader, raw: Any) -> tuple[str, ...]:
    if not isinstance(raw, list) or not all(isinstance(x, str) for x in raw):
        raise r.fail("legs", f"expected a list of leg names, got {_show(raw)}")
    if len(raw) * SERVOS_PER_LEG != N_SERVOS or len(set(raw)) != len(raw):
        raise r.fail("legs", f"expected 4 distinct leg names (16 servos / 4 per leg), got {raw}")
    return tuple(raw)


def _primitives(
    r: _Reader, raw: Any, per_leg_raw: Any, legs: tuple[str, ...]
) -> tuple[tuple[str, ...], dict[str, dict[str, tuple[float, ...]]]]:
    """The primitive names (in config order) and each leg's table (with per-leg overrides)."""
    if not isinstance(raw, dict) or not raw:
        raise r.fail("primitives", f"expected a mapping of name -> 4 states, got {_show(raw)}")
    base = {
        str(name): r.numbers(v, f"primitives.{name}", SERVOS_PER_LEG, low=0.0, high=1.0)
        for name, v in raw.items()
    }
    names = tuple(base)
    per_leg_raw = per_leg_raw or {}
    if not isinstance(per_leg_raw, dict):
        raise r.fail(
            "leg_primitives", f"expected a mapping leg -> primitives, got {_show(per_leg_raw)}"
        )
    primitives = {leg: dict(base) for leg in legs}
    for leg, table in per_leg_raw.items():
        if leg not in legs:
            raise r.fail(
                f"leg_primitives.{leg}",
                f"unknown leg{did_you_mean(str(leg), legs)}; legs are {choices(legs)}",
            )
        if not isinstance(table, dict):
            raise r.fail(f"leg_primitives.{leg}", f"expected a mapping, got {_show(table)}")
        for name, v in table.items():
            if name not in base:
                raise r.fail(
                    f"leg_primitives.{leg}.{name}",
                    f"unknown primitive{did_you_mean(str(name), names)}; "
                    f"primitives are {choices(names)}",
                )
            primitives[leg][name] = r.numbers(
                v, f"leg_primitives.{leg}.{name}", SERVOS_PER_LEG, low=0.0, high=1.0
            )
    return names, primitives


def _symmetries(
    r: _Reader, raw: Any, legs: tuple[str, ...], names: tuple[str, ...]
) -> tuple[Symmetry, ...]:
    """The configured mirror images (``symmetry``), each a complete map of legs and
    primitives onto themselves that maps back (an image of an image is the robot)."""
    allowed = tuple(SYMMETRY_SIGNS)
    if raw is None:
        return ()
    if not isinstance(raw, dict):
        raise r.fail("symmetry", f"expected a mapping ({', '.join(allowed)}), got {_show(raw)}")
    images = []
    for name, spec in raw.items():
        if name not in allowed:
            raise r.fail(
                f"symmetry.{name}",
                f"unknown image{did_you_mean(str(name), allowed)}; allowed: {', '.join(allowed)}",
            )
        if spec is None:
            continue
        where = f"symmetry.{name}"
        if not isinstance(spec, dict):
            raise r.fail(where, f"expected a mapping (legs, primitives), got {_show(spec)}")
        for key in spec:
            if key not in ("legs", "primitives"):
                raise r.fail(
                    f"{where}.{key}",
                    f"unknown field{did_you_mean(str(key), ('legs', 'primitives'))}; "
                    "allowed: legs, primitives",
                )
        images.append(
            Symmetry(
                name,
                _image_map(r, spec.get("legs"), f"{where}.legs", legs, "leg"),
                _image_map(r, spec.get("primitives"), f"{where}.primitives", names, "primitive"),
                SYMMETRY_SIGNS[name],
            )
        )
    return tuple(images)


def _image_map(
    r: _Reader, raw: Any, where: str, items: tuple[str, ...], kind: str
) -> dict[str, str]:
    """``raw`` (a mapping of some of ``items`` to others) completed with each named pair's
    way back (``A: B`` maps B to A too) and the identity, refused unless it maps back."""
    if raw is None:
        raw = {}
    if not isinstance(raw, dict):
        raise r.fail(where, f"expected a mapping {kind} -> {kind}, got {_show(raw)}")
    full = {item: item for item in items}
    for key, value in raw.items():
        for item in (key, value):
            if item not in items:
                raise r.fail(
                    f"{where}.{key}",
                    f"unknown {kind} '{item}'{did_you_mean(str(item), items)}; "
                    f"{kind}s are {choices(items)} (map this robot's own, or set "
                    f"{where.rsplit('.', 1)[0]}: null)",
                )
        full[str(key)] = str(value)
    for key, value in raw.items():
        if value not in raw:
            full[str(value)] = str(key)  # the way back, when not named
    for key, value in full.items():
        if full[value] != key:
            raise r.fail(
                f"{where}.{key}",
                f"{key} -> {value} but {value} -> {full[value]}: an image must map back "
                f"({key} -> {value} -> {key})",
            )
    return full


def _servos(r: _Reader, defaults_raw: Any, overrides: Any) -> tuple[ServoCalibration, ...]:
    """Each servo's calibration: ``servo_defaults`` overridden per servo index by ``servos``."""
    defaults = r.keys(defaults_raw, "servo_defaults", SERVO_DEFAULT_FIELDS)
    overrides = overrides or {}
    if not isinstance(overrides, dict):
        raise r.fail("servos", f"expected a mapping servo index -> fields, got {_show(overrides)}")
    for key in overrides:
        if isinstance(key, bool) or not isinstance(key, int) or not 0 <= key < N_SERVOS:
            raise r.fail(f"servos.{key}", f"servo index must be 0-{N_SERVOS - 1}")
    servos = []
    for index in range(N_SERVOS):
        where = f"servos.{index}"
        override = overrides.get(index) or {}
        if not isinstance(override, dict):
            raise r.fail(where, f"expected a mapping of servo fields, got {_show(override)}")
        entry = r.section({"channel": index, **defaults, **override}, where, ServoCalibration)
        pulses = r.numbers(entry["pulse_us"], f"{where}.pulse_us", 3, low=400.0, high=2800.0)
        if not pulses[0] < pulses[1] < pulses[2]:
            raise r.fail(
                f"{where}.pulse_us", f"pulses {list(pulses)} must increase (states 0 < 0.5 < 1)"
            )
        direction = r.integer(entry["direction"], f"{where}.direction")
        if direction not in (1, -1):
            raise r.fail(
                f"{where}.direction", f"value {direction} is not allowed; allowed: 1 or -1"
            )
        servos.append(
            ServoCalibration(
                channel=r.integer(entry["channel"], f"{where}.channel", low=0, high=15),
                pulse_us=(pulses[0], pulses[1], pulses[2]),
                direction=direction,
            )
        )
    channels = [s.channel for s in servos]
    if len(set(channels)) != N_SERVOS:
        raise r.fail("servos", f"two servos share a channel: {channels}")
    return tuple(servos)


def _serial(r: _Reader, data: Any) -> SerialConfig:
    s = r.section(data, "serial", SerialConfig)
    return SerialConfig(
        port=r.text(s["port"], "serial.port"),
        baudrate=r.integer(s["baudrate"], "serial.baudrate", low=1),
        timeout=r.number(s["timeout"], "serial.timeout", positive=True),
        retries=r.integer(s["retries"], "serial.retries", low=0, high=100),
        watchdog=r.number(s["watchdog"], "serial.watchdog", low=0.05, high=60.0),
        watchdog_action=r.text(
            s["watchdog_action"], "serial.watchdog_action", ("neutral", "relax")
        ),
        pca9685_oscillator_hz=r.integer(
            s["pca9685_oscillator_hz"],
            "serial.pca9685_oscillator_hz",
            low=20_000_000,
            high=30_000_000,
        ),
    )


def _camera(r: _Reader, data: Any) -> CameraConfig:
    if isinstance(data, dict) and "mount_height" in data:
        raise r.fail(
            "camera.mount_height",
            "moved to sim.camera.mount_height: it places the simulated camera (the tracker "
            "measures a real camera's height from the origin tag); move or delete it",
        )
    c = r.section(data, "camera", CameraConfig)
    device = c["device"]
    if isinstance(device, bool) or not isinstance(device, (int, str)):
        raise r.fail("camera.device", f"expected a camera index or path, got {_show(device)}")
    given = [k for k in INTRINSICS if c[k] is not None]
    if given and len(given) < len(INTRINSICS):
        missing = [k for k in INTRINSICS if c[k] is None]
        raise r.fail(
            f"camera.{missing[0]}",
            f"not set while {', '.join(f'camera.{k}' for k in given)} "
            f"{'is' if len(given) == 1 else 'are'}: the intrinsics belong together; set all of "
            f"{', '.join(INTRINSICS)} (`hsagait calibrate camera` writes them) or none",
        )

    def lens(key: str, **limits: Any) -> float | None:
        return None if c[key] is None else r.number(c[key], f"camera.{key}", **limits)

    camera = CameraConfig(
        device=device,
        width=r.integer(c["width"], "camera.width", low=16),
        height=r.integer(c["height"], "camera.height", low=16),
        fps=r.number(c["fps"], "camera.fps", positive=True),
        max_frame_age=r.number(c["max_frame_age"], "camera.max_frame_age", positive=True),
        fx=lens("fx", positive=True),
        fy=lens("fy", positive=True),
        cx=lens("cx"),
        cy=lens("cy"),
        distortion=(
            None
            if c["distortion"] is None
            else _distortion(r, c["distortion"], "camera.distortion")
        ),
        tilt=_tilt(r, c["tilt"], "camera.tilt"),
    )
    return camera


def _distortion(r: _Reader, value: Any, where: str) -> tuple[float, ...]:
    coefficients = r.numbers(value, where)
    if len(coefficients) not in (4, 5, 8, 12, 14):
        raise r.fail(where, f"expected 4, 5, 8, 12 or 14 coefficients, got {len(coefficients)}")
    return coefficients


def _tilt(r: _Reader, value: Any, where: str) -> tuple[float, float]:
    """A mount tilt: two angles in radians, each within +-MAX_TILT (the error says radians)."""
    tilt = _pair(r.numbers(value, where, 2))
    for i, v in enumerate(tilt):
        if abs(v) > MAX_TILT:
            hint = (
                f"; was it meant in degrees? {v:g} deg is {math.radians(v):.4f} rad"
                if abs(v) <= 20
                else ""
            )
            raise r.fail(
                f"{where}[{i}]",
                f"value {v:g} rad is outside [{-MAX_TILT:g}, {MAX_TILT:g}] rad "
                f"(about +-{math.degrees(MAX_TILT):.0f} deg); the tilt is in radians{hint}",
            )
    return tilt


def _sim_camera(r: _Reader, data: Any) -> SimCameraConfig:
    c = r.section(data, "sim.camera", SimCameraConfig)
    return SimCameraConfig(
        width=r.integer(c["width"], "sim.camera.width", low=16, high=8192),
        height=r.integer(c["height"], "sim.camera.height", low=16, high=8192),
        fps=r.number(c["fps"], "sim.camera.fps", low=0.1, high=1000.0),
        fx=r.number(c["fx"], "sim.camera.fx", positive=True),
        fy=r.number(c["fy"], "sim.camera.fy", positive=True),
        cx=r.number(c["cx"], "sim.camera.cx"),
        cy=r.number(c["cy"], "sim.camera.cy"),
        distortion=_distortion(r, c["distortion"], "sim.camera.distortion"),
        tilt=_tilt(r, c["tilt"], "sim.camera.tilt"),
        mount_height=r.number(c["mount_height"], "sim.camera.mount_height", low=0.2, high=10.0),
    )


def _tags(r: _Reader, data: Any) -> TagsConfig:
    t = r.section(data, "tags", TagsConfig)
    tags = TagsConfig(
        family=r.text(t["family"], "tags.family", TAG_FAMILIES),
        origin_id=r.integer(t["origin_id"], "tags.origin_id", low=0),
        origin_size=r.number(t["origin_size"], "tags.origin_size", positive=True),
        robot_id=r.integer(t["robot_id"], "tags.robot_id", low=0),
        robot_size=r.number(t["robot_size"], "tags.robot_size", positive=True),
        robot_height=r.number(t["robot_height"], "tags.robot_height", low=0.0, high=1.0),
        robot_offset=_pair(r.numbers(t["robot_offset"], "tags.robot_offset", 2)),
        decimate=r.number(t["decimate"], "tags.decimate", low=1.0, high=8.0),
        threads=r.integer(t["threads"], "tags.threads", low=1, high=64),
        frames_per_measurement=r.integer(
            t["frames_per_measurement"], "tags.frames_per_measurement", low=1, high=100
        ),
        lost_tag_timeout=r.number(t["lost_tag_timeout"], "tags.lost_tag_timeout", low=0.0),
        max_blur=r.number(t["max_blur"], "tags.max_blur", low=0.3, high=10.0),
        origin_hold=r.number(t["origin_hold"], "tags.origin_hold", low=0.0, high=600.0),
    )
    if tags.origin_id == tags.robot_id:
        raise r.fail(
            "tags.robot_id",
            f"value {tags.robot_id} equals tags.origin_id; the two tags need distinct ids",
        )
    return tags


def _workspace(r: _Reader, data: Any) -> WorkspaceConfig:
    w = r.section(data, "workspace", WorkspaceConfig)
    workspace = WorkspaceConfig(
        center=_pair(r.numbers(w["center"], "workspace.center", 2)),
        size=r.number(w["size"], "workspace.size", positive=True),
        margin=r.number(w["margin"], "workspace.margin", low=0.0, high=1.0),
    )
    if workspace.margin * 2 >= workspace.size:
        raise r.fail(
            "workspace.margin",
            f"value {workspace.margin:g} leaves no room in a {workspace.size:g} m cage",
        )
    return workspace


def _search(r: _Reader, data: Any) -> SearchConfig:
    se = r.section(data, "search", SearchConfig)
    return SearchConfig(
        settle_time=r.number(se["settle_time"], "search.settle_time", low=0.0, high=60.0),
        cycles_translation=r.integer(
            se["cycles_translation"], "search.cycles_translation", low=1, high=1000
        ),
        cycles_rotation=r.integer(
            se["cycles_rotation"], "search.cycles_rotation", low=1, high=1000
        ),
    )


def _files(r: _Reader, data: Any) -> FilesConfig:
    fi = r.section(data, "files", FilesConfig)
    return FilesConfig(
        history_versions=r.integer(
            fi["history_versions"], "files.history_versions", low=1, high=10_000
        ),
        gaits_dir=Path(r.text(fi["gaits_dir"], "files.gaits_dir")),
        logs_dir=Path(r.text(fi["logs_dir"], "files.logs_dir")),
    )


def _adapt(r: _Reader, data: Any) -> AdaptConfig:
    ad = r.section(data, "adapt", AdaptConfig)
    return AdaptConfig(
        half_life=r.number(ad["half_life"], "adapt.half_life", low=1.0, high=1e6),
        min_cycles=r.integer(ad["min_cycles"], "adapt.min_cycles", low=1, high=1_000_000),
        drift_sigmas=r.number(ad["drift_sigmas"], "adapt.drift_sigmas", low=0.1, high=1000.0),
        drift_relative=r.number(
            ad["drift_relative"], "adapt.drift_relative", low=0.001, high=100.0
        ),
    )


def _trace(r: _Reader, data: Any) -> TraceConfig:
    tr = r.section(data, "trace", TraceConfig)
    tolerance = r.numbers(tr["tolerance"], "trace.tolerance", 3, low=1e-4, high=10.0)
    return TraceConfig(
        tolerance=(tolerance[0], tolerance[1], tolerance[2]),
        check_every=r.integer(tr["check_every"], "trace.check_every", low=1, high=1000),
    )


def _servo(r: _Reader, data: Any) -> ServoConfig:
    sv = r.section(data, "sim.servo", ServoConfig)

    def optional(key: str, high: float) -> float | None:
        value = sv[key]
        return None if value is None else r.number(value, f"sim.servo.{key}", low=1e-3, high=high)

    low, high = SERVO_VOLTAGE_RANGE
    return ServoConfig(
        model=r.text(sv["model"], "sim.servo.model", SERVO_MODELS),
        voltage=r.number(sv["voltage"], "sim.servo.voltage", low=low, high=high),
        speed_s_per_60deg=optional("speed_s_per_60deg", 10.0),
        stall_torque=optional("stall_torque", 10.0),
        time_constant=r.number(sv["time_constant"], "sim.servo.time_constant", low=1e-3, high=10.0),
    )


def _sim(r: _Reader, data: Any) -> SimConfig:
    si = r.section(data, "sim", SimConfig)
    return SimConfig(
        seed=r.integer(si["seed"], "sim.seed", low=0, high=MAX_SEED),
        variation=r.number(si["variation"], "sim.variation", low=0.0, high=0.9),
        wear_rate=r.number(si["wear_rate"], "sim.wear_rate", low=0.0, high=1e6),
        fast_wear=r.boolean(si["fast_wear"], "sim.fast_wear"),
        noise=r.number(si["noise"], "sim.noise", low=0.0, high=100.0),
        tether=r.boolean(si["tether"], "sim.tether"),
        realtime=r.boolean(si["realtime"], "sim.realtime"),
        pose=r.text(si["pose"], "sim.pose", ("tracker", "truth")),
        camera=_sim_camera(r, si["camera"]),
        servo=_servo(r, si["servo"]),
    )
