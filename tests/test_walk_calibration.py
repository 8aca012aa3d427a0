"""benchmarks/walk_calibration.py: --set changes a sim key as the config would; it prints."""

from __future__ import annotations

import importlib.util
import sys
from types import ModuleType

import pytest

from tests.conftest import REPO


def _load() -> ModuleType:
    path = REPO / "benchmarks" / "walk_calibration.py"
    spec = importlib.util.spec_from_file_location("bench_walk_calibration", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_set_changes_one_sim_key_and_is_validated(config):
    bench = _load()
    changed = bench.with_setting(config, "sim.leg.time_constant=0.3")
    changed = bench.with_setting(changed, "sim.leg.strength=[0.9, 0.9, 1, 1]")
    assert changed.sim.leg.time_constant == 0.3 and changed.sim.leg.strength == (0.9, 0.9, 1, 1)
    assert bench.with_setting(config, "sim.noise=0").sim.noise == 0.0
    assert changed.sim.leg.stroke == config.sim.leg.stroke
    for bad in ("sim.leg.time_constant=5", "sim.leg.nope=1", "leg.stroke=1", "sim.leg.stroke"):
        with pytest.raises(ValueError, match="--set"):
            bench.with_setting(config, bad)


def test_it_prints_the_speeds_and_the_bench_line(monkeypatch, capsys, tmp_path):
    monkeypatch.chdir(tmp_path)
    argv = ["walk_calibration.py", "--robots", "0", "--cycles", "1"]
    monkeypatch.setattr(sys, "argv", argv)
    _load().main()
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("robot 0: hand-crafted +")
    assert lines[1].startswith("median +") and "over 1 robots" in lines[1]
    assert lines[2] == "leg bench all: RMS 7.33 mm, max 15.09 mm"
    assert list(tmp_path.iterdir()) == []
