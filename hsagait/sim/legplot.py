"""The leg bench's figure: the measured and the simulated sweep side by side, as PNG."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hsagait.figures import PNG, pyplot, save_png
from hsagait.fileio import check_output_path
from hsagait.sim.legbench import LegBenchError, LegTable

MM = 1000.0
# The two angles that index a sweep's grid: channel 0 (one pair) and channel 2 (the other).
GRID_CHANNELS = (0, 2)


def check_plot_path(path: Path) -> Path | None:
    """Refuse a plot path that is not a .png or cannot be written, before the bench runs;
    return the folder created for it, if any."""
    path = Path(path)
    if path.suffix.lower() != PNG:
        raise LegBenchError(
            f"{{plot}}: {path} must end in {PNG} (the plot is a PNG image)", fields=("plot",)
        )
    return check_output_path(path, f"{{plot}} {path}", LegBenchError, fields=("plot",))


def plot_bench(table: LegTable, simulated: np.ndarray, path: Path) -> Path | None:
    """Draw the bend x (horizontal) against the extension -z (vertical), in mm, of the table
    and of ``simulated`` (n, 3, metres) side by side, on the same axes; each line joins the
    points that share channel 0's or channel 2's angle. Written atomically; returns where a
    previous file was kept (None if there was none)."""
    plt = pyplot()
    fig, axes = plt.subplots(
        1, 2, figsize=(12, 4.2), sharex=True, sharey=True, layout="constrained"
    )
    panels = (("measured", table.displacement), ("simulated", np.asarray(simulated)))
    for ax, (title, disp) in zip(axes, panels, strict=True):
        x, up = disp[:, 0] * MM, -disp[:, 2] * MM
        for channel, colour in zip(GRID_CHANNELS, ("tab:blue", "tab:orange"), strict=True):
            other = GRID_CHANNELS[1 - GRID_CHANNELS.index(channel)]
            for value in np.unique(table.angles[:, channel]):
                rows = np.flatnonzero(table.angles[:, channel] == value)
                rows = rows[np.argsort(table.angles[rows, other])]
                ax.plot(x[rows], up[rows], color=colour, lw=0.8, alpha=0.8)
        ax.plot(x, up, ".", color="black", ms=3)
        neutral = np.flatnonzero(np.all(table.angles == 90.0, axis=1))
        if len(neutral):
            ax.plot(x[neutral], up[neutral], "o", mfc="none", mec="red", ms=9, label="(90, 90)")
            ax.legend(loc="lower right", fontsize="small")
        ax.set_title(f"{title} ({len(table)} points)")
        ax.set_xlabel("bend x (mm)")
        ax.grid(True, alpha=0.3)
        ax.set_aspect("equal", adjustable="box")
    axes[0].set_ylabel("extension -z (mm)")
    fig.suptitle(
        f"{Path(table.name).name}: lines of equal channel-0 (blue) and channel-2 (orange) angle"
    )
    try:
        return save_png(fig, path, LegBenchError)
    finally:
        plt.close(fig)
