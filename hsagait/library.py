"""Where gaits live: the shipped library (package data, read only) and the user's folder.

The library hsagait ships — the six presets, ``handcrafted.yaml`` and the ``*-robust*.yaml``
search hints — is package data in ``hsagait/data/gaits/``, found through
:mod:`importlib.resources`; nothing ever writes there. The user's gaits live in the config's
``files.gaits_dir`` (default ``./gaits``), file by file in front of the shipped library: a
gait that folder lacks is read from the library (:func:`locate`, :func:`library_files`,
:func:`listing`), and a shipped gait that a command would change is first copied into it
(:func:`user_copy`), so the same name then means the user's copy. A folder other than the
user's is read as it is.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from hsagait.config import RobotConfig
from hsagait.errors import GaitError
from hsagait.fileio import WRITE_WAIT, OutputLock, atomic_write_bytes, check_output_path
from hsagait.gait import gait_files, load_gait


def shipped_folder() -> Path:
    """The folder of the shipped library (inside the installed package)."""
    return Path(str(resources.files("hsagait") / "data" / "gaits"))


def shipped_gait(name: str) -> Path | None:
    """The shipped gait file ``<name>.yaml``, or None if the library has none of that name."""
    path = shipped_folder() / f"{name}.yaml"
    return path if path.is_file() else None


def is_shipped(path: Path) -> bool:
    """``path`` is in the shipped library (read only)."""
    return Path(path).resolve().is_relative_to(shipped_folder().resolve())


def user_folder(config: RobotConfig) -> Path:
    """The user's gait folder (config ``files.gaits_dir``)."""
    return config.files.gaits_dir


def is_user_folder(folder: Path, config: RobotConfig) -> bool:
    """``folder`` is the user's gait folder (which falls back to the shipped library)."""
    return Path(folder).resolve() == user_folder(config).resolve()


@dataclass(frozen=True)
class Located:
    """A gait a command names: the file to read (``path``) and the user's file of that name
    (``user``: the same file, unless ``path`` is the shipped library's)."""

    path: Path
    user: Path
    # The shipped gait because the user's file was missing (not part of what is named).
    fallback: bool = field(default=False, compare=False)

    @property
    def shipped(self) -> bool:
        return self.path != self.user

    def note(self) -> str:
        """The line a command says when it reads a shipped gait."""
        return f"{self.user}: not there; using the shipped gait {self.path}"


def locate(path: Path, config: RobotConfig) -> Located:
    """The gait ``path`` names: the file itself if it exists; a bare name (``handcrafted``)
    is the user's folder's ``<name>.yaml``; a file of the user's folder that is missing
    (``gaits/handcrafted.yaml`` in a fresh folder) is the shipped gait of that name, if the
    library has one. A shipped file named by its path stays itself, its user copy named in
    the user's folder. Anything else is returned as given (the loader says what is wrong)."""
    path = Path(path)
    folder = user_folder(config)
    if is_shipped(path):
        return Located(path, folder / path.name)
    if path.is_file():
        return Located(path, path)
    if len(path.parts) == 1 and not path.suffix:
        named = folder / f"{path}.yaml"
    elif is_user_folder(path.parent, config):
        named = path
    else:
        return Located(path, path)
    shipped = shipped_folder() / named.name
    if named.is_file() or not shipped.is_file():
        return Located(named, named)
    return Located(shipped, named, fallback=True)


def user_copy(found: Located, config: RobotConfig) -> tuple[Path, str | None]:
    """The file a command that changes ``found`` writes: the user's own, or, for a shipped
    gait, its copy in the user's folder, made now (the folder too, if missing); with the
    line that says so (None: no copy). A user's file of that name is never overwritten."""
    if not found.shipped:
        return found.path, None
    target = found.user
    label = f"{target} (a copy of the shipped gait {found.path})"
    taken = GaitError(
        f"{found.path}: the shipped library is read only, and its copy {target} exists "
        "already: name that one (or move it away to start again from the shipped gait)"
    )
    if target.exists():
        return _made_meanwhile(found, config, taken)
    made = check_output_path(target, label, GaitError, history=False)
    with OutputLock.acquire(target, label, GaitError, wait=WRITE_WAIT):
        if target.exists():  # made meanwhile by another command
            return _made_meanwhile(found, config, taken)
        try:
            atomic_write_bytes(target, found.path.read_bytes())
        except OSError as exc:
            raise GaitError(f"{label}: cannot write ({exc.strerror or exc})") from None
    created = "" if made is None else f" (folder {made} created)"
    return target, f"{target}: copied from the shipped library{created}; written there"


def _made_meanwhile(
    found: Located, config: RobotConfig, taken: GaitError
) -> tuple[Path, str | None]:
    """The copy another command made since ``found`` was located (two plays of a fresh
    folder's gait at once): used when it still plays the shipped steps; else ``taken``."""
    if not found.fallback:
        raise taken
    try:
        same = load_gait(found.user, config, online=False).same_motion(
            load_gait(found.path, config, online=False)
        )
    except GaitError:
        same = False
    if not same:
        raise taken
    return found.user, f"{found.user}: copied from the shipped library by another command meanwhile"


def take(found: Located, config: RobotConfig, *, write: bool) -> tuple[Path, list[str]]:
    """The file a command reads (``write`` False) or changes: ``found``'s, or for a shipped
    gait to change, its copy made now (:func:`user_copy`); with the line that names a shipped
    gait (none for the user's own)."""
    if not found.shipped:
        return found.path, []
    if not write:
        return found.path, [found.note()]
    path, line = user_copy(found, config)
    return path, [] if line is None else [line]


def library_files(
    folder: Path, config: RobotConfig, names: Iterable[str]
) -> tuple[dict[str, Path], str | None]:
    """The file of each named gait: in ``folder``; for the user's folder, the shipped gait
    where the folder lacks one (and the library has it). With the line saying which came
    from the library (None: none did)."""
    folder = Path(folder)
    found: dict[str, Path] = {}
    shipped: list[str] = []
    fallback = is_user_folder(folder, config)
    for name in names:
        path = folder / f"{name}.yaml"
        library = shipped_gait(name) if fallback and not path.is_file() else None
        found[name] = path if library is None else library
        if library is not None:
            shipped.append(name)
    if not shipped:
        return found, None
    which = "all" if len(shipped) == len(found) else ", ".join(shipped)
    return found, f"{folder} lacks {which}: using the shipped library's ({shipped_folder()})"


def listing(folder: Path, config: RobotConfig) -> tuple[list[Path], str | None]:
    """The gait files ``hsagait gaits`` lists: ``folder``'s; for the user's gaits folder (which
    may not exist yet), then the shipped gaits it lacks, with the line saying so."""
    if not is_user_folder(folder, config):
        return gait_files(folder), None
    own = gait_files(folder) if Path(folder).exists() else []
    left = {p.stem for p in own}
    shipped = [p for p in gait_files(shipped_folder()) if p.stem not in left]
    if not shipped:
        return own, None
    where = f"the shipped library's ({shipped_folder()}), which {folder} lacks"
    if not own:
        return shipped, f"{folder} holds no gait yet: listing {where}"
    line = f"{folder} holds {len(own)} gait(s), listed first; the {len(shipped)} after them are"
    return [*own, *shipped], f"{line} {where}"
