"""Saved figures hold everything they draw: a legend or title outside the axes is inside the
PNG, not clipped at its edge (issue 33)."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from hsagait.errors import TraceError
from hsagait.figures import pyplot, save_png


def clipped_edges(png: bytes) -> list[str]:
    """The edges of a PNG where something drawn touches the border (not background)."""
    image = pyplot().imread(io.BytesIO(png), format="png")[:, :, :3]
    inked = (image < 0.9).any(axis=2)
    edges = {"left": inked[:, 0], "right": inked[:, -1], "top": inked[0], "bottom": inked[-1]}
    return [name for name, edge in edges.items() if np.any(edge)]


def test_a_legend_outside_the_axes_is_saved_whole(tmp_path: Path) -> None:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(4, 3))
    try:
        ax.plot([0, 1], [0, 1], label="a long label that reaches far past the figure's edge")
        ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0)
        ax.set_title("a title wider than the axes it stands over, by quite a long way")
        save_png(fig, tmp_path / "f.png", TraceError)
    finally:
        plt.close(fig)
    png = (tmp_path / "f.png").read_bytes()
    assert clipped_edges(png) == []
    width = pyplot().imread(io.BytesIO(png), format="png").shape[1]
    assert width > 4 * 120  # grown to hold the legend, not cut at the figure's 4 inches
