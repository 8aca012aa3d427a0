"""``hsagait export``: a log written as an MCAP file or a rosbag2 folder, atomically.

The MCAP file is built in memory and written with :func:`hsagait.fileio.atomic_write_bytes`
(a replaced file kept in ``.history/``); the bag is written into a hidden folder beside its
destination and renamed into place when complete (rosbag2 never overwrites, so an existing
destination is refused).
"""

from __future__ import annotations

import io
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

from hsagait import fileio
from hsagait.errors import Choice
from hsagait.export.mcap_file import McapEvents
from hsagait.export.model import EXTRA, Event, ExportError
from hsagait.export.sources import read_events


class Format(Choice):
    """What ``export`` writes."""

    MCAP = "mcap"
    ROSBAG2 = "rosbag2"


MCAP_SUFFIX = ".mcap"


@dataclass(frozen=True)
class Exported:
    """What an export wrote: where, the log's kind, messages per topic."""

    path: Path
    kind: str
    counts: dict[str, int]
    truncated: bool
    backup: Path | None = None
    created: Path | None = None  # a folder made for it


def check_libraries(fmt: Format) -> None:
    """Refuse with the extra to install when a library the format needs is missing."""
    needed = ["mcap", "foxglove"] if fmt is Format.MCAP else ["rosbags", "numpy"]
    for name in needed:
        try:
            __import__(name)
        except ImportError:
            package = {"foxglove": "foxglove-sdk"}.get(name, name)
            raise ExportError(
                f"export needs {package}: install the '{EXTRA}' extra (pip install -e '.[{EXTRA}]')"
            ) from None


def default_destination(log: Path, fmt: Format) -> Path:
    """``LOG`` with ``.mcap`` for MCAP; ``LOG-rosbag2`` (a folder) for a bag."""
    log = Path(log)
    if fmt is Format.MCAP:
        return log.with_suffix(MCAP_SUFFIX)
    return log.with_name(f"{log.stem}-rosbag2")


def check_destination(to: Path, fmt: Format) -> Path | None:
    """Refuse a destination that cannot be written before reading anything; return a folder
    that was created for it."""
    label = f"{{to}} {to}"
    if fmt is Format.MCAP:
        if to.suffix.lower() != MCAP_SUFFIX:
            raise ExportError(f"{label}: an MCAP file must end in {MCAP_SUFFIX}", fields=("to",))
        return fileio.check_output_path(to, label, ExportError, fields=("to",))
    if to.exists():
        raise ExportError(
            f"{label}: already exists (a bag is never overwritten); remove it or give another",
            fields=("to",),
        )
    return fileio.check_output_path(to, label, ExportError, fields=("to",), history=False)


def write_mcap(events: list[Event], to: Path, keep: int) -> tuple[dict[str, int], Path | None]:
    buffer = io.BytesIO()
    sink = McapEvents(buffer)
    for event in events:
        sink.write(event)
    sink.finish()
    backup = fileio.keep_previous(to, ExportError, keep=keep)
    try:
        fileio.atomic_write_bytes(to, buffer.getvalue())
    except OSError as exc:
        raise ExportError(f"{to}: cannot write ({exc.strerror or exc})") from None
    return sink.counts, backup


def write_bag(events: list[Event], to: Path) -> dict[str, int]:
    from hsagait.export.rosbag_file import BagEvents

    folder = Path(tempfile.mkdtemp(prefix=f".{to.name}.", suffix=".tmp", dir=to.parent))
    staging = folder / to.name
    try:
        sink = BagEvents(staging)
        for event in events:
            sink.write(event)
        sink.close()
        os.rename(staging, to)
    except OSError as exc:
        raise ExportError(f"{to}: cannot write the bag ({exc.strerror or exc})") from None
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    return sink.counts


def export_log(
    log: Path, to: Path | None, fmt: Format, keep: int = fileio.HISTORY_VERSIONS
) -> Exported:
    """Write the log at ``log`` to ``to`` (default :func:`default_destination`) as ``fmt``."""
    check_libraries(fmt)
    to = Path(to) if to is not None else default_destination(log, fmt)
    created = check_destination(to, fmt)
    read = read_events(log)
    if fmt is Format.MCAP:
        counts, backup = write_mcap(read.events, to, keep)
    else:
        counts, backup = write_bag(read.events, to), None
    return Exported(to, read.kind, counts, read.truncated, backup, created)
