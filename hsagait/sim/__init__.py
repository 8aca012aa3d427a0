"""The simulated HSABot on MuJoCo: ``make_sim_rig(config)`` builds its rig.

See docs/simulator.md for the model, its parameters and measured plausibility figures.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from hsagait.config import RobotConfig
    from hsagait.rig import Rig


def make_sim_rig(config: RobotConfig) -> Rig:
    """A rig on a fresh simulated robot at the workspace centre, heading 0, legs neutral.

    ``rig.poses`` and ``rig.truth`` are the ground-truth pose; ``rig.recenter(reset_heading=False)``
    carries the robot back to the workspace centre and lets it settle; ``rig.extras['world']``
    is the :class:`~hsagait.sim.world.SimWorld` (model, data, params) for tests and tools.
    """
    from hsagait.rig import Rig
    from hsagait.sim.robot import GroundTruthPoses, SimClock, SimRobot
    from hsagait.sim.world import SimWorld

    world = SimWorld(config)
    truth = GroundTruthPoses(world)
    return Rig(
        robot=SimRobot(world),
        poses=truth,
        clock=SimClock(world),
        kind="sim",
        config=config,
        recenter=world.recenter,
        truth=truth,
        extras={"world": world},
    )
