"""The robot's mirror images (config ``symmetry``) and the hints they make of a gait folder."""

from __future__ import annotations

from pathlib import Path

import pytest

from hsagait.config import RobotConfig, load_config
from hsagait.errors import ConfigError
from hsagait.gait import gait_from_pairs, save_gait
from hsagait.reward import preset
from hsagait.search.hints import MAX_HINTS, folder_hints, image_pairs, image_reward, images
from tests.conftest import SHIPPED

# A gait whose every leg differs, so that each image moves something.
GAIT = {
    "A": ("tilt_left", "extend"),
    "B": ("tilt_front", "contract"),
    "C": ("neutral", "tilt_back"),
    "D": ("tilt_right", "tilt_left"),
}


def _config(tmp_path: Path, text: str) -> RobotConfig:
    path = tmp_path / "robot.yaml"
    path.write_text(text)
    return load_config(path)


def test_the_packaged_robot_has_two_images_and_their_composition(config: RobotConfig) -> None:
    mirror, rotate, both = images(config)
    assert (mirror.name, rotate.name, both.name) == ("mirror", "rotate", "mirror+rotate")
    # reflected across the body x axis: A front-left <-> B front-right, tilts left <-> right
    assert image_pairs(GAIT, mirror) == {
        "B": ("tilt_right", "extend"),
        "A": ("tilt_front", "contract"),
        "D": ("neutral", "tilt_back"),
        "C": ("tilt_left", "tilt_right"),
    }
    # half a turn: A <-> C, B <-> D, every tilt to the opposite side
    assert image_pairs(GAIT, rotate) == {
        "C": ("tilt_right", "extend"),
        "D": ("tilt_back", "contract"),
        "A": ("neutral", "tilt_front"),
        "B": ("tilt_left", "tilt_right"),
    }
    assert image_pairs(GAIT, both) == image_pairs(image_pairs(GAIT, mirror), rotate)
    for image in (mirror, rotate, both):
        assert image_pairs(image_pairs(GAIT, image), image) == GAIT  # an image maps back


@pytest.mark.parametrize(
    ("reward", "image", "expected"),
    [
        ("turn-left", "mirror", "turn-right"),
        ("left", "mirror", "right"),
        ("forward", "mirror", "forward"),
        ("forward", "rotate", "backward"),
        ("turn-left", "rotate", "turn-left"),
        ("right", "rotate", "left"),
        ("forward", "mirror+rotate", "backward"),
        ("left", "mirror+rotate", "left"),
        ("turn-right", "mirror+rotate", "turn-left"),
    ],
)
def test_an_image_of_a_preset_reward_is_the_preset_it_mirrors(
    config: RobotConfig, reward: str, image: str, expected: str
) -> None:
    by_name = {i.name: i for i in images(config)}
    assert image_reward(preset(reward), by_name[image]).same_as(preset(expected))


def _write(folder: Path, config: RobotConfig, name: str, reward: str, pairs: dict) -> None:  # type: ignore[type-arg]
    save_gait(
        gait_from_pairs(config, pairs, name=name, reward=preset(reward).to_dict()),
        folder / f"{name}.yaml",
    )


def test_folder_hints_are_the_gaits_for_the_reward_then_every_image(
    tmp_path: Path, config: RobotConfig
) -> None:
    mirror, rotate, both = images(config)
    other = {"A": ("extend", "tilt_front"), "B": ("tilt_left", "neutral")} | {
        leg: ("contract", "tilt_right") for leg in ("C", "D")
    }
    spare = {"A": ("tilt_left", "contract"), "B": ("tilt_back", "extend")} | {
        leg: ("neutral", "tilt_front") for leg in ("C", "D")
    }
    _write(tmp_path, config, "turn-left", "turn-left", GAIT)
    _write(tmp_path, config, "turn-right", "turn-right", other)
    _write(tmp_path, config, "spare", "turn-right", spare)  # also turn-right, after the named
    _write(tmp_path, config, "turn-left-robust", "turn-left", other)  # turn-left too
    (tmp_path / "broken.yaml").write_text("legs: [oops\n")  # skipped, not an error
    hints = folder_hints(config, preset("turn-left"), tmp_path / "turn-left.yaml")
    assert [h.describe() for h in hints] == [
        f"{tmp_path}/turn-left.yaml",
        f"{tmp_path}/turn-left-robust.yaml",
        f"{tmp_path}/turn-right.yaml (mirror)",  # named after the preset: first
        f"{tmp_path}/spare.yaml (mirror)",
        f"{tmp_path}/turn-left.yaml (rotate)",
        f"{tmp_path}/turn-left-robust.yaml (rotate)",
        f"{tmp_path}/turn-right.yaml (mirror+rotate)",
        f"{tmp_path}/spare.yaml (mirror+rotate)",
    ]
    assert [h.pairs for h in hints] == [
        GAIT,
        other,
        image_pairs(other, mirror),
        image_pairs(spare, mirror),
        image_pairs(GAIT, rotate),
        image_pairs(other, rotate),
        image_pairs(other, both),
        image_pairs(spare, both),
    ]
    # a new file: the gaits for the reward beside it, then the images; a gait twice once
    # (every leg alike: its images are itself)
    alike = {leg: ("extend", "extend") for leg in config.legs}
    _write(tmp_path, config, "turn-right", "turn-right", alike)
    (tmp_path / "spare.yaml").unlink()
    fresh = folder_hints(config, preset("turn-left"), tmp_path / "new.yaml")
    assert [h.describe() for h in fresh] == [
        f"{tmp_path}/turn-left.yaml",  # named after the preset: first
        f"{tmp_path}/turn-left-robust.yaml",
        f"{tmp_path}/turn-right.yaml (mirror)",
        f"{tmp_path}/turn-left.yaml (rotate)",
        f"{tmp_path}/turn-left-robust.yaml (rotate)",
    ]
    # No hint for forward in the folder: the shipped library's hints, as a fresh folder's.
    shipped = folder_hints(config, preset("forward"), SHIPPED / "forward.yaml")
    assert folder_hints(config, preset("forward"), tmp_path / "forward.yaml") == shipped
    assert shipped and all(h.file.parent == SHIPPED for h in shipped)


def test_a_folder_of_many_gaits_gives_at_most_max_hints(
    tmp_path: Path, config: RobotConfig
) -> None:
    names = config.primitive_names
    for k in range(MAX_HINTS + 3):
        pairs = {leg: (names[k % len(names)], names[k // len(names)]) for leg in config.legs}
        _write(tmp_path, config, f"forward-{k:02d}", "forward", pairs)
    hints = folder_hints(config, preset("forward"), tmp_path / "forward.yaml")
    assert len(hints) == MAX_HINTS
    assert [h.file.name for h in hints] == [f"forward-{k:02d}.yaml" for k in range(MAX_HINTS)]


def test_a_robot_without_images_gets_the_own_gait_only(tmp_path: Path) -> None:
    config = _config(tmp_path, "symmetry: {mirror: null, rotate: null}\n")
    assert images(config) == ()
    _write(tmp_path, config, "turn-left", "turn-left", GAIT)
    _write(tmp_path, config, "turn-right", "turn-right", GAIT)
    hints = folder_hints(config, preset("turn-left"), tmp_path / "turn-left.yaml")
    assert [h.pairs for h in hints] == [GAIT]
    one = _config(tmp_path, "symmetry: {rotate: null}\n")
    assert [i.name for i in images(one)] == ["mirror"]


def test_a_user_config_gets_whole_images_and_none_for_renamed_legs(tmp_path: Path) -> None:
    # an image the user names replaces the packaged one whole (not merged key by key)
    turned = _config(tmp_path, "symmetry: {rotate: {legs: {A: C}}}\n")  # C -> A implied
    rotate = next(i for i in images(turned) if i.name == "rotate")
    assert rotate.legs == {"A": "C", "B": "B", "C": "A", "D": "D"}
    assert rotate.primitives["tilt_left"] == "tilt_left"
    assert [i.name for i in images(turned)][:2] == ["mirror", "rotate"]  # mirror kept
    # other leg names: the packaged images (which name A-D) are left out, not refused
    renamed = _config(tmp_path, "legs: [FL, FR, BR, BL]\n")
    assert images(renamed) == ()
    own = _config(
        tmp_path,
        "legs: [FL, FR, BR, BL]\nsymmetry: {mirror: {legs: {FL: FR, BL: BR}, "
        "primitives: {tilt_left: tilt_right}}}\n",
    )
    assert [i.name for i in images(own)] == ["mirror"]
    assert images(own)[0].legs == {"FL": "FR", "FR": "FL", "BR": "BL", "BL": "BR"}
    # the same primitive names with other states (a calibration) keep the images
    same = _config(tmp_path, "primitives: {neutral: [0.5, 0.5, 0.5, 0.5], extend: [1, 0, 1, 0], "
                   "contract: [0, 1, 0, 1], tilt_front: [0, 1, 1, 0], tilt_back: [1, 0, 0, 1], "
                   "tilt_left: [0, 0, 0.9, 0.9], tilt_right: [0.9, 0.9, 0, 0]}\n")  # fmt: skip
    assert len(images(same)) == 3


def test_a_custom_reward_finds_its_image(tmp_path: Path, config: RobotConfig) -> None:
    """A gait searched for a=1 b=-0.3 (forward, bearing right), mirrored, is a hint for
    a=1 b=0.3; turned half a turn, for a=-1 b=0.3."""
    from hsagait.reward import Reward

    right_ish = Reward("custom", a=1.0, b=-0.3, f=-0.1)
    save_gait(
        gait_from_pairs(config, GAIT, name="mine", reward=right_ish.to_dict()),
        tmp_path / "mine.yaml",
    )
    left_ish = Reward("custom", a=1.0, b=0.3, f=-0.1)
    hints = folder_hints(config, left_ish, tmp_path / "new.yaml")
    assert [h.describe() for h in hints] == [f"{tmp_path}/mine.yaml (mirror)"]
    back = folder_hints(config, Reward("custom", a=-1.0, b=0.3, f=-0.1), tmp_path / "b.yaml")
    assert [h.describe() for h in back] == [f"{tmp_path}/mine.yaml (rotate)"]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "symmetry: {mirror: {legs: {A: C, C: B}}}\n",
            "field 'symmetry.mirror.legs.A': A -> C but C -> B: an image must map back "
            "(A -> C -> A)",
        ),
        (
            "symmetry: {mirror: {legs: {A: E}}}\n",
            "field 'symmetry.mirror.legs.A': unknown leg 'E'",
        ),
        (
            "symmetry: {rotate: {primitives: {extend: stretch}}}\n",
            "field 'symmetry.rotate.primitives.extend': unknown primitive 'stretch'",
        ),
        ("symmetry: {flip: null}\n", "field 'symmetry.flip': unknown image"),
        ("symmetry: {mirror: {legs: {}, turns: 1}}\n", "field 'symmetry.mirror.turns'"),
        ("symmetry: [mirror]\n", "field 'symmetry': expected a mapping (mirror, rotate)"),
        ("symmetry: {mirror: {legs: [], primitives: {}}}\n", "field 'symmetry.mirror.legs'"),
        (
            "legs: [FL, FR, BR, BL]\nsymmetry: {rotate: {legs: {A: C}, primitives: {}}}\n",
            "unknown leg 'A'; legs are 'FL', 'FR', 'BR' or 'BL' (map this robot's own, or "
            "set symmetry.rotate: null)",
        ),
    ],
)
def test_a_bad_symmetry_is_refused_with_the_field_named(
    tmp_path: Path, text: str, message: str
) -> None:
    with pytest.raises(ConfigError) as info:
        _config(tmp_path, text)
    assert message in str(info.value), str(info.value)
