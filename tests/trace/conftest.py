"""Trace tests run on the packaged config with a cage of their own: 0.75 m square, centred
on the table origin, 0.1 m margin (the fake rig's figures are written for it)."""

from __future__ import annotations

import dataclasses

import pytest

from hsagait.config import RobotConfig, WorkspaceConfig, load_config

CAGE = WorkspaceConfig(center=(0.0, 0.0), size=0.75, margin=0.1)


@pytest.fixture(scope="session")
def config() -> RobotConfig:
    return dataclasses.replace(load_config(search_cwd=False), workspace=CAGE)
