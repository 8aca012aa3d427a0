from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
import yaml
from pydantic import ValidationError

from hsagait.config import N_SERVOS, default_config_path, load_config, parse_config
from hsagait.errors import ConfigError
from hsagait.fileio import read_yaml
from hsagait.search.log import config_fingerprint


def write(tmp_path: Path, data: object, name: str = "robot.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data) if not isinstance(data, str) else data)
    return path


def test_default_describes_the_hsabot(config):
    assert config.robot == "sim"
    assert config.legs == ("A", "B", "C", "D")
    assert len(config.servos) == N_SERVOS
    assert [s.channel for s in config.servos] == list(range(16))
    assert config.body_length == pytest.approx(0.15)
    assert config.travel_limit == pytest.approx(0.8)
    assert len(config.primitive_names) == 7
    assert config.primitive("A", "neutral") == (0.5, 0.5, 0.5, 0.5)
    assert config.primitive("C", "extend") == (1.0, 0.0, 1.0, 0.0)
    assert list(config.leg_servos("B")) == [4, 5, 6, 7]
    # The six non-neutral primitives are the six ways to put two of four servos at 1.
    patterns = {config.primitive("A", n) for n in config.primitive_names if n != "neutral"}
    assert len(patterns) == 6 and all(sum(p) == 2 for p in patterns)


def test_user_config_overrides_field_by_field(tmp_path):
    path = write(
        tmp_path,
        {
            "step_delay": 0.25,
            "sim": {"seed": 7},
            "servos": {3: {"direction": -1}},
            "leg_primitives": {"B": {"tilt_front": [1, 0, 0, 1]}},
        },
    )
    config = load_config(path)
    assert config.step_delay == 0.25
    assert config.sim.seed == 7
    assert config.sim.variation == pytest.approx(0.2)  # untouched field keeps the default
    assert config.servos[3].direction == -1 and config.servos[2].direction == 1
    assert config.servos[3].pulse_us == config.servos[2].pulse_us
    assert config.primitive("B", "tilt_front") == (1.0, 0.0, 0.0, 1.0)
    assert config.primitive("A", "tilt_front") == (0.0, 1.0, 1.0, 0.0)
    assert config.source == str(path)


def test_hsagait_yaml_in_working_directory_is_found(tmp_path, monkeypatch):
    write(tmp_path, {"step_delay": 0.3}, "hsagait.yaml")
    monkeypatch.chdir(tmp_path)
    assert load_config().step_delay == 0.3
    assert load_config(search_cwd=False).step_delay == 0.1


def test_config_is_frozen(config):
    with pytest.raises(AttributeError):
        config.step_delay = 1.0  # type: ignore[misc]


@pytest.mark.parametrize(
    ("data", "expected"),
    [
        ({"step_delay": -0.1}, r"field 'step_delay': value -0.1 is outside"),
        ({"step_delay": "fast"}, r"field 'step_delay': expected a number, got 'fast'"),
        ({"stepdelay": 0.1}, r"field 'stepdelay': unknown field \(did you mean 'step_delay'\?\)"),
        ({"legs": ["A", "B", "C"]}, r"field 'legs': expected 4 distinct leg names"),
        ({"primitives": {"extend": [1, 0, 1]}}, r"field 'primitives.extend': expected 4 numbers"),
        ({"primitives": {"extend": [1, 0, 1, 2]}}, r"'primitives.extend\[3\]': value 2 is outside"),
        ({"leg_primitives": {"E": {}}}, r"'leg_primitives.E': unknown leg"),
        (
            {"leg_primitives": {"A": {"tilt_frnt": [0, 1, 1, 0]}}},
            r"unknown primitive \(did you mean 'tilt_front'\?\)",
        ),
        ({"servos": {16: {"direction": 1}}}, r"field 'servos.16': servo index must be 0-15"),
        ({"servos": {2: {"direction": 0}}}, r"'servos.2.direction': value 0 is not allowed"),
        (
            {"servos": {2: {"pulse_us": [1500, 1000, 2000]}}},
            r"'servos.2.pulse_us': pulses .* increase",
        ),
        ({"servos": {2: {"channel": 3}}}, r"field 'servos': two servos share a channel"),
        ({"robot": "hsabott"}, r"field 'robot': value 'hsabott' \(did you mean 'hsabot'\?\)"),
        ({"sim": {"pose": "gps"}}, r"field 'sim.pose': value 'gps' is not allowed"),
        ({"tags": {"robot_id": 0}}, r"'tags.robot_id': value 0 equals tags.origin_id"),
        ({"format": 2}, r"field 'format': version 2 is not supported"),
        ({"sim": {"seed": 2_000_000}}, r"'sim.seed': value 2000000 is outside \[0, 1000000\]"),
        ({"sim": {"seed": -1}}, r"'sim.seed': value -1 is outside \[0, 1000000\]"),
    ],
)
def test_bad_fields_are_named(tmp_path, data, expected):
    path = write(tmp_path, data)
    with pytest.raises(ConfigError, match=expected) as info:
        load_config(path)
    message = str(info.value)
    assert message.startswith(str(path)) and "\n" not in message


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(ConfigError, match=r"nope.yaml: file not found"):
        load_config(tmp_path / "nope.yaml")
    bad = write(tmp_path, "step_delay: [0.1\nsim: {seed: 1}\n")
    with pytest.raises(ConfigError, match=r"robot.yaml: line \d+, column \d+: YAML syntax error"):
        load_config(bad)
    with pytest.raises(ConfigError, match=r"expected a mapping of config fields"):
        load_config(write(tmp_path, "- 1\n- 2\n"))
    with pytest.raises(ConfigError, match=r"is a folder"):
        load_config(tmp_path)


def test_with_robot_refuses_unknown_kind(config):
    assert config.with_robot("hsabot").robot == "hsabot"
    with pytest.raises(ConfigError, match=r"unknown robot 'simm' \(did you mean 'sim'\?\)"):
        config.with_robot("simm")


def test_workspace_distance(config):
    cx, cy = config.workspace.center
    assert config.workspace.distance_to_wall(cx, cy) == pytest.approx(0.375)
    assert config.workspace.distance_to_wall(cx + 0.3, cy) == pytest.approx(0.075)
    assert config.workspace.distance_to_wall(cx + 0.5, cy) < 0


def test_the_packaged_default_keeps_its_fingerprint(config, tmp_path):
    """Resuming a search compares the log's config fingerprint: the packaged default's must not
    move with how the config is checked (pinned before the move to pydantic), nor with a
    section added later while it holds its default (``sim.leg``, issue 30: logs written
    before it still resume); a changed ``sim.leg`` is another robot."""
    assert config_fingerprint(config) == "aa2010d8b96d90b3"
    path = tmp_path / "hsagait.yaml"
    path.write_text("sim:\n  leg:\n    stroke: 0.008\n")
    assert config_fingerprint(load_config(path)) not in ("aa2010d8b96d90b3", "")
    path.write_text("sim:\n  leg:\n    stroke: 0.007\n")  # the default, written out
    assert config_fingerprint(load_config(path)) == "aa2010d8b96d90b3"


def test_sections_are_frozen_hashable_and_checked_on_replace(config):
    assert hash(config.sim) == hash(load_config(search_cwd=False).sim)
    assert {config.camera, config.tags, config.servos[0]} >= {config.camera}
    assert dataclasses.replace(config.tags, decimate=2.0).decimate == 2.0
    with pytest.raises(ValidationError):
        dataclasses.replace(config.tags, decimate=9.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        config.sim.noise = 0.0  # type: ignore[misc]


def test_files_name_the_gait_and_log_folders(tmp_path, config):
    assert (config.files.gaits_dir, config.files.logs_dir) == (Path("gaits"), Path("logs"))
    mine = load_config(write(tmp_path, {"files": {"gaits_dir": "lab/gaits"}}))
    assert mine.files.gaits_dir == Path("lab/gaits") and mine.files.logs_dir == Path("logs")
    with pytest.raises(
        ConfigError, match=r"field 'files.logs_dir': expected a folder name, got ''"
    ):
        load_config(write(tmp_path, {"files": {"logs_dir": ""}}))


@pytest.mark.parametrize(
    ("changes", "expected"),
    [
        ({"seed": 2_000_000}, r"^seed: value 2000000 is outside \[0, 1000000\]$"),
        ({"seed": True}, r"^seed: expected a whole number, got True$"),
        ({"noise": -1.0}, r"^noise: value -1 is outside \[0, 100\]$"),
    ],
)
def test_with_sim_checks_the_change_and_names_the_setting(config, changes, expected):
    with pytest.raises(ConfigError, match=expected) as info:
        config.with_sim(**changes)
    assert info.value.fields == tuple(changes)
    assert config.with_sim(seed=5).sim.seed == 5


@pytest.mark.parametrize(
    ("data", "expected"),
    [
        # An unknown key is reported before the fields it leaves missing, as before.
        (
            {"search": {"zz": 3}},
            r"field 'search.zz': unknown field; allowed: settle_time, ",
        ),
        (
            {"trace": {"tolerance": [0.1, 0.1]}},
            r"field 'trace.tolerance': expected 3 numbers, got 2$",
        ),
        (
            {"primitives": {"extend": [1, 0, 1]}},
            r"field 'primitives.extend': expected 4 numbers, got 3$",
        ),
        (
            {"tags": {"lost_tag_timeout": -1}},
            r"field 'tags.lost_tag_timeout': value -1 must be >= 0$",
        ),
        (
            {"tags": {"family": "tag36h10"}},
            r"value 'tag36h10' \(did you mean 'tag36h11'\?\) is not",
        ),
        ({"sim": {"noise": float("nan")}}, r"field 'sim.noise': expected a number, got nan$"),
        (
            {"sim": {"fast_wear": "yes"}},
            r"field 'sim.fast_wear': expected true or false, got 'yes'$",
        ),
        (
            {"serial": {"retries": 2.0}},
            r"field 'serial.retries': expected a whole number, got 2.0$",
        ),
        ({"camera": {"device": [0]}}, r"field 'camera.device': expected a camera index or path"),
        ({"servos": {"x": {}}}, r"field 'servos.x': expected a whole number as a key, got 'x'$"),
        ({"legs": "ABCD"}, r"field 'legs': expected a list of names, got 'ABCD'$"),
        ({"files": {"history_versions": 0}}, r"'files.history_versions': value 0 is outside \["),
        ({"workspace": {"margin": 0.5}}, r"'workspace.margin': value 0.5 leaves no room in a 0.75"),
    ],
)
def test_more_bad_fields_are_named(tmp_path, data, expected):
    path = write(tmp_path, data)
    with pytest.raises(ConfigError, match=expected) as info:
        load_config(path)
    assert str(info.value).startswith(f"{path}: field '") and "\n" not in str(info.value)


def test_incomplete_data_lists_every_missing_field():
    data = read_yaml(default_config_path(), ConfigError)
    del data["adapt"]["half_life"], data["adapt"]["min_cycles"]
    with pytest.raises(ConfigError, match=r"^c.yaml: field 'adapt': missing field\(s\): "):
        parse_config(data, "c.yaml")
    with pytest.raises(ConfigError, match=r"half_life, min_cycles$"):
        parse_config(data, "c.yaml")
