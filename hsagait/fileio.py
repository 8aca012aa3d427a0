"""File I/O: YAML reading with one-line errors, atomic writes, previous versions, output-path
checks and output locks."""

from __future__ import annotations

import contextlib
import errno
import fcntl
import functools
import io
import math
import os
import re
import shutil
import stat
import tempfile
import time
from collections.abc import Iterator, Mapping, Sequence
from datetime import datetime
from pathlib import Path
from typing import Any

import yaml

from hsagait.errors import HsagaitError


class DuplicateKey(yaml.YAMLError):
    """A mapping gives the same key twice (PyYAML would silently keep the last)."""

    def __init__(self, key: Any, first: yaml.Mark | None, again: yaml.Mark | None) -> None:
        self.problem = f"key {key!r} given twice" + (
            f" (first on line {first.line + 1})" if first is not None else ""
        )
        self.problem_mark = again
        super().__init__(self.problem)


class _StrictLoader(yaml.SafeLoader):
    """The safe loader, refusing a mapping that gives a key twice."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen: dict[Any, yaml.Node] = {}
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue
            key = self.construct_object(key_node, deep=True)
            try:
                first = seen.get(key)
            except TypeError:  # an unhashable key: the base class reports it
                break
            if first is not None:
                raise DuplicateKey(key, first.start_mark, key_node.start_mark)
            seen[key] = key_node
        return super().construct_mapping(node, deep=deep)


# The numbers a person writes that YAML 1.1 (PyYAML) reads as text: YAML 1.2's floats (its core
# schema: 1e-1, 1E3, +.5, -.5, 1.0e3). Read as floats by every YAML hsagait reads, and quoted
# when a text that looks like one is written (dump_yaml), so that it reads back as text.
_FLOAT_12 = re.compile(
    r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
    r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$"
)
_StrictLoader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT_12, list("-+0123456789."))


class _Dumper(yaml.SafeDumper):
    """The safe dumper, quoting a text :class:`_StrictLoader` would read as a number."""


_Dumper.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT_12, list("-+0123456789."))

# The largest file hsagait reads as YAML (gaits, configs and paths are a few kB). PyYAML reads
# some 100 kB a second and takes ~200 times the file's size in memory, so a bigger file (a
# log or a data file given by mistake) is refused before it is read, not minutes later.
MAX_YAML_BYTES = 200_000


def load_yaml_text(text: str) -> Any:
    """Parse YAML text safely, refusing duplicate keys (:class:`DuplicateKey`); YAML 1.2's
    floats are floats (``1e-1``, ``.5``, ``+.5``)."""
    return yaml.load(text, Loader=_StrictLoader)


def _size(n: int) -> str:
    return f"{n / 1e6:.1f} MB" if n >= 1e6 else f"{n / 1e3:.0f} kB"


def read_yaml_text(path: Path, error: type[HsagaitError], limit: int = MAX_YAML_BYTES) -> str:
    """The text of a file to be read as YAML; ``error`` naming the file if it is missing, a
    folder, unreadable, not UTF-8, or larger than ``limit`` bytes (checked before reading)."""
    path, data = Path(path), b""
    try:
        with path.open("rb") as handle:
            size = os.fstat(handle.fileno()).st_size
            if size <= limit:
                data = handle.read(limit + 1)  # a device or a pipe has no size to stat
        if size > limit or len(data) > limit:
            shown = _size(size) if size > limit else f"more than {_size(limit)}"
            raise error(
                f"{path}: {shown}, larger than any file hsagait reads as YAML (limit "
                f"{_size(limit)}); is it the right file?"
            )
        return data.decode("utf-8")
    except FileNotFoundError:
        raise error(f"{path}: file not found") from None
    except IsADirectoryError:
        raise error(f"{path}: is a folder, expected a YAML file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise error(f"{path}: cannot read ({exc.__class__.__name__}: {exc})") from None


def read_yaml(path: Path, error: type[HsagaitError]) -> Any:
    """Parse a YAML file; raise ``error`` with the file and line on any problem (a key given
    twice included; a file larger than :data:`MAX_YAML_BYTES` refused unread)."""
    text = read_yaml_text(path, error)
    try:
        return load_yaml_text(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        if isinstance(exc, DuplicateKey):
            raise error(f"{path}:{where}: {problem}; give each key once") from None
        raise error(f"{path}:{where}: YAML syntax error: {problem}") from None


_WHERE_PART = re.compile(r"([^.\[\]]+)|\[(\d+)\]")


def yaml_line(path: Path, where: str) -> int | None:
    """The line (1-based) of the YAML node a message names as ``field 'where'`` (dotted keys
    and ``[n]`` items: ``velocity.mean``, ``steps[2]``) in the file at ``path``; None if the
    file cannot be read or has no such node."""
    try:
        node = yaml.compose(Path(path).read_text(encoding="utf-8"), Loader=yaml.SafeLoader)
    except (OSError, UnicodeDecodeError, yaml.YAMLError):
        return None
    line: int | None = None
    for key, index in _WHERE_PART.findall(where):
        if isinstance(node, yaml.MappingNode) and key:
            found = next(((k, v) for k, v in node.value if k.value == key), None)
            if found is None:
                return None
            line, node = found[0].start_mark.line + 1, found[1]  # the key's line
        elif isinstance(node, yaml.SequenceNode) and index and int(index) < len(node.value):
            node = node.value[int(index)]
            line = node.start_mark.line + 1
        else:
            return None
    return line


def check_folder(
    path: Path, label: str, error: type[HsagaitError], *, fields: tuple[str, ...] = ()
) -> None:
    """Raise ``error`` ("<label>: folder F does not exist") unless ``path``'s folder exists;
    ``fields`` are the settings ``label`` names as ``{field}`` (hsagait.errors)."""
    folder = Path(path).parent
    if not folder.is_dir():
        raise error(f"{label}: folder {folder} does not exist", fields=fields)


def _probe(folder: Path) -> None:
    """Create and remove a file in ``folder`` (the one sure test that it is writable)."""
    fd, probe = tempfile.mkstemp(prefix=".hsagait-probe-", dir=folder)
    os.close(fd)
    os.unlink(probe)


def check_output_path(
    path: Path,
    label: str,
    error: type[HsagaitError],
    *,
    fields: tuple[str, ...] = (),
    create: bool = True,
    history: bool = True,
) -> Path | None:
    """Make sure a file can be written at ``path`` before any work starts.

    Refused (``error``, one line beginning with ``label``; ``fields`` are the settings it
    names as ``{field}``): ``path`` is a folder; its folder is a file, missing (with
    ``create=False``) or cannot be created; the folder is not writable; or, when ``path``
    exists and ``history`` is true, its previous version could not be kept in
    ``.history/``. A missing folder is created (with ``create``) and returned, so the
    caller can say so; else None.
    """
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if path.is_dir():
        raise error(f"{label}: {path} is a folder; give a file name in it", fields=fields)
    created: Path | None = None
    if not folder.is_dir():
        if folder.exists():
            raise error(f"{label}: {folder} is a file, not a folder", fields=fields)
        if not create:
            raise error(f"{label}: folder {folder} does not exist", fields=fields)
        missing = folder
        while not missing.parent.exists() and missing.parent != missing:
            missing = missing.parent
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise error(
                f"{label}: cannot create folder {folder} ({exc.strerror or exc})", fields=fields
            ) from None
        created = missing
    try:
        _probe(folder)
    except OSError as exc:
        raise error(
            f"{label}: folder {folder} is not writable ({exc.strerror or exc})", fields=fields
        ) from None
    kept = folder / HISTORY_FOLDER
    if history and path.is_file():
        try:
            kept.mkdir(exist_ok=True)
            _probe(kept)
        except OSError as exc:
            raise error(
                f"{label}: cannot keep the previous version of {path} in {kept} "
                f"({exc.strerror or exc})",
                fields=fields,
            ) from None
    return created


def check_writable(path: Path, label: str, error: type[HsagaitError]) -> None:
    """Raise ``error`` (one line beginning with ``label``) unless a file could be written at
    ``path`` (atomically, as :func:`atomic_write_bytes` does) with its missing folders made;
    nothing is left behind: the nearest folder that exists is probed."""
    folder = Path(path).parent if str(Path(path).parent) else Path(".")
    while not folder.exists() and folder.parent != folder:
        folder = folder.parent
    if not folder.is_dir():
        raise error(f"{label}: {folder} is a file, not a folder")
    try:
        _probe(folder)
    except OSError as exc:
        raise error(f"{label}: folder {folder} is not writable ({exc.strerror or exc})") from None


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically: temp file in the same folder, fsync, rename.

    A symlink is followed (its target is replaced, the link kept); the file keeps the mode
    of the one it replaces, and a new file gets the usual umask-based mode (mkstemp alone
    would make every file private to its owner).
    """
    path = Path(os.path.realpath(path))
    try:
        mode = stat.S_IMODE(path.stat().st_mode)
    except FileNotFoundError:
        mode = 0o666 & ~_umask()
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fchmod(handle.fileno(), mode)
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_text(path: Path, text: str) -> None:
    """:func:`atomic_write_bytes` for UTF-8 text."""
    atomic_write_bytes(path, text.encode("utf-8"))


def _umask() -> int:
    current = os.umask(0)
    os.umask(current)
    return current


HISTORY_FOLDER = ".history"  # previous versions of files hsagait overwrites, beside them
HISTORY_VERSIONS = 20  # versions kept per file (config files.history_versions)
_STAMP = "%Y%m%d-%H%M%S"


def history_path(path: Path, tag: str = "") -> Path:
    """A new name ``<folder>/.history/<stem>.<time>[-k][.<tag>]<suffix>`` for a copy of
    ``path`` (the folder is not created)."""
    path = Path(path)
    history = path.parent / HISTORY_FOLDER
    stamp = datetime.now().strftime(_STAMP)
    extra = f".{tag}" if tag else ""
    # After the copies of this second, never in a gap that pruning left (order = age).
    same = [p for p in history_versions(path) if p.name.startswith(f"{path.stem}.{stamp}")]
    k = len(same) and 1 + max(_index(p, path.stem, stamp) for p in same)
    backup = history / f"{path.stem}.{stamp}{f'-{k}' if k else ''}{extra}{path.suffix}"
    while backup.exists():
        k += 1
        backup = history / f"{path.stem}.{stamp}-{k}{extra}{path.suffix}"
    return backup


def _index(copy: Path, stem: str, stamp: str) -> int:
    rest = copy.name[len(f"{stem}.{stamp}") :]
    digits = rest[1:].split(".")[0] if rest.startswith("-") else ""
    return int(digits) if digits.isdigit() else 0


def history_versions(path: Path) -> list[Path]:
    """The copies of ``path`` in its ``.history/`` folder, oldest first."""
    path = Path(path)
    history = path.parent / HISTORY_FOLDER
    pattern = re.compile(
        re.escape(path.stem)
        + r"\.(\d{8}-\d{6})(?:-(\d+))?(?:\.[A-Za-z0-9_-]+)?"
        + re.escape(path.suffix)
        + "$"
    )
    found: list[tuple[str, int, Path]] = []
    with contextlib.suppress(OSError):
        for entry in history.iterdir():
            match = pattern.match(entry.name)
            if match and entry.is_file():
                found.append((match.group(1), int(match.group(2) or 0), entry))
    return [p for _, _, p in sorted(found)]


def prune_history(path: Path, keep: int) -> list[Path]:
    """Remove all but the newest ``keep`` copies of ``path`` in ``.history/``; return those
    removed (best effort: a copy that cannot be removed stays)."""
    versions = history_versions(path)
    removed = []
    for old in versions[: max(len(versions) - keep, 0)]:
        with contextlib.suppress(OSError):
            old.unlink()
            removed.append(old)
    return removed


def keep_previous(
    path: Path,
    error: type[HsagaitError] = HsagaitError,
    *,
    keep: int = HISTORY_VERSIONS,
    tag: str = "",
) -> Path | None:
    """Copy an existing ``path`` to ``<folder>/.history/<stem>.<time>[-k]<suffix>`` before it
    is overwritten, keeping the newest ``keep`` copies; return the copy, or None if there
    was nothing to keep."""
    path = Path(path)
    if not path.is_file():
        return None
    history = path.parent / HISTORY_FOLDER
    try:
        history.mkdir(exist_ok=True)
        backup = history_path(path, tag)
        shutil.copy2(path, backup)
    except OSError as exc:
        raise error(
            f"{path}: cannot keep the previous version in {history} "
            f"({exc.strerror or exc}); nothing was overwritten"
        ) from None
    prune_history(path, keep)
    return backup


def write_markdown_section(path: Path, heading: str, body: str, title: str) -> None:
    """Put ``body`` under ``## heading`` in the Markdown file at ``path``, atomically: the
    section's old text (up to the next ``## `` heading) is replaced, or the section appended;
    a missing file starts as ``# title`` (how benchmarks write their figures into docs/)."""
    path = Path(path)
    text = path.read_text(encoding="utf-8") if path.exists() else f"# {title}\n"
    section = f"## {heading}\n\n{body}\n"
    pattern = re.compile(rf"^## {re.escape(heading)}\n.*?(?=^## |\Z)", re.S | re.M)
    if pattern.search(text):
        text = pattern.sub(lambda _: section + "\n", text, count=1).rstrip() + "\n"
    else:
        text = text.rstrip() + "\n\n" + section
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, text)


LOCK_POLL = 0.02  # s between attempts while an output lock is held by another run
# s a short read-modify-write of a file (a gait's online estimate, say) waits for another
# command's: two plays ending at once are merged in turn, neither dropped.
WRITE_WAIT = 10.0


class OutputLock:
    """An exclusive claim on an output file for one run: ``<file>.lock`` next to it, locked
    with ``flock`` (released by the kernel if the process dies, so a stale lock file from a
    killed run never blocks) and holding the owner's pid for the message."""

    def __init__(self, path: Path, handle: int, lock: Path) -> None:
        self.path = path
        self._fd = handle
        self.lock = lock

    @classmethod
    def acquire(
        cls, path: Path, label: str, error: type[HsagaitError], *, wait: float = 0.0
    ) -> OutputLock:
        """Claim ``path``; ``error`` (naming the pid holding it) if another run has it still
        after ``wait`` seconds (0: at once; a short read-modify-write waits its turn)."""
        path = Path(path)
        lock = path.with_name(path.name + ".lock")
        deadline = time.monotonic() + wait
        changed = 0
        while True:
            try:
                fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
            except OSError as exc:
                raise error(f"{label}: cannot create {lock} ({exc.strerror or exc})") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                owner = _read_pid(fd)
                os.close(fd)
                if exc.errno not in (errno.EAGAIN, errno.EACCES):
                    raise error(f"{label}: cannot lock {lock} ({exc.strerror or exc})") from None
                if time.monotonic() < deadline:
                    time.sleep(LOCK_POLL)
                    continue
                who = f"process {owner}" if owner else "another process"
                waited = f" (waited {wait:g} s)" if wait > 0 else ""
                raise error(
                    f"{label}: {path} is being written by {who} (lock {lock}){waited}; wait "
                    "for it to finish or choose another output file"
                ) from None
            # The holder before us may have removed the file after we opened it: only a lock
            # on the file still at that name counts.
            try:
                same = os.stat(lock).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if same:
                os.ftruncate(fd, 0)
                os.write(fd, f"{os.getpid()}\n".encode())
                return cls(path, fd, lock)
            os.close(fd)
            changed += 1
            if changed >= 10 and time.monotonic() >= deadline:
                raise error(f"{label}: cannot lock {lock}: it keeps changing")

    def release(self) -> None:
        if self._fd < 0:
            return
        with contextlib.suppress(OSError):
            self.lock.unlink()
        os.close(self._fd)
        self._fd = -1

    def __enter__(self) -> OutputLock:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


def _read_pid(fd: int) -> int | None:
    try:
        text = os.pread(fd, 32, 0).decode(errors="replace").strip()
        return int(text) if text else None
    except (OSError, ValueError):
        return None


@contextlib.contextmanager
def output_locks(
    paths: list[Path], label: str, error: type[HsagaitError]
) -> Iterator[list[OutputLock]]:
    """Hold :class:`OutputLock` on each of ``paths`` for the ``with`` block."""
    with contextlib.ExitStack() as stack:
        yield [stack.enter_context(OutputLock.acquire(p, label, error)) for p in paths]


def update_yaml_document(text: str, data: Mapping[Any, Any]) -> str:
    """The YAML document ``text`` (a mapping, or empty) changed to hold exactly ``data``.

    For files people also edit by hand: a ruamel.yaml round trip keeps the comments, key
    order and layout; keys whose value is unchanged keep their text, changed ones are
    replaced, new ones appended (lists of scalars in flow style), missing ones removed.
    A document that is not a mapping is replaced by a plain dump of ``data``.
    """
    from ruamel.yaml import YAML
    from ruamel.yaml.comments import CommentedMap
    from ruamel.yaml.error import YAMLError as RuamelError

    rt = YAML(typ="rt")
    rt.preserve_quotes = True
    rt.width = 100
    _register_float()
    try:
        doc = rt.load(text) if text.strip() else None
    except RuamelError:
        doc = None
    if doc is None:
        doc = CommentedMap()
    if not isinstance(doc, CommentedMap):
        return dump_yaml(dict(data))
    _sync(doc, data)
    buffer = io.StringIO()
    rt.dump(doc, buffer)
    return buffer.getvalue()


def _float_text(value: float) -> str:
    """``value`` as YAML 1.1 reads a float (PyYAML, which reads these files, needs a dot in
    the mantissa, which ``repr`` leaves out: ruamel.yaml's own ``1e-10`` reads back as text;
    ``repr`` signs the exponent itself)."""
    if math.isnan(value):
        return ".nan"
    if math.isinf(value):
        return ".inf" if value > 0 else "-.inf"
    text = repr(value)
    mantissa, e, exponent = text.partition("e")
    if "." not in mantissa:
        mantissa += ".0"
    return mantissa + e + exponent


def _represent_float(representer: Any, value: float) -> Any:
    return representer.represent_scalar("tag:yaml.org,2002:float", _float_text(value))


@functools.cache
def _register_float() -> None:
    """Floats as :func:`_float_text` writes them, once (add_representer sets the round-trip
    representer class for the whole process, not one YAML instance)."""
    from ruamel.yaml.representer import RoundTripRepresenter

    RoundTripRepresenter.add_representer(float, _represent_float)


_TOP_KEY = re.compile(r"([A-Za-z_][\w-]*)\s*:(\s|$)")


def set_yaml_key(text: str, key: str, value: Any, after: Sequence[str] = ()) -> str:
    """The YAML mapping document ``text`` with its top-level ``key`` set to ``value``, every
    other line left exactly as it was: the key's block (its line and the indented lines
    under it) is replaced, or a new block goes right after the block of the first of
    ``after`` the document has (else at the end). The result is checked by reading it back;
    a document this cannot edit (not a block mapping, say) is written out anew from its
    data (the layout normalised, the values kept)."""
    data = load_yaml_text(text) if text.strip() else {}
    if not isinstance(data, dict):
        raise ValueError("the document is not a mapping")
    expected = dict(data)
    expected[key] = value
    block = dump_yaml({key: value})
    try:
        spliced = _splice(text, key, block, after)
        if spliced is not None and load_yaml_text(spliced) == expected:
            return spliced
    except yaml.YAMLError:
        pass
    anchor = key if key in data else next((a for a in after if a in data), None)
    ordered: dict[Any, Any] = {}
    for k, v in data.items():
        if k != key:
            ordered[k] = v
        if k == anchor:
            ordered[key] = value
    ordered.setdefault(key, value)
    return dump_yaml(ordered)


def _splice(text: str, key: str, block: str, after: Sequence[str]) -> str | None:
    """``text`` with the top-level block of ``key`` replaced by ``block`` (see
    :func:`set_yaml_key`); None if ``text`` is not a plain block mapping."""
    lines = text.splitlines(keepends=True)
    if lines and not lines[-1].endswith("\n"):
        lines[-1] += "\n"
    starts: list[tuple[int, str]] = []
    for i, line in enumerate(lines):
        if not line.strip() or line.startswith(("#", " ", "\t")):
            continue
        if starts and (line.startswith("- ") or line.rstrip() == "-"):
            continue  # an item of the key's list written unindented (as PyYAML writes it)
        match = _TOP_KEY.match(line)
        if match is None:
            return None  # a flow mapping, a document marker, a list: not ours to splice
        starts.append((i, match.group(1)))

    def block_of(name: str) -> tuple[int, int] | None:
        for k, (i, found) in enumerate(starts):
            if found == name:
                end = starts[k + 1][0] if k + 1 < len(starts) else len(lines)
                while end > i + 1 and (
                    not lines[end - 1].strip() or lines[end - 1].startswith("#")
                ):
                    end -= 1  # blank lines and comments before the next key stay with it
                return i, end
        return None

    own = block_of(key)
    if own is not None:
        i, end = own
        return "".join([*lines[:i], block, *lines[end:]])
    anchor = next((b for b in (block_of(a) for a in after) if b is not None), None)
    at = anchor[1] if anchor is not None else len(lines)
    return "".join([*lines[:at], block, *lines[at:]])


def _sync(target: Any, new: Mapping[Any, Any]) -> None:
    for key in [k for k in target if k not in new]:
        del target[key]
    for key, value in new.items():
        if key in target:
            old = target[key]
            if isinstance(old, Mapping) and isinstance(value, Mapping):
                _sync(old, value)
                continue
            if old == value and type(old) is not bool and type(value) is not bool:
                continue  # unchanged: keep its text (quotes, number format, comment)
            if type(old) is bool and old is value:
                continue
        target[key] = _fresh(value)


def _fresh(value: Any) -> Any:
    from ruamel.yaml.comments import CommentedMap, CommentedSeq

    if isinstance(value, Mapping):
        out = CommentedMap()
        for k, v in value.items():
            out[k] = _fresh(v)
        return out
    if isinstance(value, (list, tuple)):
        seq = CommentedSeq(_fresh(v) for v in value)
        if all(not isinstance(v, (Mapping, list, tuple)) for v in value):
            seq.fa.set_flow_style()
        return seq
    return value


def dump_yaml(data: Any) -> str:
    """Dump plain data as block-style YAML, keys in insertion order."""
    return yaml.dump(data, Dumper=_Dumper, sort_keys=False, default_flow_style=None, width=100)
