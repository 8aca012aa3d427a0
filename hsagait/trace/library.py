"""The six-gait library the tracer drives with: gaits/<name>.yaml for each body-axis gait (in
the user's gaits folder, the shipped library's where it lacks one: :mod:`hsagait.library`)."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from hsagait.adapt import InUse, LibraryNotes, Recorder, in_use, notes_for
from hsagait.config import AdaptConfig, RobotConfig
from hsagait.errors import TraceError, command_line
from hsagait.gait import Gait, load_gait
from hsagait.library import library_files

# Gait name -> (body axis index 0 x / 1 y / 2 theta, sign of motion along it).
GAIT_AXES: dict[str, tuple[int, int]] = {
    "forward": (0, 1),
    "backward": (0, -1),
    "left": (1, 1),
    "right": (1, -1),
    "turn-left": (2, 1),
    "turn-right": (2, -1),
}
GAIT_NAMES = tuple(GAIT_AXES)
AXIS_NAMES = ("x", "y", "theta")


def gait_for(axis: int, sign: int) -> str:
    """The library gait that moves along body ``axis`` in direction ``sign``."""
    for name, (a, s) in GAIT_AXES.items():
        if a == axis and s == sign:
            return name
    raise TraceError(f"no gait for axis {axis} sign {sign}")


@dataclass(frozen=True)
class GaitLibrary:
    """Loaded library gaits by name, with the step delay each is played at.

    With ``adapt`` (a library loaded ``online``), :meth:`velocity` is each gait's online
    estimate once it has ``adapt.min_cycles`` cycles, and ``recorder`` collects what every
    trace session plays, to fold into the gait files when the session ends
    (:mod:`hsagait.adapt`); without, the measured velocities alone. ``files``: each gait's
    file where it is not ``folder``'s (the shipped library's), ``source`` the line saying so."""

    folder: Path
    gaits: dict[str, Gait]
    step_delay: dict[str, float]
    adapt: AdaptConfig | None = None
    recorder: Recorder | None = None
    files: dict[str, Path] = field(default_factory=dict)
    source: str | None = None

    def __getitem__(self, name: str) -> Gait:
        if name not in self.gaits:
            raise missing_gait(self.folder, name)
        return self.gaits[name]

    def path(self, name: str) -> Path:
        return self.files.get(name, self.folder / f"{name}.yaml")

    def delay(self, name: str) -> float:
        self[name]
        return self.step_delay[name]

    def velocity(self, name: str) -> InUse | None:
        """The velocity per cycle to plan and predict with: the steady online estimate when
        it has enough cycles (and the library was loaded ``online``), else the measured one."""
        gait = self[name]
        if self.adapt is not None:
            return in_use(gait, self.adapt)
        v = gait.velocity
        return None if v is None else InUse(v.mean, v.std, False)

    def rate(self, name: str) -> float | None:
        """Mean motion per cycle along the gait's own axis (signed, :meth:`velocity`), or None."""
        v = self.velocity(name)
        if v is None:
            return None
        axis, _ = GAIT_AXES[name]
        return v.mean[axis]

    def notes(self, config: RobotConfig) -> LibraryNotes:
        """Which gaits come from the shipped library, which use online velocities and which
        have drifted (the last two empty without ``adapt``)."""
        notes = LibraryNotes()
        if self.adapt is not None:
            notes = notes_for(((n, self.path(n), g) for n, g in self.gaits.items()), config)
        if self.source is not None:
            notes.sources.append(self.source)
        return notes


class MissingGait(TraceError):
    """A library gait file is missing; ``name`` is the gait (= the search preset that makes it)."""

    def __init__(self, message: str, name: str) -> None:
        super().__init__(message)
        self.name = name


def missing_gait(folder: Path, name: str) -> MissingGait:
    return MissingGait(
        f"gait '{name}' is missing from the library: {Path(folder) / (name + '.yaml')} not "
        f"found (search reward preset '{name}' to make it)",
        name,
    )


def _motion(axis: int, sign: int) -> str:
    return f"{'+' if sign > 0 else '-'}{AXIS_NAMES[axis]}"


def check_role(name: str, path: Path, gait: Gait, body_length: float) -> None:
    """Refuse a gait file that cannot be the library gait ``name`` (say, a forward gait copied
    to turn-left.yaml): its stored reward is another library preset, or its stored velocity
    moves the wrong way along the role's axis, or mostly along another axis (translations
    compared in metres; a turn's radians against body lengths, the reward's units)."""
    axis, sign = GAIT_AXES[name]
    preset = (gait.reward or {}).get("preset")
    if isinstance(preset, str) and preset in GAIT_AXES and preset != name:
        raise TraceError(
            f"{path}: searched for reward '{preset}', so it is a '{preset}' gait, not "
            f"'{name}'; put the {name} gait in {path.name} (search reward preset '{name}' "
            "makes one)"
        )
    if gait.velocity is None:
        return
    mean = gait.velocity.mean
    along = mean[axis] * sign
    units = ("m", "m", "rad")
    if along <= 0:
        raise TraceError(
            f"{path}: its stored velocity moves {mean[axis]:+.4f} {units[axis]}/cycle along "
            f"{AXIS_NAMES[axis]}; a '{name}' gait must move {_motion(axis, sign)}: re-measure it "
            f"({command_line('measure', path)}) or re-learn it (search reward preset '{name}')"
        )
    if preset == name:
        return  # searched for this role: a weak gait is still the best found for it
    if axis == 2:
        scaled = (abs(mean[0]) / body_length, abs(mean[1]) / body_length, abs(mean[2]))
    else:
        scaled = (abs(mean[0]), abs(mean[1]), 0.0)
    other = max((a for a in range(3) if a != axis), key=lambda a: scaled[a])
    if scaled[other] > scaled[axis]:
        raise TraceError(
            f"{path}: its stored velocity moves mostly along {AXIS_NAMES[other]} "
            f"({mean[other]:+.4f} {units[other]}/cycle against {mean[axis]:+.4f} "
            f"{units[axis]}/cycle along {AXIS_NAMES[axis]}); a '{name}' gait moves "
            f"{_motion(axis, sign)}: put the right gait in {path.name}"
        )


def load_library(
    folder: Path,
    config: RobotConfig,
    names: Iterable[str] = GAIT_NAMES,
    *,
    online: bool = False,
) -> GaitLibrary:
    """Load the named library gaits from ``folder`` (the user's gaits folder: the shipped
    library's where it lacks one); a missing one is a :class:`MissingGait`, and one that
    cannot be its role (:func:`check_role`) a :class:`TraceError` naming it.

    ``online``: read the gaits' online velocity estimates, use them once they have enough
    cycles, and fold every trace's samples back into the files (the commands do; without,
    the files' online sections are neither read nor written)."""
    folder = Path(folder)
    gaits: dict[str, Gait] = {}
    delays: dict[str, float] = {}
    names = tuple(names)
    for name in names:
        if name not in GAIT_AXES:
            raise TraceError(f"'{name}' is not a library gait; library gaits: {GAIT_NAMES}")
    files, source = library_files(folder, config, names)
    for name, path in files.items():
        if not path.is_file():
            raise missing_gait(folder, name)
        gait = load_gait(path, config, online=online)
        check_role(name, path, gait, config.body_length)
        gaits[name] = gait
        delays[name] = gait.step_delay or config.step_delay
    return GaitLibrary(
        folder=folder,
        gaits=gaits,
        step_delay=delays,
        adapt=config.adapt if online else None,
        recorder=Recorder(config) if online else None,
        files={n: p for n, p in files.items() if p != folder / f"{n}.yaml"},
        source=source,
    )
