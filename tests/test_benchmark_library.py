"""benchmarks/library.py: how it picks the shipped ``-robust`` gaits and writes them."""

from __future__ import annotations

import json
import sys
from collections.abc import Iterator
from pathlib import Path
from types import ModuleType

import pytest

from hsagait.config import RobotConfig
from hsagait.gait import gait_from_pairs, load_gait, save_gait
from hsagait.reward import preset
from tests.conftest import REPO


@pytest.fixture
def library(monkeypatch: pytest.MonkeyPatch) -> Iterator[ModuleType]:
    monkeypatch.syspath_prepend(str(REPO / "benchmarks"))
    import library as module  # benchmarks/library.py (it imports search_quality beside it)

    yield module
    sys.modules.pop("library", None)


def _candidate(library: ModuleType, name: str, leg_a: str = "extend") -> object:
    pairs = (("A", (leg_a, name)), ("B", ("neutral", "neutral")))
    return library.Candidate(Path(f"{name}.yaml"), 1, pairs)


def test_the_first_pick_is_the_best_mean_then_what_adds_most_where_it_walks_badly(
    library: ModuleType,
) -> None:
    best, twin, other = (_candidate(library, n) for n in ("contract", "tilt_left", "tilt_back"))
    fractions = {
        best: [1.0, 1.0, 0.4],  # mean 0.8
        twin: [0.95, 0.95, 0.45],  # second by mean, but good where best is
        other: [0.5, 0.5, 1.0],  # worst by mean, good where best is not
    }
    picks = library.pick(fractions, 2)
    assert [c for c, _ in picks] == [best, other]
    assert [round(cover, 6) for _, cover in picks] == [0.8, 1.0]
    assert [c for c, _ in library.pick(fractions, 5)] == [best, other, twin]  # at most all


def test_values_are_measured_once_and_read_back_from_the_cache(
    library: ModuleType, monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    measured: list[tuple[int, str]] = []

    def fake_value(job: tuple[int, str, object]) -> float:
        measured.append(job[:2])
        return float(job[0])

    class Serial:
        def map(self, f, jobs, chunksize: int = 1):  # type: ignore[no-untyped-def]
            return map(f, jobs)

    monkeypatch.setattr(library, "value", fake_value)
    pairs = (("A", ("extend", "contract")),)
    cache = tmp_path / "values.json"
    jobs = [(11, "forward", pairs), (12, "forward", pairs)]
    assert library.values(Serial(), jobs, cache) == {jobs[0]: 11.0, jobs[1]: 12.0}
    assert library.values(Serial(), [*jobs, (13, "forward", pairs)], cache)[jobs[1]] == 12.0
    assert measured == [(11, "forward"), (12, "forward"), (13, "forward")]
    assert len(json.loads(cache.read_text())) == 3


def test_install_writes_the_picks_in_order_and_keeps_a_shipped_pick_it_replaces(
    library: ModuleType, monkeypatch: pytest.MonkeyPatch, tmp_path: Path, config: RobotConfig
) -> None:
    gaits, run = tmp_path / "package" / "gaits", tmp_path / "run"
    gaits.mkdir(parents=True)
    (run / "logs").mkdir(parents=True)
    monkeypatch.setattr(library, "LIBRARY", gaits)
    names = config.primitive_names

    def write(path: Path, k: int, log: str | None) -> dict[str, tuple[str, str]]:
        pairs = {leg: (names[k], names[(k + i) % len(names)]) for i, leg in enumerate(config.legs)}
        gait = gait_from_pairs(config, pairs, name=path.stem, reward=preset("left").to_dict())
        gait.provenance["seed"] = k
        if log is not None:
            gait.provenance["log"] = log
        save_gait(gait, path)
        return pairs

    shipped = write(gaits / "left.yaml", 0, None)
    old = write(gaits / "left-robust.yaml", 1, None)
    gone = write(gaits / "left-robust2.yaml", 2, None)
    new = write(run / "gaits-left.yaml", 3, "logs/new.jsonl")
    (run / "logs" / "new.jsonl").write_text("new log\n")

    def candidate(path: Path, pairs: dict[str, tuple[str, str]], source: Path | None) -> object:
        return library.Candidate(path, None if source is None else 7, tuple(pairs.items()), source)

    picks = [
        candidate(run / "gaits-left.yaml", new, run),
        candidate(gaits / "left.yaml", shipped, None),  # a hint already: not written again
        candidate(gaits / "left-robust.yaml", old, None),  # moves to -robust2
    ]
    written = library.install(picks, "left")
    assert written == [gaits / "left-robust.yaml", gaits / "left-robust2.yaml"]
    first, second = (load_gait(p, config) for p in written)
    assert (dict(first.legs), dict(second.legs)) == (new, old)
    assert (first.name, second.name) == ("left-robust", "left-robust2")
    # The search logs stay in the work folder: a shipped gait names none.
    assert "log" not in first.provenance and first.provenance["seed"] == 3
    assert first.online is None
    assert sorted(p.name for p in gaits.iterdir()) == [
        "left-robust.yaml",
        "left-robust2.yaml",
        "left.yaml",
    ]
    assert (run / "logs" / "new.jsonl").read_text() == "new log\n"
    assert gone != old and not (gaits / "left-robust3.yaml").exists()  # the stale -robust2
