"""Faults of the simulated robot: what each ``sim.faults`` entry (or one injected at run time,
:meth:`hsagait.sim.world.SimWorld.inject`) does to the servo commands and the legs.

- ``dead``: the servo holds the angle it had when it died (the state commanded then; from the
  start, neutral) and ignores every command.
- ``limp``: the servo is unpowered: its horn turns freely against its HSA's twist (the
  datasheet model); in the lag model its HSA rests at its neutral shape.
- ``stuck``: the servo sits at ``state`` whatever it is commanded.
- ``weak``: each HSA of ``leg`` has ``strength`` of its stroke (a leg losing strength much
  faster than wear: ``sim.wear_rate`` changes the same parameters slowly).
- ``torn``: the servo's HSA keeps ``TORN_STIFFNESS`` of its stiffness and its stroke does
  nothing (its leg stands on three HSAs); in the lag model its stroke is lost and the leg's
  stiffness drops by its quarter.

A servo is named by leg and actuator, ``A0``-``D3`` (actuators 0 front-left, 1 front-right,
2 back-right, 3 back-left, as everywhere in hsagait/sim).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from hsagait.config import SimFault

LEGS = "ABCD"
TORN_STIFFNESS = 0.05  # of the HSA's stiffness: a torn HSA still holds its pieces together


def servo_at(name: str) -> tuple[int, int]:
    """``A0``-``D3`` -> (leg, actuator) indices."""
    return LEGS.index(name[0]), int(name[1])


@dataclass(frozen=True)
class FaultEffects:
    """Per actuator (4 legs x 4): the state a servo is held at (NaN: it follows its command),
    whether it is limp, and multipliers of its HSA's stroke and stiffness."""

    held: np.ndarray
    limp: np.ndarray
    strength: np.ndarray
    stiffness: np.ndarray

    @classmethod
    def of(cls, faults: Sequence[SimFault], states: np.ndarray) -> FaultEffects:
        """The effects of ``faults`` on a robot whose servos are commanded ``states`` (4, 4)
        now (a servo that dies holds its state)."""
        held = np.full((len(LEGS), 4), np.nan)
        limp = np.zeros((len(LEGS), 4), dtype=bool)
        strength = np.ones((len(LEGS), 4))
        stiffness = np.ones((len(LEGS), 4))
        for fault in faults:
            if fault.kind == "weak":
                assert fault.leg is not None and fault.strength is not None
                strength[LEGS.index(fault.leg)] *= fault.strength
                continue
            assert fault.servo is not None
            leg, i = servo_at(fault.servo)
            if fault.kind == "dead":
                held[leg, i] = states[leg, i]
            elif fault.kind == "stuck":
                assert fault.state is not None
                held[leg, i] = fault.state
            elif fault.kind == "limp":
                limp[leg, i] = True
            else:  # torn
                strength[leg, i] = 0.0
                stiffness[leg, i] = TORN_STIFFNESS
        return cls(held, limp, strength, stiffness)

    @property
    def any(self) -> bool:
        return bool(
            np.any(~np.isnan(self.held))
            or np.any(self.limp)
            or np.any(self.strength != 1.0)
            or np.any(self.stiffness != 1.0)
        )

    def commands(self, grid: np.ndarray) -> np.ndarray:
        """The states the servos reach when ``grid`` (4, 4) is commanded: dead and stuck
        servos at their held state."""
        return np.where(np.isnan(self.held), grid, self.held)
