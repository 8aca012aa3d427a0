"""Telling damage from wear: a gait that changed suddenly within one command.

Wear is slow: a gait's online estimate (hsagait/adapt.py, half-life ``adapt.half_life``
cycles) follows it, and a run of the gait falls inside the estimate's spread. Damage (a dead
servo, a torn HSA, a leg losing strength) is sudden: the cycles of one command differ from
the estimate they continue by far more than its spread. The rule (``adapt.damage``): on some
axis the command's steady cycles (at least ``cycles`` of them) differ from the estimate
before it by more than ``sigmas`` combined deviations (the estimate's per-cycle spread over
the command's cycles and over the estimate's weight, in quadrature) **and** by more than
``relative`` of the gait's motion (the speed of a point half a body length from the centre,
per cycle; on theta that over the half length, as the drift band's context term). The first
keeps noise from ringing, the second keeps a real but small change (a wear step, a gait
played somewhere else on the table) from being called damage.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from hsagait.config import DamageConfig
from hsagait.gait import Estimate

Triple = tuple[float, float, float]
AXIS_NAMES = ("x", "y", "theta")
# The smallest per-cycle spread a change is judged in, of the gait's motion: runs of a
# deterministic simulated robot can repeat exactly (no spread at all).
SPREAD_FLOOR = 0.02
ALONG = 0.3  # of its motion: a gait moves along an axis at least this much (for percentages)


@dataclass(frozen=True)
class Change:
    """How one gait changed within a command: the estimate before (``before``, per cycle, and
    its per-cycle ``spread``), the command's mean over ``cycles`` steady cycles (``now``),
    per-axis combined deviations and the gait's motion on each axis's scale
    (:func:`motion_scale`); ``axes`` are those that broke the rule (none: no sudden
    change)."""

    name: str
    path: Path
    before: Triple
    spread: Triple
    now: Triple
    cycles: int
    sigmas: Triple
    motion: Triple
    axes: tuple[int, ...]  # the axes that broke the rule

    @property
    def sudden(self) -> bool:
        return bool(self.axes)

    @property
    def fractions(self) -> Triple:
        """The change on each axis as a fraction of the gait's motion (0 without motion)."""
        f = [
            abs(self.now[a] - self.before[a]) / m if m > 0 else 0.0
            for a, m in enumerate(self.motion)
        ]
        return (f[0], f[1], f[2])

    def summary(self) -> str:
        """``x +4.00 -> +2.00 mm/cycle (-50 %, 9.1 σ)`` for each axis that changed; the
        percentage (signed by the gait's motion: -50 % moves half as far its way) only on an
        axis the gait moves along."""
        parts = []
        for a in self.axes:
            unit = "mm" if a < 2 else "mrad"
            change = ""
            if self.before[a] != 0 and abs(self.before[a]) >= ALONG * self.motion[a]:
                change = f"{100 * (self.now[a] - self.before[a]) / self.before[a]:+.0f} %, "
            parts.append(
                f"{AXIS_NAMES[a]} {1000 * self.before[a]:+.2f} -> {1000 * self.now[a]:+.2f} "
                f"{unit}/cycle ({change}{self.sigmas[a]:.1f} σ)"
            )
        return "; ".join(parts)


def motion_scale(mean: Triple, body_length: float) -> Triple:
    """A gait's motion per cycle on each axis's scale: the speed of a point half a body length
    from the centre (m) on x and y, that over the half length (rad) on theta."""
    lever = body_length / 2
    motion = math.hypot(mean[0], mean[1]) + abs(mean[2]) * lever
    return (motion, motion, motion / lever)


def command_change(
    name: str,
    path: Path,
    before: Estimate | None,
    runs: Iterable[tuple[Triple, int]],
    settings: DamageConfig,
    body_length: float,
) -> Change | None:
    """How gait ``name``, whose estimate before the command was ``before``, changed given the
    command's ``runs`` (per-cycle displacement, steady cycles); None when it cannot be judged
    (too few cycles, no spread yet). ``.sudden`` says whether it broke the rule."""
    if before is None or before.std is None or before.cycles < settings.cycles:
        return None
    total = 0
    sums = [0.0, 0.0, 0.0]
    for per_cycle, steady in runs:
        if steady <= 0:
            continue
        total += steady
        for a in range(3):
            sums[a] += per_cycle[a] * steady
    if total < settings.cycles:
        return None
    now = (sums[0] / total, sums[1] / total, sums[2] / total)
    scale = motion_scale(before.mean, body_length)
    sigmas: list[float] = []
    for a in range(3):
        cycle_sd = max(before.std[a], SPREAD_FLOOR * scale[a])  # (a repeatable simulator)
        spread = cycle_sd * math.hypot(1 / math.sqrt(total), 1 / math.sqrt(before.weight))
        change = abs(now[a] - before.mean[a])
        sigmas.append(change / spread if spread > 0 else (math.inf if change > 0 else 0.0))
    found = Change(
        name, path, before.mean, before.std, now, total, (sigmas[0], sigmas[1], sigmas[2]),
        scale, (),
    )  # fmt: skip
    fractions = found.fractions
    axes = tuple(
        a for a in range(3) if sigmas[a] > settings.sigmas and fractions[a] > settings.relative
    )
    return dataclasses.replace(found, axes=axes)


def sudden_line(changes: Iterable[Change], where: str | None, relearn: str) -> str | None:
    """The one line a command prints when gaits changed suddenly (None: none did); ``where``
    is a clause on where the data points (hsagait/diagnose.py), ``relearn`` what to run (the
    CLI names the command)."""
    hit = [c for c in changes if c.sudden]
    if not hit:
        return None
    gaits = "; ".join(f"{c.name} {c.summary()}" for c in hit)
    clause = f"; {where}" if where else ""
    return (
        f"warning: the robot changed suddenly, not slowly (damage, not wear?): {gaits} within "
        f"this command{clause}; check the legs and servos (`hsagait servo`), then {relearn}"
    )
