"""Figures as PNG files: matplotlib with the Agg backend, written atomically, the previous
file kept in ``.history/`` (the plots of traces, gait velocities and searches)."""

from __future__ import annotations

import io
from pathlib import Path
from types import ModuleType

from hsagait.errors import HsagaitError
from hsagait.fileio import HISTORY_VERSIONS, atomic_write_bytes, keep_previous

PNG = ".png"


def pyplot() -> ModuleType:
    """matplotlib.pyplot on the Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_png(
    fig: object, path: Path, error: type[HsagaitError], *, keep: int = HISTORY_VERSIONS
) -> Path | None:
    """Write ``fig`` to ``path`` as PNG, atomically; an existing file is first kept in
    ``.history/`` (the newest ``keep`` versions). Returns where it was kept (None if there
    was nothing). The image is cut to what the figure draws, legends and titles outside the
    axes included (``bbox_inches="tight"``), so nothing is clipped at its edges."""
    path = Path(path)
    buffer = io.BytesIO()
    fig.savefig(  # type: ignore[attr-defined]
        buffer, format="png", dpi=120, bbox_inches="tight", pad_inches=0.15
    )
    backup = keep_previous(path, error, keep=keep)
    try:
        atomic_write_bytes(path, buffer.getvalue())
    except OSError as exc:
        raise error(f"{path}: cannot write the plot ({exc.strerror or exc})") from None
    return backup
