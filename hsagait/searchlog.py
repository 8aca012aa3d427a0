"""The search log: one JSON object per line, appended, flushed and fsynced (docs/search.md).

Line 1 is the header (reward, robot identity, run parameters, start gait, rounds); then one
``evaluation`` line per finished evaluation, plus ``workspace``, ``round``, ``measure``,
``interrupted`` and ``done`` lines. A truncated last line (power cut, kill -9) is ignored
and cut off before appending; any other unreadable line makes the log corrupt.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

from hsagait.config import RobotConfig
from hsagait.errors import SearchError
from hsagait.gait import Pair
from hsagait.reward import Reward, reward_from_dict

LOG_FORMAT = 1
LOG_KIND = "hsagait-search-log"
Pairs = dict[str, Pair]
HEADER_EXTRAS = ("measure_cycles", "measure_repeats", "started_in")


def config_fingerprint(config: RobotConfig) -> str:
    """Hash of the robot description, leaving out what does not change the robot's motion.

    Left out: the rig kind and simulator seed (checked on their own, with a clearer
    message), wall-clock pacing, and the ``search`` section (a resumed search takes its run
    parameters from the log header, not the config).
    """
    raw = json.loads(json.dumps(config.raw, sort_keys=True, default=str))
    raw.pop("robot", None)
    raw.pop("search", None)
    sim = raw.get("sim")
    if isinstance(sim, dict):
        sim.pop("seed", None)
        sim.pop("realtime", None)
    text = json.dumps(raw, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def robot_identity(config: RobotConfig) -> dict[str, Any]:
    """Robot kind, seed (simulator only) and config fingerprint, as the header stores them."""
    return {
        "robot": config.robot,
        "seed": config.sim.seed if config.robot == "sim" else None,
        "config_fingerprint": config_fingerprint(config),
    }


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


@dataclass(frozen=True)
class LogHeader:
    """Everything needed to resume: what is searched, on which robot, with which parameters."""

    reward: Reward
    robot: str
    seed: int | None
    config_fingerprint: str
    cycles: int
    step_delay: float
    settle_time: float
    start: Pairs
    rounds: int
    legs: tuple[str, ...]
    primitives: tuple[str, ...]
    out: str
    command: str = "search"
    source_gait: str | None = None
    created: str = ""
    extra: dict[str, Any] = field(default_factory=dict)

    def path(self, logged: str) -> Path:
        """A path from the header: relative ones are taken from the folder the search started in.

        Logs written since ``started_in`` was recorded store absolute paths; an older log's
        relative path stays relative to the current folder.
        """
        path = Path(logged)
        base = self.extra.get("started_in")
        if not path.is_absolute() and isinstance(base, str) and base:
            path = Path(base) / path
        return path

    def to_dict(self) -> dict[str, Any]:
        return {
            "type": "header",
            "kind": LOG_KIND,
            "format": LOG_FORMAT,
            "command": self.command,
            "reward": self.reward.to_dict(),
            "robot": self.robot,
            "seed": self.seed,
            "config_fingerprint": self.config_fingerprint,
            "cycles": self.cycles,
            "step_delay": self.step_delay,
            "settle_time": self.settle_time,
            "start": pairs_to_json(self.start),
            "rounds": self.rounds,
            "legs": list(self.legs),
            "primitives": list(self.primitives),
            "out": self.out,
            "source_gait": self.source_gait,
            "created": self.created,
            **self.extra,
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], where: str) -> LogHeader:
        try:
            return cls(
                reward=reward_from_dict(data["reward"], where),
                robot=str(data["robot"]),
                seed=None if data["seed"] is None else int(data["seed"]),
                config_fingerprint=str(data["config_fingerprint"]),
                cycles=int(data["cycles"]),
                step_delay=float(data["step_delay"]),
                settle_time=float(data["settle_time"]),
                start=_pairs(data["start"], f"{where}: header field 'start'"),
                rounds=int(data["rounds"]),
                legs=tuple(str(x) for x in data["legs"]),
                primitives=tuple(str(x) for x in data["primitives"]),
                out=str(data["out"]),
                command=str(data.get("command", "search")),
                source_gait=data.get("source_gait"),
                created=str(data.get("created", "")),
                extra={k: data[k] for k in HEADER_EXTRAS if k in data},
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise SearchError(f"{where}: header is incomplete or invalid ({exc!r})") from None


@dataclass(frozen=True)
class LoggedEvaluation:
    """An evaluation read back from a log; ``reward`` is what the search replays."""

    number: int
    round: int
    index: int
    pairs: Pairs
    reward: float
    record: dict[str, Any]
    replayed: bool = True


@dataclass
class SearchLog:
    """A log read back: header, evaluations in order, and the other records."""

    path: Path
    header: LogHeader
    evaluations: list[LoggedEvaluation]
    records: list[dict[str, Any]]
    good_bytes: int  # length of the readable part (a truncated last line is cut off)
    truncated: bool

    @property
    def finished(self) -> bool:
        return any(r.get("type") == "done" for r in self.records)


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
    if head.get("format") != LOG_FORMAT:
        raise SearchError(
            f"{path}: search-log format {head.get('format')!r} is not supported; "
            f"this hsagait reads {LOG_FORMAT}"
        )
    header = LogHeader.from_dict(head, str(path))
    evaluations: list[LoggedEvaluation] = []
    for record in records[1:]:
        if record.get("type") != "evaluation":
            continue
        n = len(evaluations)
        try:
            ev = LoggedEvaluation(
                number=int(record["n"]),
                round=int(record["round"]),
                index=int(record["index"]),
                pairs=_pairs(record["gait"], f"{path}: evaluation {n}"),
                reward=float(record["reward"]),
                record=record,
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise SearchError(f"{path}: evaluation {n} is incomplete ({exc!r}): corrupt") from None
        if ev.number != n:
            raise SearchError(
                f"{path}: evaluation numbers jump from {n - 1} to {ev.number}: the log is corrupt"
            )
        evaluations.append(ev)
    return SearchLog(path, header, evaluations, records[1:], good_bytes, truncated)


def check_compatible(log: SearchLog, reward: Reward | None, identity: Mapping[str, Any]) -> None:
    """Refuse to resume with another reward, robot, seed or robot config; say which."""
    h = log.header
    where = f"{log.path}"
    if reward is not None and not reward.same_as(h.reward):
        raise SearchError(
            f"{where}: log is for reward {h.reward.describe()}, not {reward.describe()}; "
            "a resumed search keeps its logged settings: drop --reward/--coef to resume it"
        )
    if identity["robot"] != h.robot:
        raise SearchError(
            f"{where}: log was written on robot '{h.robot}', this is '{identity['robot']}'; "
            f"resume with --robot {h.robot}"
        )
    if h.robot == "sim" and identity.get("seed") != h.seed:
        raise SearchError(
            f"{where}: log was written on the simulator with seed {h.seed}, this is seed "
            f"{identity.get('seed')}; resume with --seed {h.seed} (or give no --seed)"
        )
    if identity["config_fingerprint"] != h.config_fingerprint:
        raise SearchError(
            f"{where}: log was written with another robot config (fingerprint "
            f"{h.config_fingerprint}, this config {identity['config_fingerprint']}); "
            "resume with the same --config"
        )


class LogWriter:
    """Appends records to a log, flushing and fsyncing each one."""

    def __init__(self, path: Path, handle: TextIO) -> None:
        self.path = path
        self._handle = handle

    @classmethod
    def create(cls, path: Path, header: LogHeader) -> LogWriter:
        """A new log (refuses to overwrite an existing file)."""
        path = Path(path)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            handle = open(path, "x", encoding="utf-8")  # noqa: SIM115 - kept open for appends
        except FileExistsError:
            raise SearchError(f"{path}: search log already exists; choose another --log") from None
        except OSError as exc:
            raise SearchError(f"{path}: cannot create search log ({exc.strerror or exc})") from None
        writer = cls(path, handle)
        writer.write(header.to_dict())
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

    def write(self, record: Mapping[str, Any]) -> None:
        try:
            self._handle.write(json.dumps(record, separators=(",", ":")) + "\n")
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
