"""Runs in the formats robotics labs use: MCAP (Foxglove) and rosbag2 (the optional
``export`` extra: mcap, foxglove-sdk, rosbags; docs/export.md).

- :mod:`~hsagait.export.model`: the topics and the events on them, format-free
- :mod:`~hsagait.export.sources`: a search log, pose log or track CSV read as events
- :mod:`~hsagait.export.mcap_file`: events as MCAP with Foxglove's schemas
- :mod:`~hsagait.export.rosbag_file`: events as a ROS 2 bag with standard messages
- :mod:`~hsagait.export.convert`: ``hsagait export``, written atomically
- :mod:`~hsagait.export.record`: a run recorded to MCAP as it goes
- ``layouts/``: Foxglove layouts for a search and a trace (:func:`layout_path`)
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from hsagait.export.convert import Exported, Format, default_destination, export_log
from hsagait.export.model import EXTRA, ExportError

LAYOUTS = ("search", "trace")


def layout_path(kind: str) -> Path:
    """The shipped Foxglove layout for a search or a trace (package data)."""
    return Path(str(resources.files("hsagait.export").joinpath("layouts").joinpath(f"{kind}.json")))


__all__ = [
    "EXTRA",
    "LAYOUTS",
    "ExportError",
    "Exported",
    "Format",
    "default_destination",
    "export_log",
    "layout_path",
]
