"""Finding, merging, reading and writing config files: the packaged default overridden field
by field by a user file, resolved once by :func:`~hsagait.config.robot.parse_config`."""

from __future__ import annotations

import copy
from importlib import resources
from pathlib import Path
from typing import Any

from hsagait.config.robot import RobotConfig, parse_config
from hsagait.config.validation import show
from hsagait.errors import ConfigError
from hsagait.fileio import (
    atomic_write_text,
    keep_previous,
    read_yaml,
    read_yaml_text,
    update_yaml_document,
)

USER_CONFIG_NAME = "hsagait.yaml"


def default_config_path() -> Path:
    """Path of the packaged HSABot config."""
    return Path(str(resources.files("hsagait") / "data" / "hsabot.yaml"))


def merge(base: dict[str, Any], override: dict[str, Any]) -> dict[str, Any]:
    """Deep-merge ``override`` into a copy of ``base``: mappings merge, the rest replaces."""
    out = copy.deepcopy(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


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
        raise ConfigError(f"{path}: expected a mapping of config fields, got {show(data)}")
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
    text = read_yaml_text(path, ConfigError) if exists else ""
    updated = update_yaml_document(text, data)
    if exists and updated == text:
        return None
    backup = keep_previous(path, ConfigError, keep=parsed.files.history_versions)
    try:
        atomic_write_text(path, updated)
    except OSError as exc:
        raise ConfigError(f"{path}: cannot write ({exc.strerror or exc})") from None
    return backup
