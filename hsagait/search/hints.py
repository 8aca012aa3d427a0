"""First guesses for the model search: gaits that walked before (docs/search.md, "Hints").

The searched gaits in the output's folder for the same reward (the one at the output path
first: a lab's last result, the shipped ``<preset>.yaml`` and ``<preset>-robust*.yaml``),
and the robot's mirror images (the config's ``symmetry``) of the gaits there whose reward
is an image of it; at most ``MAX_HINTS``. A gait searched
for turn-right, reflected across the body's x axis (legs A <-> B, C <-> D, tilt left <->
right), is what the mirrored robot would turn left with; a backward gait turned half a turn
is a forward one. On a real robot the legs differ, so an image is a first guess (one
evaluation), not an answer: on the benchmark's robots the images of the shipped library
score from a twentieth to more than the best gait known (docs/search.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from dataclasses import replace as replace_fields
from pathlib import Path

from hsagait.config import RobotConfig, Symmetry
from hsagait.errors import HsagaitError
from hsagait.gait import Gait, Pair, load_gait
from hsagait.library import is_shipped, shipped_folder
from hsagait.reward import PRESETS, Reward, preset, reward_from_dict

Pairs = dict[str, Pair]
# The most hints a search tries (one evaluation each): a folder holding many gaits for a
# reward does not spend the budget on them.
MAX_HINTS = 8


@dataclass(frozen=True)
class Hint:
    """A gait to try early: ``pairs``, from ``file``, seen through mirror image ``image``
    (None: the gait as it is)."""

    pairs: Pairs
    file: Path
    image: str | None = None

    def describe(self) -> str:
        """The file, and the image it was seen through: ``gaits/turn-right.yaml (mirror)``."""
        return str(self.file) if self.image is None else f"{self.file} ({self.image})"


def images(config: RobotConfig) -> tuple[Symmetry, ...]:
    """The robot's mirror images: each one its config names and, with two, both in turn."""
    found = list(config.symmetries)
    if len(found) == 2:
        found.append(found[0].then(found[1]))
    return tuple(found)


def image_pairs(pairs: Pairs, image: Symmetry) -> Pairs:
    """The gait the imaged robot plays for ``pairs``: each leg's pair, renamed, on its image."""
    return {
        image.legs[leg]: (image.primitives[a], image.primitives[b]) for leg, (a, b) in pairs.items()
    }


def image_reward(reward: Reward, image: Symmetry) -> Reward:
    """The reward whose best gait, imaged, is best for ``reward``: the signed coefficients
    (a, b, c) change as ``image`` changes the velocity; the drift penalties do not."""
    sx, sy, sth = image.signs
    return replace_fields(
        reward,
        name=f"{reward.name} ({image.name})",
        a=reward.a * sx,
        b=reward.b * sy,
        c=reward.c * sth,
    )


def gait_with_reward(
    path: Path, config: RobotConfig, *, online: bool = True
) -> tuple[Gait, Reward] | None:
    """The gait at ``path`` and the reward it was searched for, or None (no file, a file that
    does not load, no reward): a search's output file, which it replaces then."""
    if not path.is_file():
        return None
    try:
        gait = load_gait(path, config, online=online)
        stored = None if gait.reward is None else reward_from_dict(gait.reward, str(path))
    except HsagaitError:
        return None
    return None if stored is None else (gait, stored)


def searched_gait(path: Path, config: RobotConfig) -> tuple[Pairs, Reward] | None:
    """The pairs and reward of the searched gait at ``path`` for this robot's legs, or None
    (no file, a file that does not load, raw steps, no reward, other legs)."""
    found = gait_with_reward(path, config, online=False)
    if found is None:
        return None
    gait, stored = found
    if gait.legs is None or set(gait.legs) != set(config.legs):
        return None
    return dict(gait.legs), stored


def folder_hints(config: RobotConfig, reward: Reward, out: Path) -> tuple[Hint, ...]:
    """The hints for a search for ``reward`` writing ``out`` (at most ``MAX_HINTS``, no gait
    twice): every searched gait in ``out``'s folder for ``reward``, then for each mirror image
    every gait there whose reward is that image of ``reward``, seen through the image; each
    time ``out`` first, then the file named after the reward's preset, then the others by
    name. A folder that gives none (a fresh one) gives the shipped library's instead."""
    hints: list[Hint] = []
    loaded: dict[Path, tuple[Pairs, Reward] | None] = {}

    def searched(path: Path) -> tuple[Pairs, Reward] | None:
        """:func:`searched_gait`, each file read once (every image looks at the folder)."""
        if path not in loaded:
            loaded[path] = searched_gait(path, config)
        return loaded[path]

    def add(path: Path, wanted: Reward, image: Symmetry | None) -> None:
        if len(hints) >= MAX_HINTS:
            return  # full: the files left need not be read
        found = searched(path)
        if found is None or not found[1].same_as(wanted):
            return
        pairs = found[0] if image is None else image_pairs(found[0], image)
        if all(h.pairs != pairs for h in hints):
            hints.append(Hint(pairs, path, None if image is None else image.name))

    folder = out.parent
    others = (
        sorted(p for p in folder.glob("*.yaml") if p.name != out.name) if folder.is_dir() else []
    )

    def in_turn(wanted: Reward) -> list[Path]:
        """``out``, the file named after ``wanted``'s preset, the others by name."""
        named = [p for p in others if p.stem == _preset_name(wanted)]
        return [out, *named, *(p for p in others if p not in named)]

    for path in in_turn(reward):
        add(path, reward, None)
    for image in images(config):
        wanted = image_reward(reward, image)
        for path in in_turn(wanted):
            add(path, wanted, image)
    if not hints and not is_shipped(folder):
        return folder_hints(config, reward, shipped_folder() / out.name)
    return tuple(hints)


def _preset_name(reward: Reward) -> str | None:
    """The preset with these coefficients, if one has them."""
    return next((name for name in PRESETS if preset(name).same_as(reward)), None)
