"""The HSABot's servos and how they drive its HSA legs: ``sim.servo.model`` picks one of two.

``datasheet`` (the default). Each of the 16 servos (Power HD 1440A) is a MuJoCo ``dcmotor``
actuator on its own horn joint: a DC motor behind its gearbox, driven by the servo's position
loop, its drive voltage saturating at the supply. Its stall torque and no-load speed are the
datasheet's at ``sim.servo.voltage``, so an unloaded servo slews at the datasheet's s/60°
and a loaded one moves more slowly (torque falls linearly with speed: the motor's torque-
speed line). Each horn twists its HSA; an HSA is a spring (a fixed tendon) between the free
length its twist sets and its actual length on the leg, so the leg's three joints (extension,
pitch, roll) follow the four HSAs elastically and the leg's reaction comes back to the servo
as torque, as does the HSA's own resistance to twisting. MuJoCo integrates motors, position
loops and springs natively: no Python runs per physics step.

``lag``. The earlier model: each leg joint follows its target (from :mod:`hsagait.sim.hsa`)
through a first-order lag of ``sim.servo.time_constant``; the rest of the model is the earlier
one too (hsabot.xml as it is), so earlier figures are reproduced bit for bit.

The HSA leg's stroke, stiffnesses, lever, per-HSA strength and contraction stops are the
config's ``sim.leg`` (``hsagait sim fit`` fits them to a measured sweep). docs/simulator.md
says what each constant models and what it is fitted to.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from hsagait.config import LegConfig, ServoConfig
from hsagait.errors import ConfigError
from hsagait.sim import hsa

KG_CM = 0.0980665  # N·m per kg·cm
# Power HD 1440A (Pololu item 1040): (supply V, s per 60° at no load, stall torque kg·cm).
DATASHEET = ((4.8, 0.10, 0.7), (6.0, 0.08, 0.8))
NOMINAL_TRAVEL = math.pi  # rad: states 0..1 span travel_limit x 180°

# --- servo mechanics (datasheet model) ------------------------------------------------------
# Rotor and gear train at the output shaft: the motor reaches 63 % of its no-load speed in
# this long at stall torque (mechanical time constant J·ω0/τ0).
MECHANICAL_TIME_CONSTANT = 0.008  # s
# The servo's position loop: full drive beyond this error (its proportional band, rad),
# critically damped inside it.
PROPORTIONAL_BAND = 0.05
# Hard stops of the horn at the servo's nominal travel (±90°).
HORN_RANGE = math.pi / 2
# Where a commanded servo lands (sd, state units at noise 1): 0.005 x 144° = 0.7°, an analog
# servo's deadband (about 5 µs of its 2 ms pulse range).
JITTER_SD = 0.005

# --- the HSA and the leg (datasheet model) ---------------------------------------------------
# The HSA's free extension, axial stiffness, lever and the leg's own bending stiffness are
# ``sim.leg`` (LegConfig): an HSA's stroke per rad of twist is ``leg.stroke / FULL_TWIST``.
FULL_TWIST = 0.4 * math.pi  # rad: the horn's twist from state 0.5 to 1 (72°)
# Torque to twist an HSA 72° (at free extension): a tenth of the 4.8 V stall torque.
HSA_TWIST_TORQUE = 0.1 * 0.7 * KG_CM
# Which side of the leg each HSA is on (0 front-left, 1 front-right, 2 back-right,
# 3 back-left): a shorter front pair tilts the foot forward (+pitch), a shorter left pair
# tilts it left (+roll).
FRONT = np.array([-1.0, -1.0, 1.0, 1.0])
LEFT = np.array([-1.0, 1.0, 1.0, -1.0])
# A leg mounted half a turn round (``sim.leg.turned``): the HSA at position p is the swept
# leg's HSA TURNED[p]. Handedness alternates round the leg, so the turn keeps it.
TURNED = np.array([2, 3, 0, 1])

# --- numerics (datasheet model) --------------------------------------------------------------
# Moving inertia of the extension (kg) and tilt (kg·m²) joints, extension damping (N·s/m),
# contact time constant (s) and timestep (s): they keep the legs' and pads' fast modes
# (far above the servos' few Hz) stable at a 10 ms step.
EXT_ARMATURE = 0.1
TILT_ARMATURE = 0.002
EXT_DAMPING = 15.0
CONTACT_TIMECONST = 0.02
TIMESTEP = 0.01
# Feet: elliptic friction cones with frictional impedance IMPRATIO x the normal one, so a
# loaded pad sticks below its friction limit instead of creeping.
IMPRATIO = 30.0
# The fastest leg mode (extension or tilt) a timestep holds: ω·dt at most this. The bench's
# leg stays stable to about 2.4 (k 1800 N/m) and blows up at 2.5 (k 2000); today's leg is at
# 1.39 (extension) and 0.76 (tilt).
MAX_MODE_STEP = 2.0

LEG_JOINTS = ("ext", "pitch", "roll")


def _datasheet(voltage: float, column: int) -> float:
    (v0, *a), (v1, *b) = DATASHEET
    f = (voltage - v0) / (v1 - v0)
    return a[column] + f * (b[column] - a[column])


def seconds_per_60deg(servo: ServoConfig) -> float:
    """No-load speed as the datasheet gives it: s per 60° (the setting, or at the voltage)."""
    if servo.speed_s_per_60deg is not None:
        return servo.speed_s_per_60deg
    return _datasheet(servo.voltage, 0)


def stall_torque(servo: ServoConfig) -> float:
    """Stall torque (N·m): the setting, or the datasheet's at the voltage."""
    if servo.stall_torque is not None:
        return servo.stall_torque
    return _datasheet(servo.voltage, 1) * KG_CM


def no_load_speed(servo: ServoConfig) -> float:
    """rad/s at the horn."""
    return (math.pi / 3) / seconds_per_60deg(servo)


def describe(servo: ServoConfig) -> str:
    """One line: the servo model and its settings."""
    if servo.model == "lag":
        return f"lag (earlier model): first-order, time constant {servo.time_constant:g} s"
    return (
        f"datasheet: Power HD 1440A at {servo.voltage:g} V, "
        f"{seconds_per_60deg(servo):.3f} s/60° no load, "
        f"stall {stall_torque(servo) / KG_CM:.2f} kg·cm ({stall_torque(servo):.4f} N·m)"
    )


def servo_angles(states: np.ndarray, travel_limit: float) -> np.ndarray:
    """Horn angles (rad from centre) of servo states: 0..1 spans travel_limit x 180°."""
    return (np.asarray(states, dtype=float) - 0.5) * travel_limit * NOMINAL_TRAVEL


def hsa_stroke(leg: LegConfig) -> float:
    """An HSA's free extension per rad of twist (m/rad)."""
    return leg.stroke / FULL_TWIST


def tilt_stiffness(leg: LegConfig) -> float:
    """A leg's stiffness against tilt (N·m/rad): its four HSAs' 4kℓ² and its own bending."""
    return 4 * leg.hsa_stiffness * leg.lever**2 + leg.bending_stiffness


def leg_modes(leg: LegConfig, mass: float, tilt_inertia: float) -> tuple[float, float]:
    """Angular frequencies (rad/s) of a leg's extension and tilt modes: four HSA springs on
    the extension's armature plus the leg's ``mass``; their 4kℓ² plus the leg's own bending
    stiffness on the tilt's armature plus ``tilt_inertia`` (about the hip)."""
    ext = math.sqrt(4 * leg.hsa_stiffness / (EXT_ARMATURE + mass))
    return ext, math.sqrt(tilt_stiffness(leg) / (TILT_ARMATURE + tilt_inertia))


def leg_damping(leg: LegConfig) -> tuple[float, float]:
    """The viscous lag's damping on a leg's extension (N·s/m) and each tilt joint (N·m·s/rad):
    ``leg.time_constant`` x the joint's stiffness (4k, and 4kℓ² + the bending stiffness),
    on top of the model's own numerical damping."""
    tau = leg.time_constant
    return tau * 4 * leg.hsa_stiffness, tau * tilt_stiffness(leg)


def check_leg(leg: LegConfig, mass: float, tilt_inertia: float, timestep: float) -> None:
    """Refuse a ``sim.leg`` whose modes are faster than ``timestep`` integrates stably."""
    ext, tilt = leg_modes(leg, mass, tilt_inertia)
    limit = MAX_MODE_STEP / timestep
    for name, omega, cause in (
        ("extension", ext, f"hsa_stiffness {leg.hsa_stiffness:g} N/m"),
        ("tilt", tilt, f"hsa_stiffness, lever and bending_stiffness {leg.bending_stiffness:g}"),
    ):
        if omega > limit:
            raise ConfigError(
                f"sim.leg: the leg's {name} mode ({cause}) rings at "
                f"{omega / (2 * math.pi):.0f} Hz, faster than the {timestep * 1000:g} ms step "
                f"holds (at most {limit / (2 * math.pi):.0f} Hz); make the leg softer"
            )


def per_position(leg: LegConfig, values: tuple[float, float, float, float]) -> np.ndarray:
    """One of ``leg``'s per-HSA arrays (``strength``, ``contraction``) at each leg's four
    positions, (4 legs, 4): the swept leg's order, turned on the legs in ``leg.turned``."""
    row = np.asarray(values, dtype=float)
    return np.array([row[TURNED] if name in leg.turned else row for name in "ABCD"])


def twist_stiffness() -> float:
    """An HSA's resistance to twisting (N·m/rad at the horn)."""
    return HSA_TWIST_TORQUE / (0.4 * math.pi)


class LagDrive:
    """The earlier model: a first-order lag per leg joint, its targets from :mod:`hsa`."""

    def __init__(self, servo: ServoConfig) -> None:
        self.servo = servo

    def edit(self, spec: mujoco.MjSpec) -> None:
        """Nothing to change: hsabot.xml is the lag model (12 position actuators)."""

    def attach(self, model: mujoco.MjModel) -> None:
        self.model = model
        self.act = np.array(
            [[model.actuator(f"{leg}_{j}").id for j in LEG_JOINTS] for leg in "ABCD"]
        ).ravel()
        model.actuator_dynprm[self.act, 0] = self.servo.time_constant

    def refresh(
        self,
        strength: np.ndarray,
        stiffness: np.ndarray,
        mount_yaw: np.ndarray,
        rest_length: np.ndarray,
        *,
        kp: np.ndarray,
    ) -> None:
        """Leg joint stiffnesses ``kp`` (legs, 3) after variation, wear and relaxing."""
        self.model.actuator_gainprm[self.act, 0] = kp.ravel()
        self.model.actuator_biasprm[self.act, 1] = -kp.ravel()
        self._strength, self._mount_yaw, self._rest = strength, mount_yaw, rest_length

    def command(self, data: mujoco.MjData, grid: np.ndarray) -> None:
        targets = hsa.joint_targets(grid, self._strength, self._mount_yaw)
        targets[:, 0] += self._rest
        data.ctrl[self.act] = targets.ravel()

    def settle_state(self, data: mujoco.MjData) -> None:
        """Start the lagged targets where they are commanded (after a reset)."""
        data.act[self.model.actuator_actadr[self.act]] = data.ctrl[self.act]


def servo_name(leg: str, i: int) -> str:
    """Name of the horn joint, motor and HSA tendon of actuator ``i`` of ``leg``."""
    return f"{leg}_s{i}"


def stop_name(leg: str, i: int) -> str:
    """The contraction stop tendon of HSA ``i`` of ``leg`` (with ``sim.leg.contraction``)."""
    return f"{leg}_c{i}"


class DatasheetDrive:
    """16 DC-motor servos, each twisting its HSA: a spring on its leg's three joints."""

    def __init__(self, servo: ServoConfig, travel_limit: float, leg: LegConfig) -> None:
        self.servo = servo
        self.travel_limit = travel_limit
        self.leg = leg

    def edit(self, spec: mujoco.MjSpec) -> None:
        """Replace the lag actuators by horns, dcmotor actuators and HSA tendons."""
        for leg in "ABCD":
            for j in LEG_JOINTS:
                spec.delete(spec.actuator(f"{leg}_{j}"))
        spec.option.timestep = TIMESTEP
        spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
        spec.option.impratio = IMPRATIO
        for name in ("floor", "chassis", *(f"foot_{leg}" for leg in "ABCD")):
            spec.geom(name).solref = [CONTACT_TIMECONST, 1.0]
        tau0, omega0 = stall_torque(self.servo), no_load_speed(self.servo)
        inertia = MECHANICAL_TIME_CONSTANT * tau0 / omega0
        kp = tau0 / PROPORTIONAL_BAND
        kd = 2.0 * math.sqrt(kp * inertia)
        hsa_leg = self.leg
        ext_damping, tilt_damping = leg_damping(hsa_leg)
        for leg in "ABCD":
            ext = spec.joint(f"{leg}_ext")
            ext.armature = EXT_ARMATURE
            ext.damping = [EXT_DAMPING + ext_damping, 0.0, 0.0]
            for j in ("pitch", "roll"):
                tilt = spec.joint(f"{leg}_{j}")
                tilt.armature = TILT_ARMATURE
                tilt.stiffness = [hsa_leg.bending_stiffness, 0.0, 0.0]
                if tilt_damping > 0.0:  # (adding 0 is exact, but leave today's value alone)
                    tilt.damping = [tilt.damping[0] + tilt_damping, 0.0, 0.0]
            for i in range(4):
                name = servo_name(leg, i)
                # The horn: its own body (no geometry), so it couples to nothing but its HSA.
                horn = spec.worldbody.add_body(name=name, mass=1e-4, inertia=[1e-9] * 3)
                horn.add_joint(
                    name=name,
                    type=mujoco.mjtJoint.mjJNT_HINGE,
                    axis=[0.0, 0.0, 1.0],
                    stiffness=[twist_stiffness(), 0.0, 0.0],
                    armature=0.0,  # the rotor's inertia is the motor's (below)
                    range=[-HORN_RANGE, HORN_RANGE],
                    limited=True,
                )
                motor = spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
                motor.set_to_dcmotor(
                    motorconst=[0.0, 0.0],
                    resistance=0.0,
                    nominal=[self.servo.voltage, tau0, omega0],
                    controller=[kp, 0.0, kd, 0.0, 0.0, self.servo.voltage],
                    ctrlspec=int(mujoco.mjtCtrlInput.mjINPUT_POS),
                )
                motor.armature = inertia
                # HSA length on the leg minus its free length (coefficients set by refresh).
                tendon = spec.add_tendon(name=name, stiffness=[hsa_leg.hsa_stiffness, 0.0, 0.0])
                tendon.wrap_joint(f"{leg}_ext", 1.0)
                tendon.wrap_joint(f"{leg}_pitch", hsa_leg.lever * FRONT[i])
                tendon.wrap_joint(f"{leg}_roll", hsa_leg.lever * LEFT[i])
                tendon.wrap_joint(name, -hsa.HANDEDNESS[i] * hsa_stroke(hsa_leg))
                if hsa_leg.contraction is not None:
                    # The HSA's contraction stop: its length on the leg, limited from below
                    # (range set by refresh, coefficients as the HSA's).
                    stop = spec.add_tendon(name=stop_name(leg, i), limited=True, range=[-1, 1])
                    stop.wrap_joint(f"{leg}_ext", 1.0)
                    stop.wrap_joint(f"{leg}_pitch", hsa_leg.lever * FRONT[i])
                    stop.wrap_joint(f"{leg}_roll", hsa_leg.lever * LEFT[i])

    def attach(self, model: mujoco.MjModel) -> None:
        legs = [model.body(f"leg_{leg}").id for leg in "ABCD"]
        mass = float(np.max(model.body_mass[legs]))
        arm = np.linalg.norm(model.body_ipos[legs], axis=1)
        tilt_inertia = float(np.max(model.body_mass[legs] * arm**2 + model.body_inertia[legs, 0]))
        check_leg(self.leg, mass, tilt_inertia, float(model.opt.timestep))
        self.model = model
        names = [servo_name(leg, i) for leg in "ABCD" for i in range(4)]
        self.act = np.array([model.actuator(n).id for n in names])
        joints = np.array([model.joint(n).id for n in names])
        self.horn = model.jnt_qposadr[joints]
        self.horn_joint = joints
        self.tendon = np.array([model.tendon(n).id for n in names])
        self.wrap = model.tendon_adr[self.tendon][:, None] + np.arange(4)[None, :]
        self.bend = np.array(
            [[model.joint(f"{leg}_{j}").id for j in ("pitch", "roll")] for leg in "ABCD"]
        ).ravel()
        self.gains = model.actuator_gainprm[self.act, 4:7].copy()  # position loop kp, ki, kd
        self.stop: np.ndarray | None = None
        if self.leg.contraction is not None:
            self.stop = np.array(
                [model.tendon(stop_name(leg, i)).id for leg in "ABCD" for i in range(4)]
            )
            self.stop_wrap = model.tendon_adr[self.stop][:, None] + np.arange(3)[None, :]

    def refresh(
        self,
        strength: np.ndarray,
        stiffness: np.ndarray,
        mount_yaw: np.ndarray,
        rest_length: np.ndarray,
        *,
        relaxed: bool,
        limp: np.ndarray | None = None,
        hsa_stiffness: np.ndarray | None = None,
    ) -> None:
        """Per-robot and worn parameters: HSA strokes and stiffnesses, tilt planes, rest;
        ``limp`` servos (4, 4) undriven and ``hsa_stiffness`` multipliers (4, 4) (faults)."""
        m, leg = self.model, self.leg
        front, left = np.tile(FRONT, 4) * leg.lever, np.tile(LEFT, 4) * leg.lever
        c, s = np.repeat(np.cos(mount_yaw), 4), np.repeat(np.sin(mount_yaw), 4)
        # The leg's tilt plane turned by its mount error (as hsa.joint_targets does).
        pitch, roll = c * front - s * left, s * front + c * left
        m.wrap_prm[self.wrap[:, 1]] = pitch
        m.wrap_prm[self.wrap[:, 2]] = roll
        stroke = -np.tile(hsa.HANDEDNESS, 4) * hsa_stroke(leg)
        if leg.strength != (1.0, 1.0, 1.0, 1.0):  # (x 1.0 is exact, but skip it anyway)
            stroke = stroke * per_position(leg, leg.strength).ravel()
        m.wrap_prm[self.wrap[:, 3]] = stroke * strength.ravel()
        per_hsa = np.repeat(stiffness, 4)
        if hsa_stiffness is not None:
            per_hsa = per_hsa * hsa_stiffness.ravel()
        m.tendon_stiffness[self.tendon] = leg.hsa_stiffness * per_hsa
        rest = np.repeat(rest_length, 4)
        m.tendon_lengthspring[self.tendon] = rest[:, None]
        m.jnt_stiffness[self.bend] = leg.bending_stiffness * np.repeat(stiffness, 2)
        if self.stop is not None and leg.contraction is not None:
            # Unworn: a stop is the HSA's geometry, not its spring.
            m.wrap_prm[self.stop_wrap[:, 1]] = pitch
            m.wrap_prm[self.stop_wrap[:, 2]] = roll
            m.tendon_range[self.stop, 0] = rest - per_position(leg, leg.contraction).ravel()
            m.tendon_range[self.stop, 1] = rest + 1.0
        m.jnt_stiffness[self.horn_joint] = twist_stiffness() * np.repeat(stiffness, 4)
        # Relaxed (servos off) or limp: no drive, the horns free against the HSAs' twist.
        m.actuator_gainprm[self.act, 4:7] = 0.0 if relaxed else self.gains
        if limp is not None and not relaxed:
            m.actuator_gainprm[self.act[limp.ravel()], 4:7] = 0.0

    def command(self, data: mujoco.MjData, grid: np.ndarray) -> None:
        data.ctrl[self.act] = servo_angles(grid.ravel(), self.travel_limit)

    def settle_state(self, data: mujoco.MjData) -> None:
        """Put the horns where they are commanded (after a reset)."""
        data.qpos[self.horn] = data.ctrl[self.act]


def make_drive(
    servo: ServoConfig, travel_limit: float, leg: LegConfig
) -> LagDrive | DatasheetDrive:
    """The drive of ``servo.model`` (the datasheet model's legs are ``leg``)."""
    if servo.model == "lag":
        return LagDrive(servo)
    return DatasheetDrive(servo, travel_limit, leg)
