"""Property test of the whole command line (issue 33, item 20).

Every command of the app (walked from the Typer app itself, so a new command or option is
driven without a change here) is run in-process, each case in a fresh empty folder, with
arguments generated from each parameter's type: numbers (negative, huge, tiny, not a
number), paths that do not exist or cannot be written, empty, malformed, binary and huge
files, unknown names. Every case holds at least one argument that must be refused, so no
case starts a search or a trace. Each must end with a non-zero exit (1, or 2 for a usage
error), one line ``error: ...`` and nothing else on the terminal, no traceback, nothing
written in the working folder, a negative number never taken for an option, and within
:data:`CASE_SECONDS` (a bad input is refused before the robot moves).

No case starts a Rerun viewer (:func:`no_viewer`). Faults found and left to other changes are
listed in :data:`KNOWN`, each with strict-xfail examples. Hypothesis runs derandomized,
without shrinking, :data:`EXAMPLES` cases a command (``HSAGAIT_PROPERTY_EXAMPLES`` for more;
``HSAGAIT_PROPERTY_REPORT=FILE`` lists the failing cases there instead of failing).
"""

from __future__ import annotations

import gc
import os
import re
import signal
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from types import FrameType
from typing import Any
from unittest.mock import patch

import pytest
import typer
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from hsagait.cli.app import app
from tests.cli import runner

EXAMPLES = int(os.environ.get("HSAGAIT_PROPERTY_EXAMPLES", "14"))  # more: a deeper run
PROPERTY = settings(
    max_examples=EXAMPLES,
    derandomize=True,
    database=None,
    deadline=None,
    phases=(Phase.explicit, Phase.generate),  # no shrinking: the first failing case is shown
    suppress_health_check=list(HealthCheck),
)

ROOT: Any = typer.main.get_command(app)


def leaf_commands(command: Any, path: tuple[str, ...] = ()) -> Iterator[tuple[str, ...]]:
    """The command path of every command that runs (groups are walked, not run)."""
    subcommands = getattr(command, "commands", None)
    if subcommands is None:
        yield path
        return
    for name in sorted(subcommands):
        if not subcommands[name].hidden:
            yield from leaf_commands(subcommands[name], (*path, name))


def command_at(path: tuple[str, ...]) -> Any:
    command = ROOT
    for name in path:
        command = command.commands[name]
    return command


COMMANDS = list(leaf_commands(ROOT))

# --- the working folder of a case ---------------------------------------------------------

HUGE_BYTES = 5_000_000
GAIT_ROW = "- [" + ", ".join(["0.5"] * 16) + "]\n"


def _huge_yaml(path: Path) -> None:
    rows = HUGE_BYTES // len(GAIT_ROW) + 1
    path.write_text("name: huge\nsteps:\n" + GAIT_ROW * rows)


def _huge_csv(path: Path) -> None:
    row = "30,60,90,120,0.01,0.02,0.03\n"
    path.write_text(row * (HUGE_BYTES // len(row) + 1))


def _huge_polyline(path: Path) -> None:
    path.write_text("0.1,0.2\n" * (HUGE_BYTES // 8 + 1))


def _broken_folder(path: Path) -> None:
    path.mkdir()
    (path / "forward.yaml").write_text("legs: [1, 2\n  steps: }\n")


# Files every case's folder holds (small; made fresh for each case).
SMALL_FILES: dict[str, bytes] = {
    "empty.yaml": b"",
    "empty.csv": b"",
    "empty.jsonl": b"",
    "bad.yaml": b"legs: [1, 2\n  steps: }\n",  # malformed YAML
    "tabs.yaml": b"name: x\nlegs:\n\tA: [extend, extend]\n",  # a tab indents
    "twice.yaml": b"name: a\nname: b\n",  # a key given twice
    "list.yaml": b"- 1\n- 2\n",  # YAML, but not a mapping
    "unknown.yaml": b"nope: 1\n",  # a mapping of unknown fields
    "junk.bin": bytes(range(256)) * 4,  # binary, not UTF-8
    "bad.jsonl": b'{"not json\n',
    "bad.csv": b"x,y\nfoo,bar\n",
    "short.csv": b"0.1\n",
    "path.csv": b"0.0,0.0\n0.05,0.0\n",  # a valid polyline
}
SMALL_FOLDERS = ("emptydir",)
LAZY: dict[str, Callable[[Path], None]] = {
    "huge.yaml": _huge_yaml,
    "huge.csv": _huge_csv,
    "hugepath.csv": _huge_polyline,
    "brokendir": _broken_folder,
}
FIXTURES = {*SMALL_FILES, *SMALL_FOLDERS, *LAZY}


def make_folder(root: Path, args: list[str]) -> None:
    for name, data in SMALL_FILES.items():
        (root / name).write_bytes(data)
    for name in SMALL_FOLDERS:
        (root / name).mkdir()
    text = " ".join(args)
    for name, make in LAZY.items():
        if name in text:
            make(root / name)


def snapshot(root: Path) -> dict[str, tuple[bool, int, int]]:
    """Every path under ``root``: whether a folder, its size and its modification time."""
    out: dict[str, tuple[bool, int, int]] = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames + filenames:
            path = Path(dirpath, name)
            info = path.lstat()
            out[str(path.relative_to(root))] = (path.is_dir(), info.st_size, info.st_mtime_ns)
    return out


# --- argument values ----------------------------------------------------------------------


@dataclass(frozen=True)
class Value:
    """The tokens of one parameter's value and whether the value must be refused."""

    tokens: tuple[str, ...]
    bad: bool


def pool(good: tuple[str, ...], maybe: tuple[str, ...], bad: tuple[str, ...]) -> Any:
    """Values of one kind: ``good`` and ``maybe`` may be accepted, ``bad`` must be refused."""
    options = [st.sampled_from(bad).map(lambda v: Value((v,), True))]
    if good or maybe:
        options.append(st.sampled_from(good + maybe).map(lambda v: Value((v,), False)))
    return st.one_of(options)


def bad_only(values: tuple[str, ...]) -> Any:
    return st.sampled_from(values).map(lambda v: Value((v,), True))


NOT_A_NUMBER = ("abc", "", "nan", "NaN", "1,5", "0x10", "--")
INT_BAD = (*NOT_A_NUMBER, "1.5", "1e3")
INT_MAYBE = ("0", "-1", "-0", "+1", "9223372036854775808", "99999999999999999999999")
FLOAT_MAYBE = ("0", "-0", "-0.1", "-1", "1e308", "-1e308", "1e-320", "5e-324", "inf", "-inf")
UNKNOWN_NAMES = ("nope", "Ω", "", " ", "été", "zz-unknown")

# What a parameter must refuse beyond a bad number, by its name: counts are whole numbers
# >= 1; durations, sizes and rates are not negative. (A name not listed gets the generic
# values of its type only.)
COUNTS = {
    "cycles",
    "repeats",
    "rounds",
    "frames",
    "views",
    "min_views",
    "check_every",
    "measure_cycles",
    "measure_repeats",
    "columns",
    "rows",
}
NOT_NEGATIVE = {
    "size",
    "step_delay",
    "settle",
    "settle_time",
    "hold_s",
    "dpi",
    "square",
    "marker",
    "interval",
    "timeout",
    "duration",
    "age",
    "unplug_after",
    "unplug_for",
    "frame_delay",
    "drop_frames",
    "tolerance",
}
EXTRA_BAD: dict[str, tuple[str, ...]] = {
    "channel": ("16", "99", "-1"),
    "state": ("-1", "2", "1e308"),
    "drop_frames": ("2",),
    "x": ("1e308", "-1e308"),
    "y": ("1e308", "-1e308"),
    "budget": ("0", "-1", "1e400", "nope", ""),
}
GOOD_NAMES: dict[str, tuple[str, ...]] = {
    "robot": ("sim",),
    "reward": ("forward", "turn-left"),
    "method": ("model", "paper"),
    "controller": ("predictive", "threshold"),
    "placement": ("center", "table"),
    "plan": ("primary",),
    "source": ("sim",),
    "dictionary": ("DICT_5X5_100",),
    "cover_tag": ("robot",),
    "leg": ("A", "d"),
    "free": ("stroke",),
    "coef": ("a=1,e=-0.1",),
    "budget": ("196", "3m"),
    "reverse": ("A0", "3"),
    "swap": ("0,1",),
    "dead": ("B2",),
}
NAME_MAYBE = ("nope", "Ω", "N", "circle", "extend")  # names that one command or other knows

IN_FILE_BAD = (
    "nope",  # no such gait or file
    "missing.yaml",
    "missing/gait.yaml",
    "emptydir",
    "empty.yaml",
    "empty.csv",
    "empty.jsonl",
    "bad.yaml",
    "tabs.yaml",
    "twice.yaml",
    "list.yaml",
    "unknown.yaml",
    "junk.bin",
    "bad.jsonl",
    "bad.csv",
    "short.csv",
    "empty.yaml/x.yaml",
    "huge.yaml",
    "huge.csv",
    "hugepath.csv",
)
IN_FOLDER_BAD = ("missing", "empty.yaml", "junk.bin", "empty.yaml/sub")
OUT_FILE_BAD = ("empty.yaml/out.png", "junk.bin/sub/out.csv", "emptydir", ".")
OUT_FOLDER_BAD = ("empty.yaml", "junk.bin/sub")
INPUT_OPTIONS = {"resume", "hint", "wiring", "gaits"}
FOLDERS = {"folder", "gaits"}
CONFIG_BAD = (
    "missing.yaml",
    "emptydir",
    "bad.yaml",
    "tabs.yaml",
    "twice.yaml",
    "list.yaml",
    "junk.bin",
    "empty.yaml/x.yaml",
    "huge.yaml",
)
# Read by the commands that load the config (a command that needs none reads only its YAML).
CONFIG_MAYBE = ("empty.yaml", "unknown.yaml")


def numbers(param: Any, whole: bool) -> Any:
    name = param.name
    bad: tuple[str, ...] = INT_BAD if whole else NOT_A_NUMBER
    maybe: tuple[str, ...] = INT_MAYBE if whole else FLOAT_MAYBE
    if name in COUNTS:
        bad, maybe = (*bad, "0", "-1", "-0"), tuple(v for v in maybe if v not in ("0", "-1"))
    if name in NOT_NEGATIVE:
        bad, maybe = (*bad, "-1", "-1e308"), tuple(v for v in maybe if v not in ("-1", "-1e308"))
    extra = EXTRA_BAD.get(name, ())
    maybe = tuple(v for v in maybe if v not in extra)
    good = ("1", "2") if whole else ("0.1", "0.5", "1")
    return pool(tuple(v for v in good if v not in extra), maybe, (*bad, *extra))


def extension(param: Any) -> str:
    found = re.search(r"\.(png|csv|jsonl|yaml|rrd|mp4|tif)\b", getattr(param, "help", "") or "")
    return found.group(1) if found else "out"


def paths(param: Any) -> Any:
    name = param.name
    argument = param.param_type_name == "argument"
    if name in FOLDERS:
        return pool(("emptydir",), ("brokendir", "new/folder"), IN_FOLDER_BAD)
    if argument or name in INPUT_OPTIONS:
        good: tuple[str, ...] = ("forward", "backward") if "gait" in name else ()
        if name == "file":
            good = ("path.csv",)
        return pool(good, (), IN_FILE_BAD)
    if name.endswith("_dir"):
        return pool(("new/folder",), ("emptydir",), OUT_FOLDER_BAD)
    return pool((f"{name}.{extension(param)}", f"new/{name}.{extension(param)}"), (), OUT_FILE_BAD)


def names(param: Any) -> Any:
    good = GOOD_NAMES.get(param.name, ())
    bad = UNKNOWN_NAMES + EXTRA_BAD.get(param.name, ())
    if param.name == "view":  # a recording's name or "spawn": only an unwritable one is bad
        return pool(("x.rrd", "new/x.rrd"), (), ("empty.yaml/x.rrd", "junk.bin/x.rrd"))
    if param.name == "port":  # a serial port or URL: none of these is one
        return pool((), (), ("nope", "/dev/nope", "missing.yaml", "emptydir"))
    if param.name == "name":
        return pool((), NAME_MAYBE, UNKNOWN_NAMES[1:])
    return pool(good, (), bad)


def values(param: Any) -> Any:
    """The strategy of one parameter's values (a flag has none)."""
    annotation = param.type_descriptor.annotation
    inner = getattr(annotation, "__args__", None) or (annotation,)
    kind = inner[0]
    if kind is bool:
        return None
    if kind is int:
        one = numbers(param, whole=True)
    elif kind is float:
        one = numbers(param, whole=False)
    elif isinstance(kind, type) and issubclass(kind, Path):
        one = paths(param)
    else:
        one = names(param)
    count = param.nargs if param.nargs > 1 else 1
    if count > 1:  # a fixed number of values (--tolerance X Y THETA)
        return st.lists(one, min_size=count, max_size=count).map(
            lambda vs: Value(tuple(t for v in vs for t in v.tokens), any(v.bad for v in vs))
        )
    if param.nargs == -1:
        return st.lists(one, min_size=1, max_size=3).map(
            lambda vs: Value(tuple(t for v in vs for t in v.tokens), any(v.bad for v in vs))
        )
    return one


# --- a case -------------------------------------------------------------------------------


@dataclass(frozen=True)
class Case:
    path: tuple[str, ...]  # the command
    args: tuple[str, ...]
    positionals: tuple[str, ...]
    broken_local_config: bool = False  # a malformed ./hsagait.yaml in the folder

    def __str__(self) -> str:
        local = " (with a malformed ./hsagait.yaml)" if self.broken_local_config else ""
        shown = (repr(a) if not a or " " in a else a for a in self.args)
        return "hsagait " + " ".join(shown) + local


GENERIC_BAD = ("unknown option", "extra argument", "config", "local config")


@st.composite
def cases(draw: st.DrawFn, path: tuple[str, ...]) -> Case:
    """Arguments for the command at ``path``, at least one of them bad."""
    command = command_at(path)
    params = [p for p in command.params if p.expose_value]
    targets: list[Any] = [*(p for p in params if values(p) is not None), *GENERIC_BAD]
    broken = draw(st.sampled_from(targets))
    positionals: list[str] = []
    options: list[list[str]] = []
    bad = broken in ("unknown option", "extra argument", "local config")
    for param in params:
        strategy = values(param)
        if strategy is None:  # a flag: on, off or left out
            if draw(st.booleans()):
                options.append([draw(st.sampled_from(param.opts + param.secondary_opts))])
            continue
        if not (param.required or param is broken or draw(st.booleans())):
            continue
        value: Value = draw(strategy.filter(lambda v: v.bad) if param is broken else strategy)
        bad = bad or value.bad
        if param.param_type_name == "argument":
            positionals.extend(value.tokens)
            continue
        option = draw(st.sampled_from(param.opts))
        for _ in range(draw(st.integers(1, 2)) if param.multiple else 1):
            if param.nargs == 1 and option.startswith("--") and draw(st.booleans()):
                options.append([f"{option}={value.tokens[0]}"])
            else:
                options.append([option, *value.tokens])
    if broken == "unknown option":
        options.append([draw(st.sampled_from(["--nope", "--cycles-nope", "-Z"]))])
    elif broken == "extra argument":
        positionals.append(draw(st.sampled_from(["extra", "0.5", "missing.yaml"])))
    before: list[str] = []
    # A config file given (not with the malformed ./hsagait.yaml: a --config overrides it).
    if broken == "config" or (broken != "local config" and draw(st.integers(0, 4)) == 0):
        config = draw(st.sampled_from(CONFIG_BAD + (() if broken == "config" else CONFIG_MAYBE)))
        bad = bad or config in CONFIG_BAD
        flag = ["--config", config] if draw(st.booleans()) else [f"--config={config}"]
        if draw(st.booleans()):
            before = flag  # before the command, or after it (hoisted: hsagait.cli.app)
        else:
            options.append(flag)
    order = draw(st.permutations(range(len(options))))
    tail = [t for k in order for t in options[k]]
    tail = tail + positionals if draw(st.booleans()) else positionals + tail
    assert bad, (path, tail)
    return Case(path, (*before, *path, *tail), tuple(positionals), broken == "local config")


# --- running one --------------------------------------------------------------------------


class CaseTimeout(BaseException):
    """A case ran out of time (not an Exception: the CLI must not catch it)."""


class ViewerSpawned(BaseException):
    """A case started a Rerun viewer (none is started here: a test needs no display)."""


@contextmanager
def no_viewer() -> Iterator[None]:
    """Starting a Rerun viewer raises :class:`ViewerSpawned` instead."""
    try:
        import rerun
    except ImportError:  # no view extra: no viewer either
        yield
        return

    def spawn(*args: object, **kwargs: object) -> None:
        raise ViewerSpawned

    with patch.object(rerun.RecordingStream, "spawn", spawn), patch.object(rerun, "spawn", spawn):
        yield


@contextmanager
def time_limit(seconds: float) -> Iterator[None]:
    def expire(signum: int, frame: FrameType | None) -> None:
        raise CaseTimeout

    previous = signal.signal(signal.SIGALRM, expire)
    collecting = gc.isenabled()
    gc.disable()  # an exception raised in a gc callback is only reported, not raised
    signal.setitimer(signal.ITIMER_REAL, seconds, 0.2)  # and again, should one be lost
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
        if collecting:
            gc.enable()


CASE_SECONDS = 10.0  # generous for a loaded machine: refusing takes ~0.05 s
HUGE_SECONDS = 3.0  # issue 33 item 9: a huge file is refused up front, in well under 1 s
NEGATIVE_AS_OPTION = re.compile(r"No such option: -[0-9.]")
# Commands whose answer to a bad input is a report of checks, a line each (FAIL with its fix),
# not one error line.
REPORTS = {("doctor",)}


def faults(case: Case, known: tuple[KnownFault, ...] = ()) -> list[str]:
    """What went wrong when ``case`` ran in a fresh folder (nothing: it passed), leaving out
    what the ``known`` faults explain."""
    seconds = HUGE_SECONDS if "huge" in " ".join(case.args) else CASE_SECONDS
    home = Path.cwd()
    with tempfile.TemporaryDirectory(prefix="hsagait-case-") as name:
        folder = Path(name)
        make_folder(folder, list(case.args))
        if case.broken_local_config:
            (folder / "hsagait.yaml").write_bytes(SMALL_FILES["bad.yaml"])
        before = snapshot(folder)
        os.chdir(folder)
        start = time.monotonic()
        try:
            with time_limit(seconds), no_viewer():
                result = runner.invoke(app, list(case.args))
        except CaseTimeout:
            return [f"still running after {seconds:.0f} s: the bad input was not refused first"]
        except ViewerSpawned:
            return ["started a Rerun viewer before the bad input was refused"]
        finally:
            os.chdir(home)
        elapsed = time.monotonic() - start
        after = snapshot(folder)
    found: list[str] = []
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        found.append(f"uncaught {type(result.exception).__name__}: {result.exception}")
    if "Traceback" in result.output:
        found.append("a traceback in the output")
    if result.exit_code not in (1, 2):
        found.append(f"exit {result.exit_code} (want 1, or 2 for a usage error)")
    known = tuple(k for k in known if not k.commands or case.path in k.commands)
    notes = [k.notes for k in known if k.notes is not None]
    lines = [
        line
        for line in result.output.splitlines()
        if line.strip() and not any(n.match(line) for n in notes)
    ]
    one_line = len(lines) == 1 and lines[0].startswith("error: ")
    if not one_line and not any(case.args[: len(r)] == r for r in REPORTS):
        found.append(f"{len(lines)} lines of output, not one 'error: ...' line")
    if NEGATIVE_AS_OPTION.search(result.output) and not any(k.negative for k in known):
        found.append("a negative number taken for an option")
    leaving = [(k.leaves, k.files) for k in known if k.leaves is not None]
    written = sorted(
        p
        for p in before.keys() | after.keys()
        if before.get(p) != after.get(p)
        and not (
            p in after and any(left.match(p) and (after[p][0] or files) for left, files in leaving)
        )
    )
    if written:
        found.append(f"wrote in the working folder: {written[:6]}")
    if found:
        found.append(f"output {result.output.strip()[:300]!r}, {elapsed:.2f} s")
    return found


# --- known faults -------------------------------------------------------------------------


@dataclass(frozen=True)
class KnownFault:
    """A fault this test found that another change mends. The property does not run the
    cases it makes ``too_slow``, and does not fail a case on the ``notes`` lines it prints
    before the error, the empty folders it ``leaves`` (paths) or, when ``negative``, on a
    negative number taken for an option. Its ``examples`` run as strict xfails: once it is
    mended they pass, and the suite fails on the XPASS; then delete the entry."""

    name: str
    examples: tuple[tuple[str, ...], ...]
    too_slow: Callable[[Case], bool] = lambda case: False
    notes: re.Pattern[str] | None = None
    leaves: re.Pattern[str] | None = None
    negative: bool = False
    files: bool = False  # ``leaves`` files too, not only folders
    commands: tuple[tuple[str, ...], ...] = ()  # the commands it is seen in (none: any)


KNOWN: tuple[KnownFault, ...] = (
    KnownFault(
        "an output's missing folder is created, and said ('created folder new'), before the "
        "other checks refuse a bad input, and is left behind (fileio.check_output_path "
        "creates while it checks: search --out/--log, measure --plot, trace and goto --log "
        "and --plot, ...)",
        (
            ("measure", "forward", "--plot", "new/v.png", "--robot", "nope"),
            ("search", "--reward", "forward", "--out", "new/g.yaml", "--log", "empty.yaml/x"),
        ),
        notes=re.compile(r"created folder "),
        leaves=re.compile(r"new(/|$)"),
    ),
    KnownFault(
        "refine GAIT of the shipped library: the gaits folder for its copy is created before "
        "the search log's path is checked, and left behind when that is refused",
        (("refine", "forward", "--log", "empty.yaml/x.jsonl"),),
        leaves=re.compile(r"gaits(/|$)"),
        commands=(("refine",),),
    ),
)


# --- the property -------------------------------------------------------------------------

RUN: dict[tuple[str, ...], int] = {}


def command_id(path: tuple[str, ...]) -> str:
    return "-".join(path)


@pytest.mark.parametrize("path", COMMANDS, ids=command_id)
def test_every_command_refuses_bad_input_in_one_line(path: tuple[str, ...]) -> None:
    RUN[path] = 0
    report = os.environ.get("HSAGAIT_PROPERTY_REPORT")  # exploring: list each new fault there

    @PROPERTY
    @given(cases(path))
    def check(case: Case) -> None:
        if any(k.too_slow(case) for k in KNOWN):
            return
        RUN[path] += 1
        found = faults(case, KNOWN)
        if report:
            if found:
                with open(report, "a") as out:
                    out.write(f"{case}\n    " + "\n    ".join(found) + "\n")
            return
        assert not found, f"{case}: " + "; ".join(found)

    check()
    if report:
        with open(report, "a") as out:
            out.write(f"# {' '.join(path)}: {RUN[path]} cases\n")
    assert RUN[path] >= EXAMPLES // 3, f"only {RUN[path]} of {EXAMPLES} cases ran"


@pytest.mark.parametrize(
    "args",
    [
        pytest.param(args, marks=pytest.mark.xfail(strict=True, reason=fault.name))
        for fault in KNOWN
        for args in fault.examples
    ],
    ids=" ".join,
)
def test_a_known_fault_still_fails(args: tuple[str, ...]) -> None:
    path = next(p for p in COMMANDS if " ".join(p) in " ".join(args))
    case = Case(path, args, tuple(a for a in args if not a.startswith("--")))
    found = faults(case)
    assert not found, "; ".join(found)


def test_the_commands_are_walked_from_the_app() -> None:
    assert len(COMMANDS) >= 25
    assert {("goto",), ("trace", "letter"), ("servo", "jog"), ("calibrate", "board")} <= set(
        COMMANDS
    )
    assert all(command_at(path).params is not None for path in COMMANDS)


def test_a_config_that_cannot_be_read_is_refused_by_a_command_that_needs_none() -> None:
    # calibrate board never loads the config: it used to ignore a --config naming no file
    # (and a malformed ./hsagait.yaml) and write its image.
    for args, local in ((("--config", "missing.yaml"), False), ((), True)):
        found = faults(Case(("calibrate", "board"), (*args, "calibrate", "board"), (), local))
        assert not found, "; ".join(found)
