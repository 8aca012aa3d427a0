"""The MuJoCo world: model, physics stepping, servo targets, noise, tether and cage.

One :class:`SimWorld` is one simulated robot in its cage. The robot, clock and pose source of
the sim rig are thin views on it. Physics advances in whole timesteps (10 ms with the datasheet
servo model, 4 ms with the lag model); the clock reports the time slept to, so deadlines that
are multiples of the timestep (k x 0.1 s) land exactly. The servo model (hsagait/sim/servo.py)
edits the model and turns servo states into actuator commands.
Everything random is drawn from generators seeded by ``sim.seed``: runs are bit-reproducible.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from importlib import resources
from pathlib import Path
from typing import Protocol

import mujoco
import numpy as np

from hsagait.config import RobotConfig, SimFault
from hsagait.sim import params as robot_params
from hsagait.sim import servo as servos
from hsagait.sim.faults import FaultEffects
from hsagait.sim.params import N_LEGS, RobotParams

LEG_BODIES = ("leg_A", "leg_B", "leg_C", "leg_D")
# Each leg's hip sits this far in from the body's corners (m).
HIP_INSET = (0.015, 0.015)
# Noise at scale 1: foot friction varies by a spatial field (table surface) and a slow random
# walk (dust, pad wear); the servos land with some jitter.
FRICTION_FIELD_SD = 0.15
FRICTION_DRIFT_SD = 0.10
FRICTION_DRIFT_TAU = 3.0  # s
SERVO_JITTER_SD = 0.02  # state units (lag model; the datasheet model's is servo.JITTER_SD)
# Tether: pull toward the cage centre, TETHER_PULL newtons at the wall, growing as distance^2.
TETHER_PULL = 0.15
# Relaxed (unpowered) servos: the HSAs hold their shape only elastically.
RELAXED_STIFFNESS = 0.2
# Physics is advanced in chunks of at most this long (s) between noise/tether updates.
CHUNK = 0.1
# Worn strengths and stiffnesses are recomputed when any actuator has worn this much more (h).
WEAR_REFRESH = 0.01
SETTLE_TIME = 1.0
# A body tilted more than this from level (on its side or back) has tipped over: the overhead
# camera cannot read a tag seen that obliquely (AprilTags are detected to about 60-70 deg off
# axis), so the simulated poses say the tag is not visible, as the lab's camera would.
TIPPED_TILT = math.radians(60.0)


def model_path() -> Path:
    """The packaged MJCF model of the HSABot."""
    return Path(str(resources.files("hsagait.sim") / "hsabot.xml"))


def build_spec(config: RobotConfig) -> mujoco.MjSpec:
    """The model as an editable MjSpec, sized from the config (body, legs, cage)."""
    spec = mujoco.MjSpec.from_file(str(model_path()))
    half_l, half_w = config.body_length / 2, config.body_width / 2
    spec.geom("chassis").size = [half_l, half_w, 0.015]
    signs = ((1, 1), (1, -1), (-1, -1), (-1, 1))  # A front-left, B front-right, C, D clockwise
    for name, (sx, sy) in zip(LEG_BODIES, signs, strict=True):
        spec.body(name).pos = [sx * (half_l - HIP_INSET[0]), sy * (half_w - HIP_INSET[1]), -0.015]
    cx, cy = config.workspace.center
    half = config.workspace.size / 2
    thick, height = 0.005, 0.05
    span = half + thick
    walls = {
        "wall_px": ([cx + half + thick, cy, height], [thick, span, height]),
        "wall_nx": ([cx - half - thick, cy, height], [thick, span, height]),
        "wall_py": ([cx, cy + half + thick, height], [span, thick, height]),
        "wall_ny": ([cx, cy - half - thick, height], [span, thick, height]),
    }
    for name, (pos, size) in walls.items():
        geom = spec.geom(name)
        geom.pos = pos
        geom.size = size
    floor = spec.geom("floor")
    floor.pos = [cx, cy, 0.0]
    floor.size = [half + 0.1, half + 0.1, 0.05]
    spec.body("body").pos = [cx, cy, 0.08]
    return spec


class FrictionField:
    """A smooth, seeded random field over the table (unit standard deviation)."""

    def __init__(self, rng: np.random.Generator, terms: int = 8) -> None:
        wavelength = rng.uniform(0.03, 0.15, size=terms)
        angle = rng.uniform(0.0, 2 * math.pi, size=terms)
        k = 2 * math.pi / wavelength
        self.kx, self.ky = k * np.cos(angle), k * np.sin(angle)
        self.phase = rng.uniform(0.0, 2 * math.pi, size=terms)
        self.scale = math.sqrt(2.0 / terms)

    def __call__(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        arg = x[:, None] * self.kx + y[:, None] * self.ky + self.phase  # np.outer, cheaper
        return self.scale * np.cos(arg).sum(axis=1)


class WallTime(Protocol):
    """The wall clock realtime pacing follows (the ``time`` module; a fake in tests)."""

    def monotonic(self) -> float: ...
    def sleep(self, seconds: float) -> None: ...


class SimWorld:
    """A simulated HSABot in its cage."""

    def __init__(
        self,
        config: RobotConfig,
        *,
        customize: Callable[[mujoco.MjSpec], None] | None = None,
        wall: WallTime = time,
    ) -> None:
        self.config = config
        self.wall = wall
        sim = config.sim
        self.servo = sim.servo
        self.drive = servos.make_drive(sim.servo, config.travel_limit, sim.leg)
        spec = build_spec(config)
        self.drive.edit(spec)
        if customize is not None:
            customize(spec)
        self.spec = spec
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        self.dt = float(self.model.opt.timestep)
        self.params = RobotParams.from_config(sim)
        self.noise = sim.noise
        self.tether = sim.tether
        self.realtime = sim.realtime
        self._noise_rng = np.random.default_rng([sim.seed, 0x4015E])
        self._field = FrictionField(np.random.default_rng([sim.seed, 0xF1E1D]))
        self._drift = np.zeros(N_LEGS)
        self._decay_for = math.nan  # chunk duration the cached drift decay is for
        self._decay_kick = (1.0, 0.0)
        self._pulled = True  # the tether's pull may be set (cleared when it is off)
        m = self.model
        self._body = m.body("body").id
        self._feet = np.array([m.geom(f"foot_{leg}").id for leg in "ABCD"])
        self._root_q = m.jnt_qposadr[m.joint("root").id]
        self.drive.attach(m)
        self._states = np.full((N_LEGS, 4), 0.5)
        self._faults = tuple(sim.faults)
        self._effects = FaultEffects.of(self._faults, self._states)
        self._relaxed = False
        self._steps = 0  # physics timesteps taken
        self._clock = 0.0  # clock time: the latest time slept to
        self._wall_anchor: tuple[float, float] | None = None
        self.refresh_wear()
        self._set_ctrl(self._states, jitter=False)
        self.place(config.workspace.center, 0.0)
        self._steps = 0
        self._clock = 0.0
        self.data.time = 0.0

    # --- time ---------------------------------------------------------------------------
    @property
    def time(self) -> float:
        """Clock time (s) since the robot was set down: the physics time to within dt / 2."""
        return self._clock

    def advance_to(self, t: float, *, pace: bool = True) -> None:
        """Step the physics to the timestep nearest ``t`` (no-op if past it); pace if realtime."""
        if t <= self._clock:
            return
        self._clock = t
        target = round(t / self.dt)
        chunk = max(1, round(CHUNK / self.dt))
        while self._steps < target:
            n = min(chunk, target - self._steps)
            self._update_environment(n * self.dt)
            mujoco.mj_step(self.model, self.data, n)
            self._steps += n
            if pace and self.realtime:
                self._pace()

    def _pace(self) -> None:
        now = self.wall.monotonic()
        physics = self._steps * self.dt
        if self._wall_anchor is None:
            self._wall_anchor = (now, physics)
        wall0, sim0 = self._wall_anchor
        due = wall0 + (physics - sim0)
        if due - now > 0:
            self.wall.sleep(due - now)
        elif now - due > 0.25:
            self._wall_anchor = (now, physics)  # fell behind: do not burst to catch up

    # --- servos ---------------------------------------------------------------------------
    def set_states(self, states: np.ndarray) -> None:
        """Command all 16 servo states (already validated); counts wear."""
        grid = np.asarray(states, dtype=float).reshape(N_LEGS, 4)
        if self._effects.any:  # a held servo does not travel
            self.params.add_travel(np.abs(self._reached(grid) - self._reached(self._states)))
        else:
            self.params.add_travel(np.abs(grid - self._states))
        self._states = grid
        if self._relaxed:
            self._relaxed = False
            self.refresh_wear()
        elif float(np.max(self.params.wear_hours - self._wear_seen)) >= WEAR_REFRESH:
            self.refresh_wear()
        self._set_ctrl(grid, jitter=True)

    def relax(self) -> None:
        """Servos off: the HSAs spring back toward their rest shape and hold it only softly."""
        self._relaxed = True
        self._states = np.full((N_LEGS, 4), 0.5)
        self.refresh_wear()
        self._set_ctrl(self._states, jitter=False)

    def age(self, hours: float) -> None:
        """Wear every actuator as ``hours`` of typical walking would, without simulating them."""
        self.params.age(hours)
        self.refresh_wear()
        self._set_ctrl(self._states, jitter=False)

    # --- faults ---------------------------------------------------------------------------
    @property
    def faults(self) -> tuple[SimFault, ...]:
        """The faults in effect (``sim.faults``, or the last :meth:`inject`)."""
        return self._faults

    def inject(self, faults: Sequence[SimFault]) -> None:
        """Put ``faults`` in effect now, in place of those before (``()``: a healthy robot
        again); a servo that dies holds the state it is at (hsagait/sim/faults.py)."""
        reached = self._reached(self._states)
        self._faults = tuple(faults)
        self._effects = FaultEffects.of(self._faults, reached)
        self.refresh_wear()
        self._set_ctrl(self._states, jitter=False)

    def _reached(self, grid: np.ndarray) -> np.ndarray:
        """The states the servos take when ``grid`` is commanded, faults included."""
        reached = self._effects.commands(grid)
        if isinstance(self.drive, servos.LagDrive) and np.any(self._effects.limp):
            reached = np.where(self._effects.limp, 0.5, reached)  # its HSA at its rest shape
        return reached

    def refresh_wear(self) -> None:
        """Recompute the worn actuator strengths and leg stiffnesses (after walking or aging),
        faults included."""
        self._wear_seen = self.params.wear_hours.copy()
        effects = self._effects
        self._strength = self.params.effective_strength() * effects.strength
        stiffness = self.params.effective_stiffness()
        p = self.params
        if isinstance(self.drive, servos.LagDrive):
            stiffness = stiffness * effects.stiffness.mean(axis=1)  # a torn HSA: its quarter
            if self._relaxed:
                stiffness = stiffness * RELAXED_STIFFNESS
            ext_kp, tilt_kp = robot_params.EXTENSION_KP, robot_params.TILT_KP
            kp = np.stack([ext_kp * stiffness, tilt_kp * stiffness, tilt_kp * stiffness], -1)
            self.drive.refresh(self._strength, stiffness, p.mount_yaw, p.rest_length, kp=kp)
        else:
            self.drive.refresh(
                self._strength,
                stiffness,
                p.mount_yaw,
                p.rest_length,
                relaxed=self._relaxed,
                limp=effects.limp,
                hsa_stiffness=effects.stiffness,
            )

    def _set_ctrl(self, grid: np.ndarray, *, jitter: bool) -> None:
        if jitter and self.noise > 0:
            lag = isinstance(self.drive, servos.LagDrive)
            jitter_sd = (SERVO_JITTER_SD if lag else servos.JITTER_SD) * self.noise
            grid = grid + jitter_sd * self._noise_rng.standard_normal(grid.shape)
            grid = np.minimum(np.maximum(grid, 0.0), 1.0)  # np.clip(grid, 0, 1), cheaper
        if self._effects.any:
            grid = self._reached(grid)
        self.drive.command(self.data, grid)

    @property
    def states(self) -> np.ndarray:
        """The 16 commanded servo states."""
        return self._states.ravel().copy()

    def horn_angles(self) -> np.ndarray | None:
        """The 16 servo horns' angles now (rad from centre); None in the lag model."""
        if isinstance(self.drive, servos.DatasheetDrive):
            return self.data.qpos[self.drive.horn].copy()
        return None

    # --- environment ----------------------------------------------------------------------
    def _update_environment(self, duration: float) -> None:
        friction = self.params.foot_friction
        if self.noise > 0:
            feet = self.data.geom_xpos[self._feet]
            if duration != self._decay_for:
                self._decay_for = duration
                decay = math.exp(-duration / FRICTION_DRIFT_TAU)
                self._decay_kick = (decay, math.sqrt(1.0 - decay * decay))
            decay, kick = self._decay_kick
            self._drift = decay * self._drift + kick * self._noise_rng.standard_normal(N_LEGS)
            variation = FRICTION_FIELD_SD * self._field(feet[:, 0], feet[:, 1])
            variation = variation + FRICTION_DRIFT_SD * self._drift
            # np.clip(v, 0.2, 2.0), without its dispatch overhead
            friction = friction * np.minimum(np.maximum(1.0 + self.noise * variation, 0.2), 2.0)
        self.model.geom_friction[self._feet, 0] = friction
        if self.tether:
            cx, cy = self.config.workspace.center
            half = self.config.workspace.size / 2
            x, y = self.data.qpos[self._root_q : self._root_q + 2]
            dx, dy = x - cx, y - cy
            r = math.hypot(dx, dy)
            pull = TETHER_PULL * (r / half) ** 2
            if r > 1e-9:
                self.data.xfrc_applied[self._body, 0:2] = (-pull * dx / r, -pull * dy / r)
                self._pulled = True
        elif self._pulled:
            self.data.xfrc_applied[self._body, 0:2] = 0.0
            self._pulled = False

    # --- pose and placement ---------------------------------------------------------------
    def pose(self) -> tuple[float, float, float]:
        """Body origin (x, y, m) and heading (rad, CCW) in the table frame."""
        q = self.data.qpos
        x, y = float(q[self._root_q]), float(q[self._root_q + 1])
        w, qx, qy, qz = q[self._root_q + 3 : self._root_q + 7]
        theta = math.atan2(2.0 * (w * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
        return x, y, theta

    def upright(self) -> float:
        """z component of the body's up axis (1 upright, < 0 upside down)."""
        return float(self.data.xmat[self._body][8])

    def tipped(self) -> bool:
        """True when the robot has tipped over (body tilted more than ``TIPPED_TILT``)."""
        return self.upright() < math.cos(TIPPED_TILT)

    def place(self, xy: tuple[float, float], theta: float) -> None:
        """Set the robot down at ``xy`` with heading ``theta``, legs as commanded; let it settle.

        The physics state is reset completely (solver warm start included), so placing the
        robot twice at the same spot with the same commands and ``noise: 0`` replays exactly.
        """
        ctrl = self.data.ctrl.copy()
        mujoco.mj_resetData(self.model, self.data)
        q = self.data.qpos
        r = self._root_q
        q[r : r + 3] = (xy[0], xy[1], 0.08)
        q[r + 3 : r + 7] = (math.cos(theta / 2), 0.0, 0.0, math.sin(theta / 2))
        self.data.ctrl[:] = ctrl
        self.drive.settle_state(self.data)
        mujoco.mj_forward(self.model, self.data)
        self.advance_to(self.time + SETTLE_TIME, pace=False)
        self._wall_anchor = None

    def recenter(self, *, reset_heading: bool = False) -> None:
        """Carry the robot back to the workspace centre (heading kept unless reset), neutral."""
        _, _, theta = self.pose()
        self._states = np.full((N_LEGS, 4), 0.5)
        self._relaxed = False
        self.refresh_wear()
        self._set_ctrl(self._states, jitter=False)
        self.place(self.config.workspace.center, 0.0 if reset_heading else theta)
