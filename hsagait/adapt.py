"""Online gait velocities: a running estimate of each gait's velocity from every run of it,
drift detection against the measured velocity, and the one function that writes the
estimate into the gait file (docs/adaptation.md).

**The estimator** is an exponentially weighted mean and spread per axis whose forgetting is
counted in the gait's own cycles: a sample's weight halves after every ``adapt.half_life``
further cycles of that gait. Wear comes from walking, not from the calendar, so a robot left
on the shelf keeps its estimates; a gait that walks a lot forgets fast. (This is the
steady-state form of a Kalman filter for a random-walk velocity; the half-life is the one
number it needs, where the filter needs process and measurement noise nobody knows for a
wearing leg.)

**Samples** are body-frame displacements per cycle between two pose readings with only
that gait played in between: one cycle (the predictive tracer reads a pose after every
cycle) or a run of ``n`` cycles (measure, play, open loop, the threshold tracer), divided by
``n``. The first cycle after another gait (or after standing) moves differently from the
cycles that follow it (the feet start from where the previous gait left them; the figures
are in docs/adaptation.md), and the measured velocity is a steady one (back-to-back runs of
the gait), so a cycle counts only when it *continues* the gait: a run of ``n`` cycles that
starts after another gait weighs ``n - 1`` (a single cycle after a switch nothing), one
that continues it ``n``. Forgetting still counts every cycle walked.

**The spread** is per cycle: a run of ``n`` cycles averages ``n`` cycles, so its squared
deviation is scaled by ``n`` (West's weighted update, exact for runs of one length and close
for mixed ones); the estimate's standard error is ``std / sqrt(weight)``.

**Drift**: the online mean has left the measured band when, on some axis, it is more than
``adapt.drift_sigmas`` combined deviations from the measured mean (the measured run-to-run
spread, the online standard error, the measured mean's sampling error judged by the gait's
per-cycle spread in use and ``adapt.drift_context`` of its motion, added in quadrature;
skipped without a measured spread), or when the gait's motion along its own axis changed by
more than ``adapt.drift_relative`` of its measured value (the change is signed by the measured
motion: -30 % is a gait that now moves 30 % less its own way). Neither is judged before
the estimate has ``adapt.min_cycles`` cycles, the point from which commands also use it in
place of the measured velocity.

The estimate lives in the gait file's ``online:`` section (docs/file-formats.md); only
:func:`update_online` writes it, a read-modify-write of that one section (atomic, the
searched fields untouched, no ``.history/`` copy: the estimate changes after every run and
must not push the searched versions out of the history).
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Protocol

from hsagait.config import AdaptConfig, RobotConfig
from hsagait.damage import Change, command_change, motion_scale
from hsagait.errors import GaitError, HsagaitError, command_line
from hsagait.fileio import (
    WRITE_WAIT,
    OutputLock,
    atomic_write_text,
    load_yaml_text,
    set_yaml_key,
)
from hsagait.gait import Estimate, Gait, OnlineVelocity, Velocity, parse_gait
from hsagait.library import is_shipped, locate, user_copy

Triple = tuple[float, float, float]
AXIS_NAMES = ("x", "y", "theta")
MEASURED_RUN = 10  # cycles per run of `hsagait measure` (its default)


def now() -> datetime:
    return datetime.now(timezone.utc)


@dataclass(frozen=True)
class Sample:
    """``cycles`` cycles of one gait: the body-frame displacement per cycle, whether the run
    started after another gait (``fresh``: its first cycle does not count) and when."""

    per_cycle: Triple
    cycles: int
    fresh: bool
    at: datetime

    @property
    def steady(self) -> int:
        """The cycles that count: all but a fresh run's first."""
        return self.cycles - 1 if self.fresh else self.cycles


def _fold_one(
    estimate: Estimate | None, samples: Iterable[Sample], keep: float, first_counts: bool
) -> Estimate | None:
    """One estimate with ``samples`` folded in (``first_counts``: a fresh run's first cycle
    counts too, the interleaved estimate)."""
    if estimate is None:
        mean: list[float] | None = None
        ss = [0.0, 0.0, 0.0]
        weight, cycles, spread_known = 0.0, 0, False
    else:
        mean = list(estimate.mean)
        ss = [s * s * estimate.weight for s in estimate.std or (0.0, 0.0, 0.0)]
        weight, cycles = estimate.weight, estimate.cycles
        spread_known = estimate.std is not None
    for sample in samples:
        decay = keep**sample.cycles
        weight *= decay
        ss = [s * decay for s in ss]
        w = sample.cycles if first_counts else sample.steady
        if w <= 0:
            continue
        d = sample.per_cycle
        if mean is None:
            mean = list(d)
        else:
            new_weight = weight + w
            for a in range(3):
                delta = d[a] - mean[a]
                mean[a] += w / new_weight * delta
                ss[a] += sample.cycles * w * delta * (d[a] - mean[a])
            spread_known = True
        weight += w
        cycles += w
    if mean is None:
        return None
    weight = max(weight, 1e-9)
    spread = (
        (
            math.sqrt(max(ss[0], 0.0) / weight),
            math.sqrt(max(ss[1], 0.0) / weight),
            math.sqrt(max(ss[2], 0.0) / weight),
        )
        if spread_known
        else None
    )
    return Estimate((mean[0], mean[1], mean[2]), spread, cycles, weight)


def fold(
    online: OnlineVelocity | None,
    samples: Sequence[Sample],
    half_life: float,
    when: datetime | None = None,
) -> OnlineVelocity | None:
    """``online`` with ``samples`` folded in, in order (None while nothing was folded)."""
    if not samples:
        return online
    keep = 0.5 ** (1.0 / half_life)
    steady = _fold_one(online.steady if online else None, samples, keep, False)
    interleaved = _fold_one(online.interleaved if online else None, samples, keep, True)
    if interleaved is None:
        return online
    times = [s.at for s in samples]
    first = min(times) if online is None else min(online.first, *times)
    last = max(times) if online is None else max(online.last, *times)
    return OnlineVelocity(steady, interleaved, first, last, when or now())


class Run(Protocol):
    """One run of a gait as a measurement reports it (``evaluate.Measurement`` is one; this
    module sits below evaluate and cannot import it)."""

    @property
    def per_cycle(self) -> Triple: ...

    @property
    def cycles(self) -> int: ...


def back_to_back(runs: Iterable[Run], at: datetime) -> list[Sample]:
    """Samples of back-to-back runs of one gait (a measurement's): only the first started
    after another gait or standing."""
    return [Sample(r.per_cycle, r.cycles, k == 0, at) for k, r in enumerate(runs)]


def estimate_from(
    runs: Iterable[Run], half_life: float, when: datetime | None = None
) -> OnlineVelocity | None:
    """A new estimate from back-to-back runs of one gait, the first after another gait (the
    search's final measurement)."""
    at = when or now()
    return fold(None, back_to_back(runs, at), half_life, at)


# -- which velocity commands use -----------------------------------------------------------


@dataclass(frozen=True)
class InUse:
    """The velocity per cycle a command uses for a gait: the online estimate once it has
    ``adapt.min_cycles`` cycles, else the measured one. ``std`` means what the measured
    spread means, whichever it comes from: the spread of the per-cycle velocity of runs as
    long as the measured ones (an online estimate's per-cycle spread over the square root of
    ``velocity.cycles``; ``MEASURED_RUN`` cycles without a measured velocity)."""

    mean: Triple
    std: Triple | None
    online: bool
    cycles: int = 0  # the online estimate's cycles (0: measured)

    def describe(self) -> str:
        if not self.online:
            return "measured"
        return f"online ({self.cycles} cycles)"


def in_use(gait: Gait, settings: AdaptConfig) -> InUse | None:
    """The velocity to use for ``gait``: its steady online estimate once it has
    ``settings.min_cycles`` cycles, else the measured one, else None. (Not the interleaved
    estimate, even for the predictive tracer that switches gait every cycle: the tracer
    learns each gait's velocity as it goes, and started from the interleaved means it traced
    worse on the simulator, docs/adaptation.md.)"""
    steady = None if gait.online is None else gait.online.steady
    if steady is not None and steady.cycles >= settings.min_cycles:
        std = None
        if steady.std is not None:
            run = gait.velocity.cycles if gait.velocity is not None else MEASURED_RUN
            root = math.sqrt(max(run, 1))
            std = (steady.std[0] / root, steady.std[1] / root, steady.std[2] / root)
        return InUse(steady.mean, std, True, steady.cycles)
    v = gait.velocity
    if v is None:
        return None
    return InUse(v.mean, v.std, False)


# -- drift ---------------------------------------------------------------------------------


def primary_axis(gait: Gait, body_length: float) -> int:
    """The axis a gait is for: its reward's largest signed coefficient (a: x, b: y, c: theta),
    else the axis its measured velocity moves most along (translations in body lengths)."""
    coefficients = (gait.reward or {}).get("coefficients")
    if isinstance(coefficients, dict):
        values = [coefficients.get(k, 0.0) for k in ("a", "b", "c")]
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
            sizes = [abs(float(v)) for v in values]
            if max(sizes) > 0:
                return sizes.index(max(sizes))
    source = gait.velocity.mean if gait.velocity is not None else None
    if source is None and gait.online is not None and gait.online.steady is not None:
        source = gait.online.steady.mean
    if source is None:
        return 0
    scaled = [abs(source[0]) / body_length, abs(source[1]) / body_length, abs(source[2])]
    return scaled.index(max(scaled))


@dataclass(frozen=True)
class Drift:
    """How far a velocity (the online estimate, or a re-measurement) has moved from the
    measured one: per-axis deviations in combined standard deviations (None without a
    measured spread) and the relative change along the gait's own axis."""

    axis: int
    reference: Triple
    reference_std: Triple | None
    now: Triple
    sigmas: tuple[float | None, float | None, float | None]
    relative: float | None
    limit_sigmas: float
    limit_relative: float
    cycles: int = 0  # cycles behind ``now`` (online), 0 for a measurement

    @property
    def by_sigma(self) -> list[int]:
        return [a for a, z in enumerate(self.sigmas) if z is not None and z > self.limit_sigmas]

    @property
    def by_relative(self) -> bool:
        return self.relative is not None and abs(self.relative) > self.limit_relative

    @property
    def flagged(self) -> bool:
        return bool(self.by_sigma) or self.by_relative

    def axis_text(self, a: int) -> str:
        scale, unit = (1000.0, "mm") if a < 2 else (1000.0, "mrad")
        ref = f"{scale * self.reference[a]:+.2f}"
        if self.reference_std is not None:
            ref += f" ± {scale * self.reference_std[a]:.2f}"
        notes = []
        if a == self.axis and self.relative is not None:
            notes.append(f"{100 * self.relative:+.0f} %")
        z = self.sigmas[a]
        if z is not None:
            notes.append(f"{z:.1f} σ")
        extra = f", {', '.join(notes)}" if notes else ""
        return f"{AXIS_NAMES[a]} {scale * self.now[a]:+.2f} {unit}/cycle (measured {ref}{extra})"

    def summary(self) -> str:
        """The axes that left the band (the gait's own axis first), for one line."""
        axes = sorted(set(self.by_sigma) | ({self.axis} if self.by_relative else set()))
        axes.sort(key=lambda a: a != self.axis)
        return "; ".join(self.axis_text(a) for a in axes)

    def short(self) -> str:
        """A table cell: which axes drifted and by how much."""
        parts = []
        if self.by_relative and self.relative is not None:
            parts.append(f"{AXIS_NAMES[self.axis]} {100 * self.relative:+.0f} %")
        for a in self.by_sigma:
            z = self.sigmas[a]
            if a != self.axis or not self.by_relative:
                parts.append(f"{AXIS_NAMES[a]} {z:.1f} σ")
        return ", ".join(parts)


def compare(
    reference: Velocity,
    now_mean: Triple,
    now_se: Triple | None,
    axis: int,
    settings: AdaptConfig,
    cycles: int = 0,
    in_use_std: Triple | None = None,
    context: float = 0.0,
    body_length: float = 0.15,
) -> Drift:
    """The drift of ``now_mean`` (standard error ``now_se``) from the measured ``reference``.

    ``in_use_std`` is the gait's per-cycle spread in use (the online estimate's): the
    reference mean's own sampling error is judged by it too, ``in_use_std / sqrt(cycles x
    repeats)`` of the measurement, since a few back-to-back runs on a quiet robot understate
    how much a gait varies in use (after other gaits, anywhere on the table). ``context`` is
    the fraction of the gait's motion by which its use differs from its clean measurement
    anyway (``adapt.drift_context``): the motion is the measured speed of a point half a
    ``body_length`` from the centre, per cycle, on x and y, and that over the half length on
    theta."""
    sigmas: list[float | None] = [None, None, None]
    if reference.std is not None:
        samples = max(1, reference.cycles * reference.repeats)
        motion = motion_scale(reference.mean, body_length)
        for a in range(3):
            se = 0.0 if now_se is None else now_se[a]
            sampling = 0.0 if in_use_std is None else in_use_std[a] / math.sqrt(samples)
            floor = context * motion[a]
            band = math.hypot(reference.std[a], se, sampling, floor)
            if band > 0:
                sigmas[a] = abs(now_mean[a] - reference.mean[a]) / band
    base = reference.mean[axis]
    # Signed by the measured motion: -30 % is a gait that now moves 30 % less its own way.
    relative = (now_mean[axis] - base) / base if base != 0 else None
    return Drift(
        axis=axis,
        reference=reference.mean,
        reference_std=reference.std,
        now=now_mean,
        sigmas=(sigmas[0], sigmas[1], sigmas[2]),
        relative=relative,
        limit_sigmas=settings.drift_sigmas,
        limit_relative=settings.drift_relative,
        cycles=cycles,
    )


def standard_error(estimate: Estimate) -> Triple | None:
    if estimate.std is None:
        return None
    root = math.sqrt(max(estimate.weight, 1e-9))
    return (estimate.std[0] / root, estimate.std[1] / root, estimate.std[2] / root)


def drift_of(gait: Gait, config: RobotConfig) -> Drift | None:
    """The steady online estimate's drift from the measured velocity; None when either is
    missing or the estimate has fewer than ``adapt.min_cycles`` cycles."""
    steady = None if gait.online is None else gait.online.steady
    measured = gait.velocity
    if steady is None or measured is None or steady.cycles < config.adapt.min_cycles:
        return None
    return compare(
        measured,
        steady.mean,
        standard_error(steady),
        primary_axis(gait, config.body_length),
        config.adapt,
        steady.cycles,
        steady.std,
        config.adapt.drift_context,
        config.body_length,
    )


def drift_line(label: str, path: Path, drift: Drift) -> str:
    """The one line a command prints for a drifted gait."""
    return (
        f"warning: gait {label} ({path}) has drifted from its measured velocity: "
        f"{drift.summary()}, online over {drift.cycles} cycles; re-learn it with "
        f"{command_line('maintain', path.parent)} or re-measure it with "
        f"{command_line('measure', path)}"
    )


# -- recording samples and writing them into the gait files --------------------------------


@dataclass(frozen=True)
class Saved:
    """One gait file's online estimate after a command: before and after, the cycles added,
    or why it could not be written (``problem``)."""

    path: Path
    name: str
    before: OnlineVelocity | None
    after: OnlineVelocity | None
    added: int  # steady cycles folded in
    walked: int  # cycles played
    problem: HsagaitError | None = None
    drift: Drift | None = None  # the drift after the update
    drifted_before: bool = False  # flagged before it (the command said so when it began)
    copied_from: Path | None = None  # the shipped gait copied to ``path`` first
    change: Change | None = None  # how the gait changed within this command (None: unjudged)

    @property
    def sudden(self) -> Change | None:
        """The gait's sudden change within this command (damage, not wear), if any."""
        return self.change if self.change is not None and self.change.sudden else None

    @property
    def newly_drifted(self) -> bool:
        """Drifted with this command's samples, not before (a line worth printing)."""
        return self.drift is not None and self.drift.flagged and not self.drifted_before


def update_online(
    path: Path,
    gait: Gait,
    samples: Sequence[Sample],
    config: RobotConfig,
    when: datetime | None = None,
    *,
    lock: bool = True,
) -> Saved:
    """Fold ``samples`` of ``gait`` into the online section of the gait file at ``path``.

    A read-modify-write of that one section, atomically, under the file's output lock (taken
    here unless ``lock`` is False: the caller holds it, as a search holds its output's; held
    by another command, it is waited for up to ``WRITE_WAIT`` s): the file is read again
    (another command may have updated the estimate meanwhile: its estimate is the one
    continued, so two runs ending at once are both kept), and nothing is written if the
    file no longer holds ``gait``'s steps (it was re-learned meanwhile) or cannot be read.
    Never raises for the file: the problem is returned, the run's samples are not worth
    losing the run for.

    A shipped gait (:mod:`hsagait.library`) is never written: its samples go to its copy in
    the user's gaits folder, made first if missing (``copied_from`` says so)."""
    path = Path(path)
    walked = sum(s.cycles for s in samples)
    added = sum(max(s.steady, 0) for s in samples)
    copied: Path | None = None

    def failed(problem: HsagaitError, before: OnlineVelocity | None = None) -> Saved:
        return Saved(path, gait.name, before, None, added, walked, problem, copied_from=copied)

    if is_shipped(path):
        found = locate(path, config)
        if found.user.exists():
            path = found.user
        else:
            try:
                path, _ = user_copy(found, config)
            except HsagaitError as exc:
                return failed(exc)
            copied = found.path
    try:
        held = (
            OutputLock.acquire(path, f"{path}", GaitError, wait=WRITE_WAIT)
            if lock
            else contextlib.nullcontext()
        )
        with held:
            try:
                text = path.read_text(encoding="utf-8")
            except (OSError, UnicodeDecodeError) as exc:
                return failed(GaitError(f"{path}: cannot read ({exc})"))
            try:
                data = load_yaml_text(text)
            except Exception as exc:  # yaml's errors; read_yaml's message names the line
                return failed(GaitError(f"{path}: not a readable gait file ({exc})"))
            current = parse_gait(data, config, str(path))
            if not current.same_motion(gait):
                return failed(
                    GaitError(
                        f"{path}: holds other steps than the gait that was played (re-learned "
                        "meanwhile?); its online estimate was left as it is"
                    ),
                    current.online,
                )
            after = fold(current.online, samples, config.adapt.half_life, when)
            if after is None or after == current.online:
                return Saved(
                    path, gait.name, current.online, current.online, 0, walked, copied_from=copied
                )
            try:
                updated = set_yaml_key(
                    text, "online", after.to_dict(), after=("velocity", "reward", "step_delay")
                )
                atomic_write_text(path, updated)
            except (OSError, ValueError) as exc:
                return failed(GaitError(f"{path}: cannot write ({exc})"), current.online)
    except HsagaitError as exc:
        return failed(exc)
    drift = drift_of(current.with_(online=after), config)
    before = drift_of(current, config)
    flagged = before is not None and before.flagged
    change = command_change(
        gait.name,
        path,
        None if current.online is None else current.online.steady,
        [(s.per_cycle, s.steady) for s in samples],
        config.adapt.damage,
        config.body_length,
    )
    return Saved(
        path, gait.name, current.online, after, added, walked, None, drift, flagged, copied, change
    )


class Recorder:
    """The samples of one command, by gait file; :meth:`save` folds them into the files.

    Every runner that plays a gait from a file calls :meth:`add` after each run it measured
    (the trace session after each pose reading, measure after each run, play once); the
    command (or the trace session on every exit path) calls :meth:`save`."""

    def __init__(self, config: RobotConfig, clock: Callable[[], datetime] = now) -> None:
        self.config = config
        self.clock = clock
        self._samples: dict[Path, list[Sample]] = {}
        self._gaits: dict[Path, Gait] = {}
        self.saved: list[Saved] = []

    def add(self, path: Path, gait: Gait, per_cycle: Triple, cycles: int, *, fresh: bool) -> None:
        if cycles < 1 or not all(math.isfinite(v) for v in per_cycle):
            return
        key = Path(path)
        self._gaits.setdefault(key, gait)
        self._samples.setdefault(key, []).append(Sample(per_cycle, cycles, fresh, self.clock()))

    @property
    def pending(self) -> dict[Path, list[Sample]]:
        return {p: list(s) for p, s in self._samples.items()}

    def save(self) -> list[Saved]:
        """Write every file's pending samples (each file on its own: one that fails does not
        stop the others); return what was written this time (also kept in ``saved``)."""
        out = []
        when = self.clock()
        for path, samples in self._samples.items():
            out.append(update_online(path, self._gaits[path], samples, self.config, when))
        self._samples.clear()
        self.saved.extend(out)
        return out


def saved_line(saved: Sequence[Saved]) -> str | None:
    """One line on what a command added to the online estimates (None: nothing)."""
    parts = []
    for s in saved:
        if s.problem is not None or s.after is None or s.walked == 0:
            continue
        steady = s.after.steady.cycles if s.after.steady is not None else 0
        parts.append(f"{s.name} +{s.added}/{s.walked} ({steady} steady in all)")
    if not parts:
        return None
    copies = [f"{s.name} to {s.path}" for s in saved if s.copied_from is not None]
    where = f" (shipped gaits copied first: {', '.join(copies)})" if copies else ""
    return "online velocities updated (steady/all cycles added): " + ", ".join(parts) + where


@dataclass
class LibraryNotes:
    """What a command says about the velocities it uses: which come from online estimates,
    which gaits drifted."""

    online: list[tuple[str, InUse]] = field(default_factory=list)
    drifted: list[tuple[str, Path, Drift]] = field(default_factory=list)
    measured: list[str] = field(default_factory=list)
    sources: list[str] = field(default_factory=list)  # gaits read from the shipped library

    def lines(self) -> list[str]:
        out = list(self.sources)
        if self.online:
            used = ", ".join(f"{name} ({use.cycles} cycles)" for name, use in self.online)
            rest = f"; measured for {', '.join(self.measured)}" if self.measured else ""
            out.append(f"using online velocities for {used}{rest}")
        out.extend(self.drift_lines())
        return out

    def drift_lines(self) -> list[str]:
        return [drift_line(name, path, d) for name, path, d in self.drifted]


def notes_for(gaits: Iterable[tuple[str, Path, Gait]], config: RobotConfig) -> LibraryNotes:
    notes = LibraryNotes()
    for name, path, gait in gaits:
        use = in_use(gait, config.adapt)
        if use is not None and use.online:
            notes.online.append((name, use))
        else:
            notes.measured.append(name)
        drift = drift_of(gait, config)
        if drift is not None and drift.flagged:
            notes.drifted.append((name, path, drift))
    return notes
