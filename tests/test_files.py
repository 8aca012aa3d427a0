"""Reading and writing files (issue 12): duplicate keys, a missing gait format, a folder named
hsagait.yaml, output paths checked before work starts, the .history limit, comment-keeping
config writes, --config after the command."""

from __future__ import annotations

from pathlib import Path

import pytest

from hsagait.cli.app import hoist_global_options
from hsagait.config import load_config, read_config_file, write_config_file
from hsagait.errors import ConfigError, GaitError, HsagaitError
from hsagait.fileio import (
    HISTORY_FOLDER,
    check_output_path,
    history_versions,
    keep_previous,
    read_yaml,
)
from hsagait.gait import load_gait
from tests.cli import one_line_error, run
from tests.conftest import SHIPPED

ROW = "[" + ", ".join(["0.5"] * 16) + "]"


# --- item 7: a key given twice, a missing format ---------------------------------------------


def test_a_gait_key_given_twice_is_an_error_with_its_line(tmp_path: Path, config) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "g.yaml"
    path.write_text(f"format: 1\nstep_delay: 0.1\nsteps: [{ROW}]\nstep_delay: 0.2\n")
    with pytest.raises(GaitError) as info:
        load_gait(path, config)
    assert str(info.value) == (
        f"{path}: line 4, column 1: key 'step_delay' given twice (first on line 2); "
        "give each key once"
    )


def test_a_nested_config_key_given_twice_is_an_error(tmp_path: Path) -> None:
    path = tmp_path / "hsagait.yaml"
    path.write_text("sim:\n  seed: 1\n  noise: 0.5\n  seed: 2\n")
    with pytest.raises(ConfigError, match=r"line 4, column 3: key 'seed' given twice"):
        load_config(path)


def test_yaml_merge_keys_and_equal_keys_in_different_mappings_are_fine(tmp_path: Path) -> None:
    path = tmp_path / "x.yaml"
    path.write_text("a: &base {k: 1}\nb:\n  <<: *base\n  j: 2\nc: {k: 3}\n")
    assert read_yaml(path, HsagaitError) == {"a": {"k": 1}, "b": {"k": 1, "j": 2}, "c": {"k": 3}}


def test_a_gait_without_format_says_what_is_expected(tmp_path: Path, config) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "g.yaml"
    path.write_text(f"steps: [{ROW}]\n")
    with pytest.raises(GaitError, match=r"'format': missing; a gait file starts with 'format: 1'"):
        load_gait(path, config)


# --- item 8: a folder named hsagait.yaml ------------------------------------------------------


def test_a_folder_named_hsagait_yaml_is_an_error(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "hsagait.yaml").mkdir()
    one_line_error(run("gaits", str(SHIPPED)), r"hsagait.yaml: is a folder, not a config")


# --- item 1: output paths checked before the work starts -------------------------------------


def test_output_path_checks(tmp_path: Path) -> None:
    (tmp_path / "adir").mkdir()
    (tmp_path / "afile").write_text("")
    with pytest.raises(HsagaitError, match=r"^out: .*adir is a folder; give a file name"):
        check_output_path(tmp_path / "adir", "out", HsagaitError)
    with pytest.raises(HsagaitError, match=r"afile is a file, not a folder"):
        check_output_path(tmp_path / "afile" / "x.csv", "out", HsagaitError)
    with pytest.raises(HsagaitError, match=r"folder .*missing does not exist"):
        check_output_path(tmp_path / "missing" / "x.csv", "out", HsagaitError, create=False)
    assert check_output_path(tmp_path / "a" / "b" / "x.csv", "out", HsagaitError) == tmp_path / "a"
    assert (tmp_path / "a" / "b").is_dir()
    # An existing file whose previous version cannot be kept (.history is a file).
    (tmp_path / "kept.yaml").write_text("x\n")
    (tmp_path / HISTORY_FOLDER).write_text("")
    with pytest.raises(HsagaitError, match=r"cannot keep the previous version of .*kept.yaml"):
        check_output_path(tmp_path / "kept.yaml", "out", HsagaitError)


def test_an_unwritable_folder_is_refused(tmp_path: Path) -> None:
    # Root writes through permission bits; nobody creates files in /proc.
    import os

    folder = Path("/proc") if os.geteuid() == 0 else tmp_path / "ro"
    if folder != Path("/proc"):
        folder.mkdir(mode=0o555)
    with pytest.raises(HsagaitError, match=rf"folder {folder} is not writable"):
        check_output_path(folder / "x.csv", "out", HsagaitError)


# --- item 25: .history keeps the last N versions per file ------------------------------------


def test_history_keeps_the_newest_versions_of_each_file(tmp_path: Path) -> None:
    path, other = tmp_path / "forward.yaml", tmp_path / "forward-old.yaml"
    other.write_text("other\n")
    keep_previous(other, keep=3)
    for k in range(6):
        path.write_text(f"version {k}\n")
        keep_previous(path, keep=3)
    kept = history_versions(path)
    assert [p.read_text() for p in kept] == ["version 3\n", "version 4\n", "version 5\n"]
    assert history_versions(other)[0].read_text() == "other\n"  # another file's copies stay


def test_history_versions_come_from_the_config(tmp_path: Path) -> None:
    config = load_config(search_cwd=False)
    assert config.files.history_versions == 20
    path = tmp_path / "hsagait.yaml"
    path.write_text("files: {history_versions: 0}\n")
    with pytest.raises(ConfigError, match=r"field 'files.history_versions': value 0"):
        load_config(path)


# --- item 26: config writes keep the user's comments and order -------------------------------

COMMENTED = """\
# My robot, calibrated on the bench.
robot: hsabot   # the real one
servos:
  # leg A
  0: {pulse_us: [500, 1500, 2500], direction: 1}  # checked by eye
  5:
    direction: -1   # mounted the other way
serial: {port: /dev/ttyACM0}
"""


def test_writing_the_config_keeps_comments_and_order(tmp_path: Path) -> None:
    path = tmp_path / "hsagait.yaml"
    path.write_text(COMMENTED)
    data = read_config_file(path)
    data["servos"][5] = {"direction": -1, "pulse_us": [560, 1600, 2650]}
    data["servos"][7] = {"pulse_us": [600, 1500, 2400], "direction": 1}
    write_config_file(path, data)
    text = path.read_text()
    for line in COMMENTED.splitlines():
        if "5:" not in line:
            assert line in text
    assert "    pulse_us: [560, 1600, 2650]" in text
    assert text.index("robot:") < text.index("servos:") < text.index("serial:")
    assert read_config_file(path) == data


def test_servo_jog_save_keeps_the_comments(tmp_path: Path) -> None:
    from hsagait.cli.servo import save_calibration

    path = tmp_path / "hsagait.yaml"
    path.write_text(COMMENTED)
    save_calibration(path, 0, [510, 1490, 2490], -1)
    text = path.read_text()
    assert "# My robot, calibrated on the bench." in text and "# mounted the other way" in text
    assert read_config_file(path)["servos"][0] == {"pulse_us": [510, 1490, 2490], "direction": -1}


def test_a_config_write_keeps_the_previous_version(tmp_path: Path) -> None:
    """servo jog / calibrate write the user's hand-edited config: the version before each
    write goes to .history/ (as gaits' do); a write that changes nothing keeps no copy."""
    from hsagait.cli.servo import save_calibration

    path = tmp_path / "hsagait.yaml"
    path.write_text(COMMENTED)
    kept = save_calibration(path, 0, [510, 1490, 2490], -1)
    assert kept is not None and kept.parent == tmp_path / ".history"
    assert kept.read_text() == COMMENTED
    assert write_config_file(path, read_config_file(path)) is None  # nothing changed
    assert len(list((tmp_path / ".history").iterdir())) == 1
    assert write_config_file(tmp_path / "new.yaml", {"robot": "sim"}) is None  # no earlier file


# --- item 18: --config after the command ------------------------------------------------------


def test_global_options_may_follow_the_command(tmp_path: Path) -> None:
    assert hoist_global_options(["track", "--config", "F", "--source", "sim"]) == [
        "--config", "F", "track", "--source", "sim",
    ]  # fmt: skip
    assert hoist_global_options(["trace", "letter", "N", "-c=F", "-v"]) == [
        "-c=F", "-v", "trace", "letter", "N",
    ]  # fmt: skip
    assert hoist_global_options(["play", "--", "--config"]) == ["play", "--", "--config"]
    with pytest.raises(ValueError, match="--config given twice"):
        hoist_global_options(["--config", "A", "play", "-c", "B"])


def test_config_after_the_command_is_used(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "bad.yaml").write_text("sim: {seed: -1}\n")
    one_line_error(run("gaits", str(SHIPPED), "--config", "bad.yaml"), r"sim.seed")
    one_line_error(run("track", "--source", "sim", "-c", "bad.yaml"), r"sim.seed")


@pytest.mark.parametrize("value", [1e-10, 5e-324, 3e-7, 1e-5, 0.1, 3.0, 12.5])
def test_a_float_written_to_a_config_reads_back_as_a_float(tmp_path: Path, value: float) -> None:
    # ruamel.yaml's own 1e-10 is text to the YAML 1.1 reader (then refused as not a number)
    path = tmp_path / "hsagait.yaml"
    data = {"robot": "sim", "sim": {"noise": value}}
    write_config_file(path, data)
    assert read_config_file(path) == data
    assert load_config(path).sim.noise == value
