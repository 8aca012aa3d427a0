"""The search log: one JSON object per line, appended, flushed and fsynced (docs/search.md).

Line 1 is the header (the search's settings, field by field, and the robot and moment it ran
on; format ``LOG_FORMAT``, a format-1 log read through :func:`upgrade`); then one
``evaluation`` line per finished evaluation, plus ``workspace``, ``round``, ``measure``,
``resumed``, ``interrupted`` and ``done`` lines. Each kind of line is a typed record here,
written (``to_json``) and read back (``read_record``) in this one module. A truncated last
line (power cut, kill -9) is ignored and cut off before appending; any other unreadable line
makes the log corrupt.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import MISSING, dataclass, fields
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, ClassVar, TextIO, get_type_hints

from hsagait.config import RobotConfig, default_config_path, read_config_file
from hsagait.errors import SearchError, command_line
from hsagait.gait import Pair, Velocity
from hsagait.interfaces import Pose
from hsagait.reward import PRESETS, Reward, preset, reward_from_dict
from hsagait.rig import RigIdentity
from hsagait.search.settings import PAPER, SearchSettings

LOG_FORMAT = 2  # 1: until 2026-12-22 (read, and resumed when upgrade() allows)
LOG_KIND = "hsagait-search-log"
Pairs = dict[str, Pair]


# Config sections added after search logs began to record fingerprints: left out of the hash
# while they hold the packaged default, so that a log written before them (on the same robot)
# still resumes; a section changed from its default changes the fingerprint as any other.
LATER_SECTIONS = (
    ("sim", "leg"),
    ("sim", "faults"),
    ("adapt", "drift_context"),
    ("adapt", "damage"),
)


@functools.cache
def _packaged_raw() -> dict[str, Any]:
    return json.loads(json.dumps(read_config_file(default_config_path()), default=str))


def config_fingerprint(config: RobotConfig) -> str:
    """Hash of the robot description, leaving out what does not change the robot's motion.

    Left out: the rig kind and simulator seed (checked on their own, with a clearer
    message), wall-clock pacing, the ``files`` section (how many old versions are kept),
    the ``search`` section (a resumed search takes its run parameters from the log header,
    not the config), ``symmetry`` (it only chooses the hints, which the header holds) and
    each of ``LATER_SECTIONS`` while it is the packaged default.
    """
    raw = json.loads(json.dumps(config.raw, sort_keys=True, default=str))
    raw.pop("robot", None)
    raw.pop("search", None)
    raw.pop("files", None)
    raw.pop("symmetry", None)  # it only chooses hints, which the header records
    for section, key in LATER_SECTIONS:
        part, packaged = raw.get(section), _packaged_raw().get(section)
        if (
            isinstance(part, dict)
            and isinstance(packaged, dict)
            and part.get(key) == packaged.get(key)
        ):
            part.pop(key, None)
    sim = raw.get("sim")
    if isinstance(sim, dict):
        sim.pop("seed", None)
        sim.pop("realtime", None)
    text = json.dumps(raw, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def now_iso() -> str:
    """The time a record is written, UTC to the millisecond."""
    return datetime.now(timezone.utc).isoformat(timespec="milliseconds")


def pose_to_json(pose: Pose) -> list[float]:
    return [pose.x, pose.y, pose.theta, pose.t]


def _pairs(data: Any, where: str) -> Pairs:
    if not isinstance(data, Mapping):
        raise SearchError(f"{where}: expected a mapping leg -> [primitive, primitive]")
    out: Pairs = {}
    for leg, pair in data.items():
        if not isinstance(pair, (list, tuple)) or len(pair) != 2:
            raise SearchError(f"{where}.{leg}: expected two primitive names, got {pair!r}")
        out[str(leg)] = (str(pair[0]), str(pair[1]))
    return out


def pairs_to_json(pairs: Mapping[str, Pair]) -> dict[str, list[str]]:
    return {leg: [p[0], p[1]] for leg, p in pairs.items()}


@dataclass(frozen=True, kw_only=True)
class LogHeader(SearchSettings):
    """Everything needed to resume: the search's settings, and where and when they ran.

    Its JSON is the settings' and these fields, field by field (:func:`encode` and
    :func:`decode` by each field's type), so a new setting is logged and read back as it is.
    """

    robot: str
    seed: int | None
    config_fingerprint: str
    out: str  # the output gait file (absolute)
    created: str = ""
    started_in: str | None = None  # folder the search started in (relative paths' base)

    def path(self, logged: str) -> Path:
        """A path from the header: relative ones are taken from the folder the search started in.

        Logs written since ``started_in`` was recorded store absolute paths; an older log's
        relative path stays relative to the current folder.
        """
        path = Path(logged)
        if not path.is_absolute() and self.started_in:
            path = Path(self.started_in) / path
        return path

    def to_json(self) -> dict[str, Any]:
        head: dict[str, Any] = {"type": "header", "kind": LOG_KIND, "format": LOG_FORMAT}
        return head | {f.name: encode(getattr(self, f.name)) for f in fields(self)}

    @classmethod
    def from_json(cls, data: Mapping[str, Any], where: str) -> LogHeader:
        """The header of a format-``LOG_FORMAT`` log (:func:`upgrade` an older one first);
        a missing field takes its default."""
        hints = get_type_hints(cls)
        values: dict[str, Any] = {}
        for f in fields(cls):  # a value of the wrong type is refused by decode()
            if f.name not in data:
                if f.default is MISSING:
                    raise SearchError(
                        f"{where}: header is incomplete or invalid (no field '{f.name}')"
                    )
                continue
            values[f.name] = decode(
                hints[f.name], data[f.name], f"{where}: header field '{f.name}'"
            )
        return cls(**values)


def encode(value: object) -> object:
    """A header value as JSON: a reward as its coefficients, a gait as leg -> [a, b], a
    tuple as a list."""
    if isinstance(value, Reward):
        return value.to_dict()
    if isinstance(value, Mapping):
        return pairs_to_json(value)
    if isinstance(value, tuple):
        return [encode(v) for v in value]
    return value


def _whole(value: object, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or value != int(value):
        raise SearchError(f"{where} is {value!r}; expected a whole number")
    return int(value)


def _number(value: object, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SearchError(f"{where} is {value!r}; expected a number")
    return float(value)


def _text(value: object, where: str) -> str:
    if not isinstance(value, str):
        raise SearchError(f"{where} is {value!r}; expected text")
    return value


def _flag(value: object, where: str) -> bool:
    if not isinstance(value, bool):
        raise SearchError(f"{where} is {value!r}; allowed: true, false")
    return value


def _list(value: object, where: str) -> list[Any]:
    if not isinstance(value, list):
        raise SearchError(f"{where} is {value!r}; expected a list")
    return value


def _texts(value: object, where: str) -> tuple[str, ...]:
    items = _list(value, where)
    if not all(isinstance(v, str) for v in items):
        raise SearchError(f"{where} is {value!r}; expected a list of text")
    return tuple(items)


def _optional(read: Callable[[object, str], Any]) -> Callable[[object, str], Any]:
    return lambda value, where: None if value is None else read(value, where)


# How a header field of each type is read back (decode); a new type of setting adds a line.
DECODERS: dict[object, Callable[[object, str], Any]] = {
    int: _whole,
    float: _number,
    str: _text,
    bool: _flag,
    int | None: _optional(_whole),
    str | None: _optional(_text),
    tuple[str, ...]: _texts,
    Reward: lambda value, where: reward_from_dict(_mapping(value, where), where),
    Pairs: _pairs,
    tuple[Pairs, ...]: lambda value, where: tuple(_pairs(v, where) for v in _list(value, where)),
}


def _mapping(value: object, where: str) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise SearchError(f"{where} is {value!r}; expected a mapping")
    return value


def decode(kind: object, value: object, where: str) -> Any:
    """A header value of type ``kind`` from its JSON (refused with ``where`` if it is not one)."""
    return DECODERS[kind](value, where)


# Format 1 (until 2026-12-22) held the model's refinement rule ('sweep'): the current one,
# 'settled', or one of three older ones kept only so that their logs resumed. Format 2 runs
# the current rule only.
SETTLED = "settled"
FORMAT_1_SWEEPS = (SETTLED, "anchored", "confirmed", "single")


def upgrade(data: Mapping[str, Any], where: str) -> tuple[dict[str, Any], str | None]:
    """A header line of format 1 as format 2, and why its search cannot be resumed (None:
    it can: Algorithm 1's, or the model's with the current rule, ``settled``, and the
    ``restart`` field). Its gaits, rewards and settings still read (plot, view)."""
    head = dict(data)
    head.setdefault("method", PAPER)  # logs before methods existed: Algorithm 1
    if "hint_sources" not in head:  # a log from before 2026-12-21 names one file, or none
        old = head.pop("hint_source", None)
        head["hint_sources"] = [] if old is None else [old]
    sweep = head.pop("sweep", "single")  # a log without it predates the field
    if sweep not in FORMAT_1_SWEEPS:
        raise SearchError(
            f"{where}: header field 'sweep' is {sweep!r}; allowed: {', '.join(FORMAT_1_SWEEPS)}"
        )
    if head["method"] == PAPER:
        head.setdefault("restart", False)  # Algorithm 1 has no rule and no restarts
        return head, None
    if sweep != SETTLED:
        restart = head.get("restart", False)
        return head | {"restart": restart}, f"the model's '{sweep}' refinement rule"
    if "restart" not in head:
        return head | {"restart": False}, "the model without restarts"
    return head, None


@dataclass(frozen=True)
class EvaluationRecord:
    """One finished evaluation: the gait tried, the poses, the velocity and the reward.

    Read back, it is what a resumed search answers instead of evaluating again (its
    ``reward`` is all Algorithm 1 reads).
    """

    TYPE: ClassVar[str] = "evaluation"
    n: int
    round: int
    index: int
    pairs: Pairs
    reward: float
    leg: str | None = None
    candidate: Pair | None = None
    start: list[float] | None = None  # x, y, theta, t
    end: list[float] | None = None
    velocity: list[float] | None = None  # m, m, rad per cycle, body frame at start
    velocity_bl: list[float] | None = None  # BL, BL, rad per cycle
    best_reward: float | None = None
    best_pairs: Pairs | None = None
    improved: bool | None = None
    wall: float | None = None  # s of wall time the evaluation took
    time: str = ""
    phase: str = "tree"  # the method's phase (Algorithm 1: tree; the model: explore, race)

    def to_json(self) -> dict[str, Any]:
        return {
            "type": self.TYPE,
            "n": self.n,
            "round": self.round,
            "index": self.index,
            "leg": self.leg,
            "candidate": None if self.candidate is None else list(self.candidate),
            "gait": pairs_to_json(self.pairs),
            "start": self.start,
            "end": self.end,
            "velocity": self.velocity,
            "velocity_bl": self.velocity_bl,
            "reward": self.reward,
            "best_reward": self.best_reward,
            "best_gait": None if self.best_pairs is None else pairs_to_json(self.best_pairs),
            "improved": self.improved,
            "wall": self.wall,
            "time": self.time,
            "phase": self.phase,
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any], where: str) -> EvaluationRecord:
        candidate = data.get("candidate")
        best = data.get("best_gait")
        return cls(
            n=int(data["n"]),
            round=int(data["round"]),
            index=int(data["index"]),
            pairs=_pairs(data["gait"], where),
            reward=float(data["reward"]),
            leg=data.get("leg"),
            candidate=None if candidate is None else (str(candidate[0]), str(candidate[1])),
            start=data.get("start"),
            end=data.get("end"),
            velocity=data.get("velocity"),
            velocity_bl=data.get("velocity_bl"),
            best_reward=data.get("best_reward"),
            best_pairs=None if best is None else _pairs(best, f"{where}: best_gait"),
            improved=data.get("improved"),
            wall=data.get("wall"),
            time=str(data.get("time", "")),
            phase=str(data.get("phase", "tree")),
        )


@dataclass(frozen=True)
class WorkspaceRecord:
    """A workspace pause: why, where, how the robot came back; the evaluation it cut, if any."""

    TYPE: ClassVar[str] = "workspace"
    action: str  # 'recenter' (the rig did it) or 'user'
    reason: str
    pose: list[float] | None
    distance: float | None
    margin: float
    time: str = ""
    cut: dict[str, list[float]] | None = None  # start, end, velocity of the cut evaluation

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "type": self.TYPE,
            "action": self.action,
            "reason": self.reason,
            "pose": self.pose,
            "distance": self.distance,
            "margin": self.margin,
            "time": self.time,
        }
        if self.cut is not None:
            out["cut"] = self.cut
        return out

    @classmethod
    def from_json(cls, data: Mapping[str, Any], where: str) -> WorkspaceRecord:
        return cls(
            action=str(data["action"]),
            reason=str(data["reason"]),
            pose=data.get("pose"),
            distance=data.get("distance"),
            margin=float(data["margin"]),
            time=str(data.get("time", "")),
            cut=data.get("cut"),
        )


@dataclass(frozen=True)
class RoundRecord:
    """A finished round of Algorithm 1: its start gait and reward, its result."""

    TYPE: ClassVar[str] = "round"
    round: int
    start: Pairs
    start_reward: float | None
    pairs: Pairs
    reward: float

    def to_json(self) -> dict[str, Any]:
        return {
            "type": self.TYPE,
            "round": self.round,
            "start": pairs_to_json(self.start),
            "start_reward": self.start_reward,
            "gait": pairs_to_json(self.pairs),
            "reward": self.reward,
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any], where: str) -> RoundRecord:
        return cls(
            round=int(data["round"]),
            start=_pairs(data["start"], where),
            start_reward=data.get("start_reward"),
            pairs=_pairs(data["gait"], where),
            reward=float(data["reward"]),
        )


@dataclass(frozen=True)
class MeasureRecord:
    """The final gait's re-measured velocity."""

    TYPE: ClassVar[str] = "measure"
    velocity: Velocity
    time: str = ""

    def to_json(self) -> dict[str, Any]:
        return {"type": self.TYPE, "velocity": self.velocity.to_dict(), "time": self.time}

    @classmethod
    def from_json(cls, data: Mapping[str, Any], where: str) -> MeasureRecord:
        v = data["velocity"]
        return cls(
            velocity=Velocity(
                mean=_triple(v["mean"]),
                std=None if v.get("std") is None else _triple(v["std"]),
                cycles=int(v["cycles"]),
                repeats=int(v.get("repeats", 1)),
                step_delay=v.get("step_delay"),
            ),
            time=str(data.get("time", "")),
        )


@dataclass(frozen=True)
class ResumedRecord:
    """A resumed session starts here, after ``after`` logged evaluations."""

    TYPE: ClassVar[str] = "resumed"
    after: int
    time: str = ""

    def to_json(self) -> dict[str, Any]:
        return {"type": self.TYPE, "time": self.time, "after": self.after}

    @classmethod
    def from_json(cls, data: Mapping[str, Any], where: str) -> ResumedRecord:
        return cls(after=int(data["after"]), time=str(data.get("time", "")))


@dataclass(frozen=True)
class InterruptedRecord:
    """The session stopped (Ctrl-C or an error) after ``after`` evaluations; resumable."""

    TYPE: ClassVar[str] = "interrupted"
    after: int
    reason: str
    time: str = ""

    def to_json(self) -> dict[str, Any]:
        return {"type": self.TYPE, "after": self.after, "reason": self.reason, "time": self.time}

    @classmethod
    def from_json(cls, data: Mapping[str, Any], where: str) -> InterruptedRecord:
        return cls(
            after=int(data["after"]), reason=str(data["reason"]), time=str(data.get("time", ""))
        )


@dataclass(frozen=True)
class DoneRecord:
    """The search finished and wrote ``out`` (the previous file kept as ``backup``), or, when
    the gait already at ``out`` re-measured better, wrote the new gait to ``candidate`` and
    left ``out`` as it was."""

    TYPE: ClassVar[str] = "done"
    out: str
    backup: str | None
    pairs: Pairs
    reward: float
    time: str = ""
    candidate: str | None = None

    def to_json(self) -> dict[str, Any]:
        return {
            "type": self.TYPE,
            "out": self.out,
            "backup": self.backup,
            "candidate": self.candidate,
            "gait": pairs_to_json(self.pairs),
            "reward": self.reward,
            "time": self.time,
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any], where: str) -> DoneRecord:
        return cls(
            out=str(data["out"]),
            backup=data.get("backup"),
            pairs=_pairs(data["gait"], where),
            reward=float(data["reward"]),
            time=str(data.get("time", "")),
            candidate=data.get("candidate"),
        )


Record = (
    EvaluationRecord
    | WorkspaceRecord
    | RoundRecord
    | MeasureRecord
    | ResumedRecord
    | InterruptedRecord
    | DoneRecord
)
RECORD_TYPES: dict[str, Any] = {
    cls.TYPE: cls
    for cls in (
        EvaluationRecord,
        WorkspaceRecord,
        RoundRecord,
        MeasureRecord,
        ResumedRecord,
        InterruptedRecord,
        DoneRecord,
    )
}


def _triple(value: Sequence[Any]) -> tuple[float, float, float]:
    a, b, c = (float(v) for v in value)
    return (a, b, c)


def read_record(data: Mapping[str, Any], where: str) -> Record | None:
    """A typed record from one log line; None for a line type this hsagait does not know."""
    cls = RECORD_TYPES.get(str(data.get("type")))
    if cls is None:
        return None
    try:
        record: Record = cls.from_json(data, where)
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise SearchError(f"{where} is incomplete ({exc!r}): the log is corrupt") from None
    return record


@dataclass
class SearchLog:
    """A log read back: header, evaluations in order, and every record in order."""

    path: Path
    header: LogHeader
    evaluations: list[EvaluationRecord]
    records: list[Record]
    good_bytes: int  # length of the readable part (a truncated last line is cut off)
    truncated: bool
    legacy: str | None = None  # what an older log holds that this hsagait no longer runs

    @property
    def finished(self) -> bool:
        return any(isinstance(r, DoneRecord) for r in self.records)

    def check_resumable(self) -> None:
        """Refuse to resume a log whose search this hsagait no longer runs, saying what to do."""
        if self.legacy is None:
            return
        h = self.header
        out = h.path(h.out)
        reward, field = _reward_setting(h.reward)
        again = (
            command_line("search", "{reward}", reward, "{out}", out)
            if field == "reward"
            else command_line("search", "{coef}", reward, "{out}", out)
        )
        refine = (
            f", or refine the gait there: {command_line('refine', out)}" if out.exists() else ""
        )
        raise SearchError(
            f"{self.path}: a search of an older hsagait (log format 1: {self.legacy}) that "
            "this one no longer runs, so it cannot be resumed; start a new search: "
            f"{again}{refine}",
            fields=(field, "out"),
        )


def _reward_setting(reward: Reward) -> tuple[str, str]:
    """How to search for ``reward`` again: its preset (``reward``), else its coefficients
    (``coef``); the value and the setting."""
    if reward.name in PRESETS and reward.same_as(preset(reward.name)):
        return reward.name, "reward"
    return ",".join(f"{k}={v:g}" for k, v in reward.coefficients.items() if v != 0), "coef"


def read_log(path: Path) -> SearchLog:
    """Read a search log; refuse a missing, foreign or corrupt one with the reason."""
    path = Path(path)
    try:
        blob = path.read_bytes()
    except FileNotFoundError:
        raise SearchError(f"{path}: search log not found") from None
    except IsADirectoryError:
        raise SearchError(f"{path}: is a folder, expected a search log (.jsonl)") from None
    except OSError as exc:
        raise SearchError(f"{path}: cannot read ({exc.strerror or exc})") from None
    lines = blob.split(b"\n")
    # Everything after the last newline is an unfinished line (or empty).
    complete, tail = lines[:-1], lines[-1]
    truncated = bool(tail.strip())
    good_bytes = len(blob) - len(tail)
    records: list[dict[str, Any]] = []
    for number, raw in enumerate(complete, start=1):
        if not raw.strip():
            continue
        try:
            record = json.loads(raw.decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError):
            # Each record is written as one line with its newline, so a torn write leaves
            # only an unterminated tail (ignored above); a bad terminated line is corruption.
            if number == 1:
                raise SearchError(
                    f"{path}: not an hsagait search log (line 1 is not JSON)"
                ) from None
            raise SearchError(
                f"{path}: line {number} is not valid JSON: the log is corrupt"
            ) from None
        if not isinstance(record, dict):
            raise SearchError(f"{path}: line {number}: expected a JSON object: the log is corrupt")
        records.append(record)
    if not records:
        raise SearchError(f"{path}: empty search log (no header line)")
    head = records[0]
    if head.get("type") != "header" or head.get("kind") != LOG_KIND:
        raise SearchError(f"{path}: not an hsagait search log (line 1 is not a search-log header)")
    legacy = None
    if head.get("format") == 1:
        head, legacy = upgrade(head, str(path))
    elif head.get("format") != LOG_FORMAT:
        raise SearchError(
            f"{path}: search-log format {head.get('format')!r} is not supported; "
            f"this hsagait reads 1 and {LOG_FORMAT}"
        )
    header = LogHeader.from_json(head, str(path))
    evaluations: list[EvaluationRecord] = []
    typed: list[Record] = []
    for number, data in enumerate(records[1:], start=2):
        is_evaluation = data.get("type") == EvaluationRecord.TYPE
        where = (
            f"{path}: evaluation {len(evaluations)}" if is_evaluation else f"{path}: line {number}"
        )
        record = read_record(data, where)
        if record is None:
            continue
        typed.append(record)
        if isinstance(record, EvaluationRecord):
            n = len(evaluations)
            if record.n != n:
                raise SearchError(
                    f"{path}: evaluation numbers jump from {n - 1} to {record.n}: "
                    "the log is corrupt"
                )
            evaluations.append(record)
    return SearchLog(path, header, evaluations, typed, good_bytes, truncated, legacy)


def check_compatible(
    log: SearchLog, reward: Reward | None, identity: RigIdentity, fingerprint: str
) -> None:
    """Refuse to resume with another reward, robot, seed or robot config; say which."""
    h = log.header
    where = f"{log.path}"
    if reward is not None and not reward.same_as(h.reward):
        raise SearchError(
            f"{where}: log is for reward {h.reward.describe()}, not {reward.describe()}; "
            "a resumed search keeps its logged settings: drop {reward}/{coef} to resume it",
            fields=("reward", "coef"),
        )
    if identity.robot != h.robot:
        raise SearchError(
            f"{where}: log was written on robot '{h.robot}', this is '{identity.robot}'; "
            f"resume with {{robot}} {h.robot}",
            fields=("robot",),
        )
    if identity.seed != h.seed:
        raise SearchError(
            f"{where}: log was written on the simulator with seed {h.seed}, this is seed "
            f"{identity.seed}; resume with {{seed}} {h.seed} (or give no {{seed}})",
            fields=("seed",),
        )
    if fingerprint != h.config_fingerprint:
        raise SearchError(
            f"{where}: log was written with another robot config (fingerprint "
            f"{h.config_fingerprint}, this config {fingerprint}); "
            "resume with the same {config}",
            fields=("config",),
        )


class LogWriter:
    """Appends records to a log, flushing and fsyncing each one."""

    def __init__(self, path: Path, handle: TextIO) -> None:
        self.path = path
        self._handle = handle

    @classmethod
    def create(cls, path: Path, header: LogHeader, *, unique: bool = False) -> LogWriter:
        """A new log, created exclusively (never overwriting a file). With ``unique`` (a
        default name) a name already taken, by a search started at the same moment, gets
        a ``-1``, ``-2``, ... suffix instead; the writer's ``path`` is the name used."""
        path = Path(path)
        name = path
        for k in range(1, 1000):
            try:
                name.parent.mkdir(parents=True, exist_ok=True)
                handle = open(name, "x", encoding="utf-8")  # noqa: SIM115 - kept open
                break
            except FileExistsError:
                if not unique:
                    raise SearchError(
                        f"{path}: search log already exists; choose another {{log}}",
                        fields=("log",),
                    ) from None
                name = path.with_name(f"{path.stem}-{k}{path.suffix}")
            except OSError as exc:
                raise SearchError(
                    f"{name}: cannot create search log ({exc.strerror or exc})"
                ) from None
        else:
            raise SearchError(
                f"{path}: cannot find a free search log name; give {{log}} FILE", fields=("log",)
            )
        writer = cls(name, handle)
        writer.write(header)
        return writer

    @classmethod
    def append_to(cls, log: SearchLog) -> LogWriter:
        """Continue an existing log, cutting off a truncated last line first."""
        try:
            handle = open(log.path, "r+", encoding="utf-8")  # noqa: SIM115
            handle.seek(log.good_bytes)
            handle.truncate()
        except OSError as exc:
            raise SearchError(f"{log.path}: cannot append ({exc.strerror or exc})") from None
        return cls(log.path, handle)

    def write(self, record: Record | LogHeader) -> None:
        """Append one record (flushed and fsynced before this returns)."""
        self._write(record.to_json())

    def _write(self, data: Mapping[str, Any]) -> None:
        try:
            self._handle.write(json.dumps(data, separators=(",", ":")) + "\n")
            self._handle.flush()
            os.fsync(self._handle.fileno())
        except OSError as exc:
            raise SearchError(
                f"{self.path}: cannot write search log ({exc.strerror or exc})"
            ) from None

    def close(self) -> None:
        if not self._handle.closed:
            self._handle.close()

    def __enter__(self) -> LogWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
