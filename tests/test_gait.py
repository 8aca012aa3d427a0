from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from hsagait.errors import GaitError
from hsagait.fileio import set_yaml_key
from hsagait.gait import (
    VELOCITY_UNITS,
    Gait,
    Velocity,
    gait_files,
    gait_from_pairs,
    gait_to_dict,
    load_gait,
    neutral_pairs,
    save_gait,
    steps_from_pairs,
)
from tests.conftest import SHIPPED

PAIRS = {
    "A": ("extend", "tilt_front"),
    "B": ("contract", "neutral"),
    "C": ("tilt_left", "tilt_right"),
    "D": ("neutral", "tilt_back"),
}


def write(tmp_path: Path, data: object) -> Path:
    path = tmp_path / "g.yaml"
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data))
    return path


def test_pairs_make_two_primitive_steps_and_a_neutral_one(config):
    steps = steps_from_pairs(config, PAIRS)
    assert len(steps) == 3 and all(len(s) == 16 for s in steps)
    assert steps[0][0:4] == config.primitive("A", "extend")
    assert steps[1][0:4] == config.primitive("A", "tilt_front")
    assert steps[0][4:8] == config.primitive("B", "contract")
    assert steps[1][12:16] == config.primitive("D", "tilt_back")
    assert steps[2] == (0.5,) * 16
    assert steps_from_pairs(config, neutral_pairs(config)) == ((0.5,) * 16,) * 3


def test_round_trip_is_exact(config, tmp_path):
    gait = gait_from_pairs(
        config,
        PAIRS,
        name="forward",
        step_delay=0.1,
        reward={"preset": "forward", "coefficients": {"a": 1.0, "e": -0.1}},
        velocity=Velocity(mean=(0.001, -1e-4, 0.0123), std=(1e-4, 2e-5, 0.001), cycles=15),
        provenance={"robot": "sim", "seed": 3, "evaluations": 196},
    )
    path = tmp_path / "forward.yaml"
    save_gait(gait, path)
    again = load_gait(path, config)
    assert again == gait
    assert gait_to_dict(again) == gait_to_dict(gait)
    raw = Gait(name="odd", steps=((0.1234567890123,) * 16, (1.0,) * 16), step_delay=0.2)
    save_gait(raw, path)
    assert load_gait(path, config) == raw


def test_handcrafted_gait_ships(config, repo):
    gait = load_gait(SHIPPED / "handcrafted.yaml", config)
    assert not gait.searched
    assert len(gait.steps) == 11
    assert gait.steps[0] == config.primitive("A", "extend") * 4
    assert gait.step_delay == pytest.approx(0.1)


def test_legs_and_matching_steps_are_accepted(config, tmp_path):
    data = gait_to_dict(gait_from_pairs(config, PAIRS))
    assert load_gait(write(tmp_path, data), config).legs == PAIRS


BASE = {"format": 1, "name": "g"}
ROW = [0.5] * 16


@pytest.mark.parametrize(
    ("data", "expected"),
    [
        ({**BASE, "steps": [[0.5] * 15]}, r"'steps\[0\]': expected 16 servo states, got 15"),
        ({**BASE, "steps": [ROW, [*ROW[:15], 1.5]]}, r"'steps\[1\]\[15\]': state 1.5 is outside"),
        ({**BASE, "steps": []}, r"'steps': expected a non-empty list"),
        ({**BASE, "steps": [[*ROW[:3], "x", *ROW[4:]]]}, r"'steps\[0\]\[3\]': expected a number"),
        ({**BASE, "steps": ["row"]}, r"'steps\[0\]': expected 16 servo states, got 'row'"),
        ({**BASE, "steps": [ROW], "reward": [1]}, r"'reward': expected a mapping \{preset"),
        ({**BASE, "steps": [ROW], "reward": {"preset": 3}}, r"'reward.preset': expected text"),
        (
            {**BASE, "steps": [ROW], "reward": {"coefficients": {"a": "1"}}},
            r"'reward.coefficients.a': expected a number, got '1'",
        ),
        (
            {**BASE, "steps": [ROW], "step_delay": 0},
            r"'step_delay': value 0 s is outside \[0.005, 10\]",
        ),
        (
            {**BASE, "steps": [ROW], "step_delay": float("inf")},
            r"'step_delay': value inf s is outside",
        ),
        ({**BASE, "legs": {"A": ["extend", "neutral"]}}, r"missing leg\(s\) B, C, D"),
        (
            {**BASE, "legs": {**{k: list(v) for k, v in PAIRS.items()}, "E": ["neutral"] * 2}},
            r"'legs.E': unknown leg",
        ),
        (
            {**BASE, "legs": {**{k: list(v) for k, v in PAIRS.items()}, "B": ["extnd", "neutral"]}},
            r"'legs.B\[0\]': unknown primitive 'extnd' \(did you mean 'extend'\?\)",
        ),
        ({**BASE, "stepz": [ROW]}, r"'stepz': unknown field \(did you mean 'steps'\?\)"),
        ({**BASE}, r"a gait needs 'legs'"),
        ({**BASE, "legs": None}, r"a gait needs 'legs'"),
        ({**BASE, "legs": None, "steps": None}, r"a gait needs 'legs'"),
        ("", r"g.yaml: the file is empty"),
        ({"name": "g", "steps": [ROW]}, r"'format': missing; a gait file starts with 'format: 1'"),
        ({"format": None, "steps": [ROW]}, r"'format': version None is not supported"),
    ],
)
def test_bad_gaits_are_named(config, tmp_path, data, expected):
    path = write(tmp_path, data)
    with pytest.raises(GaitError, match=expected) as info:
        load_gait(path, config)
    assert str(info.value).startswith(str(path)) and "\n" not in str(info.value)


def test_both_forms_disagreeing_is_refused(config, tmp_path):
    data = gait_to_dict(gait_from_pairs(config, PAIRS))
    data["steps"][1][5] = 0.0 if data["steps"][1][5] else 1.0
    with pytest.raises(
        GaitError, match=r"'steps': disagrees with 'legs' \(first at step 1, servo 5\)"
    ):
        load_gait(write(tmp_path, data), config)


def test_yaml_syntax_error_has_line(config, tmp_path):
    path = write(tmp_path, "format: 1\nsteps:\n  - [0.5, 0.5\n  - foo: ]\n")
    with pytest.raises(GaitError, match=r"g.yaml: line \d+, column \d+: YAML syntax error"):
        load_gait(path, config)


def test_save_is_atomic_and_checks_folder(config, tmp_path, monkeypatch):
    path = tmp_path / "keep.yaml"
    gait = gait_from_pairs(config, PAIRS, name="keep")
    save_gait(gait, path)
    before = path.read_text()

    import hsagait.fileio as fileio

    def broken_dump(data: object) -> str:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(fileio.os, "replace", lambda *a: broken_dump(None))
    with pytest.raises(GaitError, match=r"keep.yaml: cannot write \(No space left on device\)"):
        save_gait(gait.with_(name="other"), path)
    assert path.read_text() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.yaml"]  # no temp file left
    with pytest.raises(GaitError, match=r"folder .* does not exist"):
        save_gait(gait, tmp_path / "missing" / "x.yaml")


def test_save_keeps_the_file_mode_and_follows_symlinks(config, tmp_path):
    import os
    import stat

    gait = gait_from_pairs(config, PAIRS, name="shared")
    path = tmp_path / "shared.yaml"
    save_gait(gait, path)
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~umask  # not mkstemp's 0600
    path.chmod(0o664)
    save_gait(gait.with_(name="again"), path)
    assert stat.S_IMODE(path.stat().st_mode) == 0o664
    link = tmp_path / "link.yaml"
    link.symlink_to(path)
    save_gait(gait.with_(name="through-link"), link)
    assert link.is_symlink()
    assert load_gait(path, config).name == "through-link"


def test_gait_files_lists_a_gait_before_its_variants(tmp_path: Path) -> None:
    for name in ("forward-robust2.yaml", "forward.yaml", "forward-robust.yaml", "notes.txt"):
        (tmp_path / name).write_text("{}\n")
    (tmp_path / "folder.yaml").mkdir()  # not a file
    assert [p.name for p in gait_files(tmp_path)] == [
        "forward.yaml",
        "forward-robust.yaml",
        "forward-robust2.yaml",
    ]


def test_a_written_gait_says_the_units_of_its_velocity(config, tmp_path):
    """Issue 33: velocity.mean had no units anywhere a user looks. The comment sits right
    above `velocity:`, survives the online section's update (which keeps every other line)
    and changes nothing read back."""
    velocity = Velocity(mean=(0.004, 0.0009, -0.0053), std=(1e-4, 2e-4, 1e-3), cycles=10)
    gait = gait_from_pairs(config, PAIRS, name="forward", velocity=velocity)
    path = tmp_path / "forward.yaml"
    save_gait(gait, path)
    text = path.read_text()
    lines = text.splitlines()
    at = lines.index("velocity:")
    assert "\n".join(lines[at - 2 : at]) + "\n" == VELOCITY_UNITS
    assert "[x m (forward), y m (left), theta rad (counter-clockwise)]" in VELOCITY_UNITS
    assert load_gait(path, config) == gait
    online = set_yaml_key(text, "online", {"updated": "2026-12-22T00:00:00+00:00"}, ("velocity",))
    assert online.startswith(text)  # every line kept, the comment too (steps: an unindented list)
    bare = gait_from_pairs(config, PAIRS, name="bare")
    save_gait(bare, path)
    assert "# " not in path.read_text()
