"""The virtual HSABot: the whole hardware path with no board — bytes, physics, pixels.

:class:`VirtualRobot` runs, in one process:

- the **servo board** (:class:`~hsagait.virtual.board.ServoBoard`): the firmware core's host
  build on a pty behind a stable symlink; every change of its 16 PWM outputs is tailed from
  its log;
- the **wiring** (:class:`~hsagait.virtual.wiring.Wiring`): each output's pulse becomes the
  state of the actuator it is wired to (true centre, travel and mounting), and the
  simulator's servos take it (:meth:`SimWorld.set_states`; how fast a servo slews is the
  simulator's servo model);
- the **physics**: a :class:`~hsagait.sim.world.SimWorld` advanced to wall time in a thread
  (every few ms), under one lock shared with the servo commands and the camera;
- the **camera**: the simulated overhead camera rendered at ``camera.fps`` on the wall
  clock, JPEG-encoded and served as an MJPEG stream on 127.0.0.1 (:mod:`.stream`), with
  dropped and late frames as faults.

Every output off (RELAX, a relax park, an unplugged board) relaxes the simulated servos
(:meth:`SimWorld.relax`). Some outputs off: the simulator cannot relax single servos, so an
actuator whose channel is off (or that is dead) is held at its rest shape (state 0.5) while
the others follow their pulses.

Nothing here prints: what happens is passed to ``on_event`` as :class:`Event` values (the
servo report when the outputs have held still for ``REPORT_SETTLE`` s, the cable, camera
clients, failures), and the CLI prints them.
"""

from __future__ import annotations

import contextlib
import math
import os
import threading
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import numpy as np

from hsagait.config import SERVOS_PER_LEG, RobotConfig, default_config_path, merge, parse_config
from hsagait.errors import Choice, ConfigError, HsagaitError, RigError, choices
from hsagait.fileio import atomic_write_text, check_folder, dump_yaml, keep_previous, read_yaml
from hsagait.interfaces import Pose
from hsagait.virtual.board import OutputChange, ServoBoard, cached_binary
from hsagait.virtual.stream import FrameSlot, MjpegServer
from hsagait.virtual.wiring import (
    Wiring,
    default_wiring,
    parse_channel_pair,
    parse_servo,
    servo_name,
)

DEFAULT_CAMERA_PORT = 8765
PHYSICS_INTERVAL = 0.005  # s between physics updates (the world follows the wall clock)
REPORT_SETTLE = 0.25  # s the outputs must hold still before the servo report
PRIMITIVE_MATCH = 0.02  # state units: an actuator this close to a primitive's state matches
JPEG_QUALITY = 95


class TagRole(Choice):
    """The two tags the camera sees (the ``cover_tag`` fault, :meth:`VirtualRobot.cover`)."""

    ROBOT = "robot"
    ORIGIN = "origin"


TAG_ROLES = TagRole.names()
MAX_FRAME_DELAY = 10.0  # s


def runtime_dir() -> Path:
    """Where the virtual robot's link lives: ``$XDG_RUNTIME_DIR/hsagait-virtual``, else
    ``/tmp/hsagait-virtual-<uid>``."""
    base = os.environ.get("XDG_RUNTIME_DIR")
    if base and Path(base).is_dir():
        return Path(base) / "hsagait-virtual"
    return Path("/tmp") / f"hsagait-virtual-{os.getuid()}"


def default_link() -> Path:
    return runtime_dir() / "tty"


@dataclass(frozen=True)
class Faults:
    """Faults the virtual robot injects (all off by default).

    Wiring faults (servo indices; channels 0-15): ``reverse`` mounts servos the other way
    round, ``swap`` exchanges the actuators of two channels, ``dead`` servos never move.
    Link: ``unplug_after`` s after the first pulse command the USB cable comes loose for
    ``unplug_for`` s. Camera: ``drop_frames`` (fraction of frames never sent), ``frame_delay``
    (s each frame is held back before it is sent), ``cover_tag`` ('robot' or 'origin',
    covered from the start). ``oscillator_hz``: the fake PCA9685's real oscillator (the
    config's ``serial.pca9685_oscillator_hz`` should match it). ``seed`` seeds the drops.
    """

    reverse: tuple[int, ...] = ()
    swap: tuple[tuple[int, int], ...] = ()
    dead: tuple[int, ...] = ()
    unplug_after: float | None = None
    unplug_for: float = 2.0
    drop_frames: float = 0.0
    frame_delay: float = 0.0
    cover_tag: str | None = None
    oscillator_hz: int | None = None
    seed: int = 0

    def check(self) -> None:
        """Refuse impossible faults (messages name the setting as ``{field}``)."""
        if self.unplug_after is not None and not 0 <= self.unplug_after <= 86400:
            raise RigError(
                f"{{unplug_after}}: value {self.unplug_after:g} is outside [0, 86400] s",
                fields=("unplug_after",),
            )
        if not 0.1 <= self.unplug_for <= 600:
            raise RigError(
                f"{{unplug_for}}: value {self.unplug_for:g} is outside [0.1, 600] s",
                fields=("unplug_for",),
            )
        if not 0.0 <= self.drop_frames < 1.0:
            raise RigError(
                f"{{drop_frames}}: value {self.drop_frames:g} is outside [0, 1) (the fraction "
                f"of frames dropped)",
                fields=("drop_frames",),
            )
        if not 0.0 <= self.frame_delay <= MAX_FRAME_DELAY:
            raise RigError(
                f"{{frame_delay}}: value {self.frame_delay:g} is outside [0, "
                f"{MAX_FRAME_DELAY:g}] s",
                fields=("frame_delay",),
            )
        if self.cover_tag is not None and TagRole.lookup(self.cover_tag) is None:
            raise RigError(
                f"{{cover_tag}}: '{self.cover_tag}' is not a tag; allowed: {choices(TAG_ROLES)}",
                fields=("cover_tag",),
            )
        if self.oscillator_hz is not None and not 20_000_000 <= self.oscillator_hz <= 30_000_000:
            raise RigError(
                f"{{oscillator}}: value {self.oscillator_hz} Hz is outside 20-30 MHz",
                fields=("oscillator",),
            )
        for a, b in self.swap:
            if {a, b} & {c for pair in self.swap if pair != (a, b) for c in pair}:
                raise RigError(
                    f"{{swap}}: channel pairs {list(self.swap)} share a channel; swap each "
                    f"channel once",
                    fields=("swap",),
                )

    def lines(self) -> list[str]:
        """One line per camera, cable or oscillator fault (the wiring's are the wiring's)."""
        out = []
        if self.unplug_after is not None:
            out.append(
                f"USB cable comes loose {self.unplug_after:g} s after the first move, for "
                f"{self.unplug_for:g} s"
            )
        if self.drop_frames:
            out.append(f"{100 * self.drop_frames:g} % of camera frames dropped")
        if self.frame_delay:
            out.append(f"camera frames {1000 * self.frame_delay:g} ms late")
        if self.cover_tag:
            out.append(f"{self.cover_tag} tag covered")
        if self.oscillator_hz:
            out.append(f"PCA9685 oscillator runs at {self.oscillator_hz} Hz")
        return out


def parse_faults(
    *,
    reverse: Sequence[str] = (),
    swap: Sequence[str] = (),
    dead: Sequence[str] = (),
    unplug_after: float | None = None,
    unplug_for: float = 2.0,
    drop_frames: float = 0.0,
    frame_delay: float = 0.0,
    cover_tag: str | None = None,
    oscillator_hz: int | None = None,
    seed: int = 0,
) -> Faults:
    """The faults as the user gives them (servos as 0-15 or A0-D3, channel pairs as C1,C2),
    checked; errors name each setting as ``{field}``."""
    faults = Faults(
        reverse=tuple(parse_servo(s, "reverse") for s in reverse),
        swap=tuple(parse_channel_pair(s, "swap") for s in swap),
        dead=tuple(parse_servo(s, "dead") for s in dead),
        unplug_after=unplug_after,
        unplug_for=unplug_for,
        drop_frames=drop_frames,
        frame_delay=frame_delay,
        cover_tag=cover_tag,
        oscillator_hz=oscillator_hz,
        seed=seed,
    )
    faults.check()
    return faults


@dataclass(frozen=True)
class Event:
    """Something the virtual robot did: ``kind`` (servos, cable, camera, fault, error) and
    one line of text."""

    kind: str
    text: str
    t: float  # s since the robot started (wall clock)


@dataclass(frozen=True)
class LegReport:
    """One leg as the servo report shows it: its four actuators' states (None = unpowered)
    and the primitive they form, if any."""

    leg: str
    states: tuple[float | None, ...]
    primitive: str | None

    def text(self) -> str:
        shown = " ".join("off" if s is None else f"{s:.2f}" for s in self.states)
        unpowered = all(s is None for s in self.states)
        name = "off" if unpowered else self.primitive or "no primitive"
        return f"{self.leg}: {shown} ({name})"


@dataclass
class Stats:
    """Counters for the status line and the benchmark."""

    output_changes: int = 0
    late_max: float = 0.0  # s a servo command landed after its output change, at most
    late_sum: float = 0.0
    frames_rendered: int = 0
    frames_dropped: int = 0
    frames_sent: int = 0
    latency_max: float = 0.0  # s from a frame's capture to its sending, at most
    physics_behind_max: float = 0.0  # s the physics lagged the wall clock, at most
    unplugs: int = 0
    recenters: int = 0
    extra: dict[str, Any] = field(default_factory=dict)


class _PhysicsClock:
    """The clock the simulated camera is built with (its ``read`` is never used here)."""

    def __init__(self, robot: VirtualRobot) -> None:
        self.robot = robot

    def now(self) -> float:
        return self.robot.physics_time()

    def sleep_until(self, t: float) -> None:
        """Never called: frames are rendered on the wall clock by the camera thread."""


class VirtualRobot:
    """A virtual HSABot serving a pty (``link``) and an MJPEG camera (``camera_url``).

    Use as a context manager, or :meth:`start` and :meth:`stop`. ``config`` describes the
    lab (cage, tags, camera mode, simulator seed and noise); ``wiring`` the robot's hardware
    (default: the packaged HSABot); ``faults`` what to break. ``binary`` is a built virtual
    servo device (default: built once into the cache).
    """

    def __init__(
        self,
        config: RobotConfig,
        *,
        wiring: Wiring | None = None,
        faults: Faults | None = None,
        link: Path | None = None,
        log_dir: Path | None = None,
        camera_port: int | None = None,
        binary: Path | None = None,
        on_event: Callable[[Event], None] | None = None,
        board: bool = False,
    ) -> None:
        self.config = config
        self.faults = faults or Faults()
        self.base_wiring = wiring or default_wiring()
        self.wiring = self.base_wiring.with_faults(
            reverse=self.faults.reverse, swap=self.faults.swap, dead=self.faults.dead
        )
        self.link = Path(link) if link is not None else default_link()
        self.log_dir = Path(log_dir) if log_dir is not None else self.link.parent / "logs"
        self.camera_port = DEFAULT_CAMERA_PORT if camera_port is None else camera_port
        self.binary = binary
        self.on_event = on_event
        self.show_board = board
        self.stats = Stats()
        self.error: HsagaitError | None = None
        self._lock = threading.RLock()
        self._stop = threading.Event()
        self._threads: list[threading.Thread] = []
        self._lock_file: IO[str] | None = None
        self._t0 = 0.0
        self._offset = 0.0  # physics time = wall time - t0 + offset (recentring adds to it)
        self._states = np.full(16, 0.5)
        self._powered: tuple[bool, ...] = (False,) * 16
        self._moving: tuple[bool, ...] = (False,) * 16
        self._last_change = -math.inf
        self._reported: tuple[LegReport, ...] | None = None
        self._first_pulse: float | None = None
        self._unplug_done = False
        self._world: Any = None
        self._controls: Any = None
        self._camera: Any = None
        self._board_view: Any = None
        self._server: MjpegServer | None = None
        self._slot = FrameSlot()
        self._servo_board: ServoBoard | None = None
        self._rng = np.random.default_rng([self.faults.seed, 0xCA3E7A])
        self.started = False

    # -- life cycle ------------------------------------------------------------------------

    def start(self) -> VirtualRobot:
        """Build the world, open the camera stream, power the servo board up."""
        self.faults.check()
        from hsagait.sim.camera import SimCamera
        from hsagait.sim.robot import GroundTruthPoses, SimControls
        from hsagait.sim.world import SimWorld

        self._take_link()
        try:
            binary = self.binary or cached_binary()
            world = SimWorld(self.config)
            world.relax()  # power-up: the board keeps every output off until a pulse command
            self._world = world
            self._controls = SimControls(world)
            self._camera = SimCamera(
                self.config, GroundTruthPoses(world), _PhysicsClock(self), hidden=world.tipped
            )
            if self.faults.cover_tag is not None:
                self._camera.occlude(self.faults.cover_tag)
            if self.show_board:
                self._board_view = self._make_board_view()
            self._t0 = time.monotonic()
            self._offset = world.time
            self._server = MjpegServer(self._slot, self.camera_port)
            self._servo_board = ServoBoard(
                binary,
                self.link,
                self.log_dir,
                on_outputs=self._on_outputs,
                oscillator_hz=self.faults.oscillator_hz,
            )
            self._servo_board.start()
            for target, name in ((self._physics_loop, "physics"), (self._camera_loop, "camera")):
                thread = threading.Thread(target=self._guarded(target), name=name, daemon=True)
                thread.start()
                self._threads.append(thread)
        except BaseException:
            self.stop()
            raise
        self.started = True
        return self

    def stop(self) -> None:
        """Stop everything (the board's log files stay); safe to call twice."""
        self._stop.set()
        for thread in self._threads:
            thread.join(timeout=5.0)
        self._threads.clear()
        if self._servo_board is not None:
            self._servo_board.stop()
        if self._server is not None:
            self._server.close()
            self._server = None
        if self._board_view is not None:
            self._board_view.close()
        self._release_link()

    def __enter__(self) -> VirtualRobot:
        return self if self.started else self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # -- what the user reaches -------------------------------------------------------------

    @property
    def camera_url(self) -> str:
        if self._server is None:
            raise RigError("the virtual robot's camera is not running")
        return self._server.url

    @property
    def port(self) -> str:
        """The pty the link points at now (it changes when the cable is re-plugged)."""
        return "" if self._servo_board is None else self._servo_board.port

    @property
    def logs(self) -> list[Path]:
        return [] if self._servo_board is None else list(self._servo_board.logs)

    @property
    def plugged(self) -> bool:
        return self._servo_board is not None and self._servo_board.plugged

    @property
    def camera_clients(self) -> int:
        return self._slot.clients

    def camera_model(self) -> dict[str, Any]:
        """The camera section that calibrates a tracker for the frames served."""
        cam = self._camera
        if cam is None:
            raise RigError("the virtual robot has not started")
        m = cam.matrix
        return {
            "device": self.camera_url,
            "width": int(cam.width),
            "height": int(cam.height),
            "fps": float(cam.fps),
            "fx": float(m[0, 0]),
            "fy": float(m[1, 1]),
            "cx": float(m[0, 2]),
            "cy": float(m[1, 2]),
            "distortion": [float(v) for v in cam.distortion],
            "tilt": [float(v) for v in self.config.sim.camera.tilt],
        }

    def client_config(self, base: dict[str, Any] | None = None) -> dict[str, Any]:
        """A user config for this robot: ``base`` (the lab's own config file, if any) with
        ``robot: hsabot``, the link as ``serial.port``, the camera URL and intrinsics, the
        wiring's calibration (not the injected faults, which the user is to find)."""
        data = dict(base or {})
        data["format"] = data.get("format", 1)
        data["robot"] = "hsabot"
        serial = dict(data.get("serial") or {})
        serial["port"] = str(self.link)
        data["serial"] = serial
        camera = dict(data.get("camera") or {})
        camera.update(self.camera_model())
        data["camera"] = camera
        data["servo_defaults"] = self.base_wiring.raw["servo_defaults"]
        data["servos"] = self.base_wiring.raw["servos"]
        return data

    # -- faults and controls ---------------------------------------------------------------

    def unplug(self, seconds: float) -> None:
        """The USB cable comes loose for ``seconds`` (blocks until it is back)."""
        board = self._servo_board
        if board is None or not board.plugged:
            return
        self.stats.unplugs += 1
        board.unplug()
        self._emit("cable", f"USB cable unplugged: {self.link} removed, servos limp")
        if self._stop.wait(seconds):
            return
        board.start()
        self._emit(
            "cable", f"USB cable plugged in again: {self.link} -> {board.port} (board reset)"
        )

    def cover(self, role: str, seconds: float = math.inf) -> None:
        """Cover the ``robot`` or ``origin`` tag for ``seconds`` (a hand in the view)."""
        if TagRole.lookup(role) is None:
            raise RigError(f"cover: '{role}' is not a tag; allowed: {choices(TAG_ROLES)}")
        with self._lock:
            self._camera.occlude(role, until=self._world.time + seconds)
        how = "" if math.isinf(seconds) else f" for {seconds:g} s"
        self._emit("camera", f"{role} tag covered{how}")

    def uncover(self) -> None:
        with self._lock:
            for role in TAG_ROLES:
                self._camera.occlude(role, until=-math.inf)
        self._emit("camera", "tags uncovered")

    def set_board(self, shown: bool) -> None:
        """Hold the ChArUco board under the camera (for ``calibrate camera``), or take it away."""
        with self._lock:
            if shown and self._board_view is None:
                self._board_view = self._make_board_view()
            self.show_board = shown
        self._emit("camera", "ChArUco board in view" if shown else "ChArUco board taken away")

    def recenter(self) -> None:
        """Carry the robot back to the cage centre (what the user does when a search pauses)."""
        with self._lock:
            self._controls.recenter()
            self._apply_locked()
            self._offset = self._world.time - (time.monotonic() - self._t0)
            self.stats.recenters += 1
        self._emit("robot", "robot carried back to the cage centre")

    def truth(self) -> Pose:
        """The simulated robot's true pose (for tests and benchmarks), on physics time."""
        with self._lock:
            x, y, theta = self._world.pose()
            return Pose(x, y, theta, self._world.time)

    def physics_time(self) -> float:
        with self._lock:
            return float(self._world.time) if self._world is not None else 0.0

    def servo_report(self) -> tuple[LegReport, ...]:
        """What each leg's actuators are doing now."""
        with self._lock:
            states, powered = self._states.copy(), self._powered
        return self._legs(states, powered)

    def status_text(self) -> str:
        s = self.stats
        mean_late = s.late_sum / s.output_changes if s.output_changes else 0.0
        pose = self.truth()
        return (
            f"cable {'in' if self.plugged else 'OUT'}; {s.output_changes} output changes "
            f"(landed {1000 * mean_late:.1f} ms late on average, {1000 * s.late_max:.1f} max); "
            f"camera: {self.camera_clients} client(s), {s.frames_sent} frames sent, "
            f"{s.frames_dropped} dropped; robot at x {pose.x:+.3f} y {pose.y:+.3f} m, "
            f"theta {math.degrees(pose.theta):+.1f} deg"
        )

    # -- the servos ------------------------------------------------------------------------

    def _on_outputs(self, change: OutputChange) -> None:
        """A change of the board's outputs reaches the servos (from the log tail's thread)."""
        travel = self.config.travel_limit
        states, moving = self.wiring.states(change.pulses, travel)
        powered = tuple(change.pulses[s.channel] is not None for s in self.wiring.servos)
        with self._lock:
            world = self._world
            due = self._physics_at(change.t)
            world.advance_to(due, pace=False)
            late = max(0.0, float(world.time) - due)
            self._states, self._powered, self._moving = states, powered, moving
            self._apply_locked()
            self._last_change = time.monotonic()
            self.stats.output_changes += 1
            self.stats.late_sum += late
            self.stats.late_max = max(self.stats.late_max, late)
            if self._first_pulse is None and any(powered):
                self._first_pulse = self._last_change

    def _apply_locked(self) -> None:
        if any(self._moving):
            self._world.set_states(np.where(self._moving, self._states, 0.5))
        else:
            self._world.relax()

    def _legs(self, states: np.ndarray, powered: tuple[bool, ...]) -> tuple[LegReport, ...]:
        out = []
        for k, leg in enumerate(self.config.legs):
            idx = range(SERVOS_PER_LEG * k, SERVOS_PER_LEG * (k + 1))
            # What the actuator does: a dead one sits at its rest shape although it is driven.
            shown = tuple(
                None
                if not powered[i]
                else (0.5 if i in self.wiring.dead else round(float(states[i]), 3))
                for i in idx
            )
            name = None
            if all(s is not None for s in shown):
                for primitive, target in self.config.primitives[leg].items():
                    if all(
                        abs((s or 0.0) - t) <= PRIMITIVE_MATCH
                        for s, t in zip(shown, target, strict=True)
                    ):
                        name = primitive
                        break
            out.append(LegReport(leg, shown, name))
        return tuple(out)

    # -- threads ---------------------------------------------------------------------------

    def _guarded(self, target: Callable[[], None]) -> Callable[[], None]:
        def run() -> None:
            try:
                target()
            except HsagaitError as exc:
                self._fail(exc)
            except Exception as exc:  # a thread must not die silently
                self._fail(RigError(f"virtual robot: {type(exc).__name__}: {exc}"))

        return run

    def _fail(self, exc: HsagaitError) -> None:
        if self.error is None:
            self.error = exc
            self._emit("error", str(exc))
        self._stop.set()

    def _physics_at(self, t_wall: float) -> float:
        return t_wall - self._t0 + self._offset

    def _physics_loop(self) -> None:
        while not self._stop.wait(PHYSICS_INTERVAL):
            now = time.monotonic()
            with self._lock:
                target = self._physics_at(now)
                behind = target - float(self._world.time)
                self.stats.physics_behind_max = max(self.stats.physics_behind_max, behind)
                self._world.advance_to(target, pace=False)
            self._report_if_settled(now)
            self._check_board(now)

    def _report_if_settled(self, now: float) -> None:
        if now - self._last_change < REPORT_SETTLE:
            return
        report = self.servo_report()
        if report == self._reported:
            return
        self._reported = report
        self._emit("servos", "servos  " + " | ".join(leg.text() for leg in report))

    def _check_board(self, now: float) -> None:
        board = self._servo_board
        if board is None:
            return
        if board.tail_error is not None:
            raise RigError(
                f"virtual robot: reading the servo board's log failed: {board.tail_error}"
            )
        if board.plugged and not board.alive:
            raise RigError(
                f"virtual robot: the servo board process ended unexpectedly (log: {board.logs[-1]})"
            )
        after = self.faults.unplug_after
        if (
            after is not None
            and not self._unplug_done
            and self._first_pulse is not None
            and now >= self._first_pulse + after
        ):
            self._unplug_done = True
            threading.Thread(
                target=self._guarded(lambda: self.unplug(self.faults.unplug_for)),
                name="unplug",
                daemon=True,
            ).start()

    def _camera_loop(self) -> None:
        import cv2

        period = 1.0 / float(self._camera.fps)
        delay = self.faults.frame_delay
        pending: deque[tuple[float, float, bytes]] = deque()  # (send at, captured at, jpeg)
        index = 0
        next_tick = time.monotonic()
        while not self._stop.is_set():
            now = time.monotonic()
            while pending and pending[0][0] <= now:
                _, captured, held = pending.popleft()
                self._send(held, captured)
            if now >= next_tick:
                tick = next_tick
                next_tick = tick + period
                if next_tick < now:  # fell behind (CPU): skip ticks rather than burst
                    next_tick = now + period - (now - tick) % period
                if self._wanted() and self._rng.random() >= self.faults.drop_frames:
                    image = self._render(tick, index)
                    index += 1
                    ok, encoded = cv2.imencode(
                        ".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY]
                    )
                    if ok:
                        if delay > 0:
                            pending.append((tick + delay, tick, encoded.tobytes()))
                        else:
                            self._send(encoded.tobytes(), tick)
                elif self._wanted():
                    self.stats.frames_dropped += 1
            wake = next_tick if not pending else min(next_tick, pending[0][0])
            self._stop.wait(max(0.0, wake - time.monotonic()))

    def _wanted(self) -> bool:
        """Render only while someone watches (a stream client), to spare the CPU."""
        return self._slot.clients > 0

    def _render(self, tick: float, index: int) -> np.ndarray:
        with self._lock:
            self._world.advance_to(self._physics_at(tick), pace=False)
            x, y, theta = self._world.pose()
            t = float(self._world.time)
            board_view = self._board_view if self.show_board else None
        image = self._camera.render(Pose(x, y, theta, t), index)
        if board_view is not None:
            image = board_view.overlay(image, time.monotonic() - self._t0)
        self.stats.frames_rendered += 1
        return image

    def _send(self, jpeg: bytes, captured: float) -> None:
        self._slot.publish(jpeg)
        self.stats.frames_sent += 1
        self.stats.latency_max = max(self.stats.latency_max, time.monotonic() - captured)

    def _make_board_view(self) -> Any:
        from hsagait.virtual.charuco import BoardView

        return BoardView(self._camera, seed=self.faults.seed)

    # -- the link's lock -------------------------------------------------------------------

    def _take_link(self) -> None:
        """One virtual robot per link: a lock file beside it."""
        import fcntl  # POSIX, as the pty is

        try:
            self.link.parent.mkdir(parents=True, exist_ok=True)
            handle = open(self.link.with_name(f".{self.link.name}.lock"), "a+")  # noqa: SIM115
        except OSError as exc:
            raise RigError(
                f"{{link}}: cannot use {self.link} ({exc.strerror or exc}); choose a link in a "
                f"folder you can write",
                fields=("link",),
            ) from None
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.seek(0)
            owner = handle.read().strip() or "?"
            handle.close()
            raise RigError(
                f"{{link}}: another virtual robot (pid {owner}) serves {self.link}; stop it, or "
                f"give this one another link",
                fields=("link",),
            ) from None
        handle.seek(0)
        handle.truncate()
        handle.write(str(os.getpid()))
        handle.flush()
        self._lock_file = handle

    def _release_link(self) -> None:
        handle, self._lock_file = self._lock_file, None
        if handle is not None:
            with contextlib.suppress(OSError):
                handle.truncate(0)
            handle.close()

    def _emit(self, kind: str, text: str) -> None:
        if self.on_event is not None:
            self.on_event(Event(kind, text, time.monotonic() - self._t0))


def describe_wiring(wiring: Wiring) -> list[str]:
    """One line per actuator that differs from the packaged HSABot, and the faults."""
    lines = []
    default = default_wiring()
    for index in wiring.differs_from(default.servos):
        w, d = wiring.servos[index], default.servos[index]
        parts = []
        if w.channel != d.channel:
            parts.append(f"on channel {w.channel} (not {d.channel})")
        if w.direction != d.direction:
            parts.append("mounted reversed" if w.direction < 0 else "mounted forward")
        if w.pulse_us != d.pulse_us:
            parts.append(f"pulses {[round(p) for p in w.pulse_us]} us")
        lines.append(f"servo {index} ({servo_name(index)}): {', '.join(parts)}")
    for index in sorted(wiring.dead):
        lines.append(f"servo {index} ({servo_name(index)}): dead (never moves)")
    return lines


CONFIG_HEADER = """\
# hsagait config for the virtual HSABot (written by `hsagait virtual`).
# serial.port is the virtual robot's stable link, camera.device its camera stream; the
# camera intrinsics are the ones it renders with, the servo calibration its wiring's.
"""


def write_client_config(path: Path, data: dict[str, Any]) -> Path | None:
    """Write ``data`` as a user config at ``path`` (validated as the loader would, atomically;
    a file already there is kept in ``.history/``); return the kept copy, if any."""
    path = Path(path)
    check_folder(path, "{write_config}", ConfigError, fields=("write_config",))
    parse_config(merge(read_yaml(default_config_path(), ConfigError), data), str(path))
    kept = keep_previous(path, ConfigError)
    atomic_write_text(path, CONFIG_HEADER + dump_yaml(data))
    return kept
