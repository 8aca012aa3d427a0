"""Gaits for any robot: the shipped ``gaits/<preset>-robust.yaml`` (docs/benchmarks.md, *The
shipped library*).

The six ``gaits/<preset>.yaml`` were searched on simulated robot 0 and are the search's best
first guesses there; on another robot a gait that walks well on most robots is a better one.
This script searches the six presets on other simulated robots, twice each (``hsagait search
--reward all --seed S --rounds 3``: from a copy of the shipped library, so with its hints, and
from scratch with ``--no-hint``, for other basins; each with its log), values every gait the
searches wrote on every one of those robots (as ``search_quality.py`` values gaits: 5 places
x 5 evaluations, ground truth) and, for each preset, picks the gait with the best mean
fraction of the best gait on each robot. ``--install`` writes the picks as
``gaits/<preset>-robust.yaml`` with their logs in ``gaits/logs/``; the search tries them as
hints too (docs/search.md, *Hints*). Keep these robots apart from ``search_quality.py``'s
(1-10), which judges the search with these hints.

    python benchmarks/library.py --seeds 11,12,13,14,15,16,17,18,19,20 --work /tmp/lib
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import subprocess
import sys
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path

import search_quality as sq

from hsagait.gait import Pair, load_gait, save_gait
from hsagait.reward import PRESETS, preset

LIBRARY = sq.LIBRARY
REPO = LIBRARY.parent  # gait provenance names logs from here: gaits/logs/...
SUFFIX = "-robust"


@dataclass(frozen=True)
class Candidate:
    """A searched gait for one preset: its file and the robot whose search wrote it."""

    path: Path
    robot: int | None  # None: the shipped library's own
    pairs: tuple[tuple[str, Pair], ...]
    run: Path | None = None  # the folder the search ran in (its log paths start there)


RUNS = ("", "-scratch")  # each robot's two searches: from the shipped library, from scratch


def search_robot(args: tuple[int, Path, str]) -> int:
    """``hsagait search --reward all --rounds 3`` on robot ``seed`` in ``work/<seed><run>``:
    from a copy of the shipped library (so with its hints), or (``-scratch``) from an empty
    folder with ``--no-hint``; reused when that folder holds a finished run."""
    seed, work, run = args
    folder = work / f"{seed}{run}"
    done = folder / "search.txt"
    if done.is_file() and done.read_text().rstrip().endswith("rc 0"):
        return seed
    shutil.rmtree(folder, ignore_errors=True)
    (folder / "gaits").mkdir(parents=True)
    command = [sys.executable, "-m", "hsagait", "search", "--reward", "all", "--seed", str(seed)]
    command += ["--rounds", "3", "--fast"]
    if run:
        command.append("--no-hint")
    else:
        for name in PRESETS:
            shutil.copy(LIBRARY / f"{name}.yaml", folder / "gaits" / f"{name}.yaml")
    result = subprocess.run(command, cwd=folder, capture_output=True, text=True)
    done.write_text(result.stdout + result.stderr + f"\nrc {result.returncode}\n")
    if result.returncode:
        raise SystemExit(f"robot {seed}: {' '.join(command)} failed, see {done}")
    return seed


def candidates(work: Path, seeds: list[int], name: str) -> list[Candidate]:
    """The shipped gaits for preset ``name``, then every gait the robots' searches wrote for
    it (the file, or the new gait that lost to the old one, kept in ``.history``); no gait
    twice (a search that found a shipped gait again counts as the shipped one)."""
    config = sq._config(0, False)
    found: list[Candidate] = []
    for path in (LIBRARY / f"{name}.yaml", LIBRARY / f"{name}{SUFFIX}.yaml"):
        if path.is_file():
            gait = load_gait(path, config, online=False)
            if gait.legs is not None:
                found.append(Candidate(path, None, tuple(sorted(gait.legs.items()))))
    for seed, run in ((seed, run) for seed in seeds for run in RUNS):
        gaits = work / f"{seed}{run}" / "gaits"
        for path in [gaits / f"{name}.yaml", *sorted(gaits.glob(f".history/{name}.*.new.yaml"))]:
            gait = load_gait(path, config, online=False)
            if gait.legs is not None and gait.provenance.get("seed") == seed:
                found.append(Candidate(path, seed, tuple(sorted(gait.legs.items())), gaits.parent))
    unique: dict[tuple[tuple[str, Pair], ...], Candidate] = {}
    for c in found:
        unique.setdefault(c.pairs, c)
    return list(unique.values())


def value(job: tuple[int, str, tuple[tuple[str, Pair], ...]]) -> float:
    """The gait's value on robot ``seed`` (search_quality's: the mean over its places)."""
    seed, name, pairs = job
    return statistics.fmean(sq.places(sq._config(seed, False), preset(name), dict(pairs), 0.0))


def install(pick: Candidate, name: str) -> Path:
    """Write ``pick`` as ``gaits/<name>-robust.yaml``, its log and plot beside the library's
    (those of the gait it replaces removed)."""
    out = LIBRARY / f"{name}{SUFFIX}.yaml"
    if out.is_file():
        old = load_gait(out, sq._config(0, False), online=False).provenance.get("log")
        if old:
            for path in (REPO / old, (REPO / old).with_suffix(".png")):
                path.unlink(missing_ok=True)
    gait = load_gait(pick.path, sq._config(0, False))
    provenance = dict(gait.provenance)
    log = provenance.get("log")
    if log and pick.run is not None:
        source = pick.run / log
        for path in (source, source.with_suffix(".png")):
            if path.is_file():
                shutil.copy(path, LIBRARY / "logs" / path.name)
        provenance["log"] = f"gaits/logs/{source.name}"
    # The search's online estimate is its robot's: another robot starts its own.
    save_gait(
        replace(
            gait, name=f"{name}{SUFFIX}", provenance=provenance, online=None, ignored_online=None
        ),
        out,
    )
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="11,12,13,14,15,16,17,18,19,20")
    parser.add_argument("--work", type=Path, required=True, help="folder for the searches")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--install", action="store_true", help="write gaits/<preset>-robust.yaml")
    args = parser.parse_args()
    seeds = [int(s) for s in args.seeds.split(",")]
    work = args.work.resolve()
    with ProcessPoolExecutor(args.jobs) as pool:
        list(pool.map(search_robot, [(s, work, run) for s in seeds for run in RUNS]))
        picks: dict[str, Candidate] = {}
        for name in PRESETS:
            found = candidates(work, seeds, name)
            jobs = [(s, name, c.pairs) for c in found for s in seeds]
            values = dict(zip(jobs, pool.map(value, jobs, chunksize=4), strict=True))
            best = {s: max(values[(s, name, c.pairs)] for c in found) for s in seeds}
            fractions = {c: [values[(s, name, c.pairs)] / best[s] for s in seeds] for c in found}
            ranked = sorted(found, key=lambda c: -statistics.fmean(fractions[c]))
            print(f"{name}: {len(found)} gaits, mean fraction of each robot's best over {seeds}")
            for rank, c in enumerate(ranked, start=1):
                if rank > 4 and c.robot is not None:
                    continue  # the four best, and the shipped gaits wherever they rank
                source = "shipped " + c.path.name if c.robot is None else f"robot {c.robot}"
                print(
                    f"  {rank:2d}. {statistics.fmean(fractions[c]):.3f} "
                    f"(worst {min(fractions[c]):.3f}) {source}: "
                    + json.dumps({leg: list(p) for leg, p in c.pairs})
                )
            picks[name] = ranked[0]
    if args.install:
        for name, pick in picks.items():
            if pick.robot is None:
                print(f"{name}: the shipped {pick.path.name} stays")
                continue
            print(f"{name}: wrote {install(pick, name)} (robot {pick.robot}'s search)")


if __name__ == "__main__":
    main()
