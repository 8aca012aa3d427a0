"""Robot config: the packaged default merged with a user file, resolved once into frozen objects.

One module per part, each holding the settings its part reads: ``hardware`` (body, servo
calibration, serial link), ``tracking`` (lab camera, tags), ``sim`` (simulator, its servo
model and camera), ``method`` (cage, search, trace, adaptation, files, symmetry), ``robot``
(the file's shape and :class:`RobotConfig`), ``loading`` (find, merge, read, write) and
``validation`` (the field types and the one-line error). They sit in this package, below the
devices in the import layers, because the method layers read them but may not import a device.
Every error names the file, the field (dotted path), the bad value and what is allowed.
"""

from hsagait.config.hardware import (
    N_SERVOS,
    SERVOS_PER_LEG,
    BodyConfig,
    SerialConfig,
    ServoCalibration,
)
from hsagait.config.loading import (
    USER_CONFIG_NAME,
    config_section,
    default_config_path,
    find_user_config,
    load_config,
    merge,
    read_config_file,
    write_config_file,
)
from hsagait.config.method import (
    SYMMETRY_SIGNS,
    AdaptConfig,
    DamageConfig,
    FilesConfig,
    SearchConfig,
    Symmetry,
    TraceConfig,
    WorkspaceConfig,
)
from hsagait.config.robot import (
    CONFIG_FORMAT,
    ROBOT_KINDS,
    STEP_DELAY_RANGE,
    RobotConfig,
    parse_config,
)
from hsagait.config.sim import (
    MAX_SEED,
    SERVO_MODELS,
    SERVO_VOLTAGE_RANGE,
    LegConfig,
    ServoConfig,
    SimCameraConfig,
    SimConfig,
    SimFault,
)
from hsagait.config.tracking import INTRINSICS, MAX_TILT, TAG_FAMILIES, CameraConfig, TagsConfig
from hsagait.errors import ConfigError  # raised by every loader here

__all__ = [
    "CONFIG_FORMAT",
    "INTRINSICS",
    "MAX_SEED",
    "MAX_TILT",
    "N_SERVOS",
    "ROBOT_KINDS",
    "SERVOS_PER_LEG",
    "SERVO_MODELS",
    "SERVO_VOLTAGE_RANGE",
    "STEP_DELAY_RANGE",
    "SYMMETRY_SIGNS",
    "TAG_FAMILIES",
    "USER_CONFIG_NAME",
    "AdaptConfig",
    "BodyConfig",
    "CameraConfig",
    "ConfigError",
    "DamageConfig",
    "FilesConfig",
    "LegConfig",
    "RobotConfig",
    "SearchConfig",
    "SerialConfig",
    "ServoCalibration",
    "ServoConfig",
    "SimCameraConfig",
    "SimConfig",
    "SimFault",
    "Symmetry",
    "TagsConfig",
    "TraceConfig",
    "WorkspaceConfig",
    "config_section",
    "default_config_path",
    "find_user_config",
    "load_config",
    "merge",
    "parse_config",
    "read_config_file",
    "write_config_file",
]
