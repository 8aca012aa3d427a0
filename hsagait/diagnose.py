"""Where a sudden change points: the simulator's map of single faults (issue 32).

When gaits changed suddenly within a command (hsagait/damage.py), the simulated robot of the
same config (the simulator's seed when the robot is simulated, else the config's) plays each
of the command's gaits healthy and with each candidate fault: every servo limp (a dead servo
that held neutral moves the same way) and every leg at 40 % of its strength. The fault whose
predicted change of every gait the command played, changed or not, best matches the measured
ones (in the measured per-cycle spread over the command's cycles, at least a tenth of each
gait's motion: the map is a model), a weak leg's change scaled by its best severity (the
robot's leg may be weaker or stronger than the map's), is the suspect,
if it explains the data clearly better than no fault and than the next best; otherwise the
data cannot tell (one gait says little: several faults slow a turn alike). On a real robot
the map is the simulator's, so the suspect is a hint.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from hsagait.config import RobotConfig, SimFault
from hsagait.config.sim import LegName
from hsagait.damage import Change
from hsagait.errors import GaitError
from hsagait.evaluate import evaluate
from hsagait.factory import make_sim_rig
from hsagait.gait import Gait, Pair, load_gait
from hsagait.reward import reward_from_dict
from hsagait.search.evaluator import RigEvaluator
from hsagait.search.methods import MODEL, run_method
from hsagait.search.settings import SearchSettings

Pairs = dict[str, Pair]

WEAK = 0.4  # the strength of a weakened leg in the map
MAP_CYCLES = 6  # cycles each gait plays per fault (after one warm-up cycle)
CLEARLY = 0.5  # the suspect's misfit is at most this fraction of the next best's and no fault's
FLOOR = 0.1  # of a gait's motion: the smallest spread a misfit is judged in (the map's error)
SEVERITY = (0.0, 2.0)  # how much weaker or stronger than the map's weak leg the robot's may be


def candidates() -> list[SimFault]:
    """The single faults the map tries: 16 limp servos, 4 weak legs."""
    legs: tuple[LegName, ...] = ("A", "B", "C", "D")
    servos = [SimFault(kind="limp", servo=f"{leg}{i}") for leg in legs for i in range(4)]
    return [*servos, *(SimFault(kind="weak", leg=leg, strength=WEAK) for leg in legs)]


def describe(fault: SimFault) -> str:
    if fault.kind == "weak":
        return f"leg {fault.leg} (weaker)"
    return f"servo {fault.servo} (dead or limp)"


@dataclass(frozen=True)
class Suspect:
    """The fault that best explains the changes, its misfit, and those of no fault and of the
    next best candidate."""

    fault: SimFault
    misfit: float
    healthy: float
    runner_up: float

    @property
    def clear(self) -> bool:
        return self.misfit <= CLEARLY * min(self.healthy, self.runner_up)

    def text(self) -> str:
        return describe(self.fault)


def _velocity(config: RobotConfig, gait: Gait, faults: Sequence[SimFault]) -> np.ndarray:
    rig = make_sim_rig(config.with_sim(faults=tuple(faults)))
    delay = gait.step_delay or config.step_delay
    evaluate(rig, gait, 1, delay)
    return np.array(evaluate(rig, gait, MAP_CYCLES, delay).per_cycle)


def suspect(config: RobotConfig, changes: Sequence[Change], seed: int | None) -> Suspect | None:
    """The single fault of the map that best explains ``changes`` (every gait the command
    played, with its change); None without a sudden change among them."""
    if not any(c.sudden for c in changes):
        return None
    sim = config.with_robot("sim").with_sim(
        pose="truth", noise=0.0, seed=config.sim.seed if seed is None else seed
    )
    gaits = [load_gait(c.path, sim, online=False) for c in changes]
    measured = np.array([np.subtract(c.now, c.before) for c in changes])
    spread = np.array(
        [
            np.maximum(
                np.array(c.spread) / np.sqrt(c.cycles),
                FLOOR * np.array(c.motion),
            )
            for c in changes
        ]
    )
    healthy = np.array([_velocity(sim, g, ()) for g in gaits])

    target = (measured / spread).ravel()

    def misfit(predicted: np.ndarray, graded: bool = False) -> float:
        p = (predicted / spread).ravel()
        scale = 1.0
        if graded and np.dot(p, p) > 0:
            scale = min(max(float(np.dot(target, p) / np.dot(p, p)), SEVERITY[0]), SEVERITY[1])
        return float(np.sum((target - scale * p) ** 2))

    scored = []
    for fault in candidates():
        predicted = np.array([_velocity(sim, g, (fault,)) for g in gaits]) - healthy
        scored.append((misfit(predicted, graded=fault.kind == "weak"), fault))
    scored.sort(key=lambda s: s[0])
    (best, fault), (second, _) = scored[0], scored[1]
    return Suspect(fault, best, misfit(np.zeros_like(measured)), second)


def map_gait(config: RobotConfig, gait: Gait, fault: SimFault) -> Pairs:
    """What the simulator says a damaged robot should walk: the default search (one round,
    the paper's robot time, from ``gait``) on the simulator's nominal robot (no robot-to-robot
    variation: not the lab's robot, the model's) with ``fault``: the first hint of the
    maintain command's recovery from damage, as Intelligent Trial and Error's map of gaits is."""
    if gait.legs is None or gait.reward is None:
        raise GaitError(f"{gait.name}: not a searched gait; the map searches from one")
    reward = reward_from_dict(gait.reward, gait.name)
    sim = config.with_robot("sim").with_sim(pose="truth", variation=0.0, faults=(fault,))
    settings = SearchSettings.defaults(
        sim, reward, start=dict(gait.legs), step_delay=gait.step_delay, method=MODEL
    )
    rig = make_sim_rig(sim)
    cycles = sim.search.cycles_rotation if reward.rotation else sim.search.cycles_translation
    evaluator = RigEvaluator(
        rig,
        reward,
        cycles=cycles,
        step_delay=gait.step_delay or sim.step_delay,
        settle_time=sim.search.settle_time,
    )
    return dict(run_method(settings, evaluator).pairs)
