"""Gaits for any robot: the shipped ``hsagait/data/gaits/<preset>-robust*.yaml``
(docs/benchmarks.md, *The shipped library*).

The six shipped ``<preset>.yaml`` were searched on simulated robot 0 and are the search's best
first guesses there; on another robot gaits that walk well on most robots are better ones.
This script searches the six presets on other simulated robots, twice each (``hsagait search
--reward all --seed S --rounds 3``: from a copy of the shipped library, so with its hints, and
from scratch with ``--no-hint``, for other basins; each with its log), values every gait the
searches wrote on every one of those robots (as ``search_quality.py`` values gaits: 5 places
x 5 evaluations, ground truth; cached in ``WORK/values.json``) and, for each preset, picks
``--keep`` gaits: first the one with the best mean fraction of the best gait on each robot,
then each time the one that most raises the mean, over the robots, of the best fraction among
the picks (a search tries them all first, so a second pick is worth what it adds where the
first walks badly). ``--install`` writes the picks into the shipped library (the package
data in this source tree, ``hsagait/data/gaits/``) as ``<preset>-robust.yaml``,
``<preset>-robust2.yaml``, ... (a pick that is the shipped ``<preset>.yaml`` is not written
again; the search logs stay in ``WORK``: a shipped gait names none); the search tries them
as hints too
(docs/search.md, *Hints*). Keep these robots apart from ``search_quality.py``'s (1-10),
which judges the search with these hints.

    python benchmarks/library.py --seeds 11,12,...,30 --work /tmp/lib [--keep 3] [--install]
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

from hsagait.fileio import atomic_write_text
from hsagait.gait import Gait, Pair, load_gait, save_gait
from hsagait.reward import PRESETS, preset

LIBRARY = sq.LIBRARY  # the shipped library: hsagait/data/gaits in this source tree
SUFFIX = "-robust"


@dataclass(frozen=True)
class Candidate:
    """A searched gait for one preset: its file and the robot whose search wrote it."""

    path: Path
    robot: int | None  # None: the shipped library's own
    pairs: tuple[tuple[str, Pair], ...]
    run: Path | None = None  # the folder the search ran in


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
    atomic_write_text(done, result.stdout + result.stderr + f"\nrc {result.returncode}\n")
    if result.returncode:
        raise SystemExit(f"robot {seed}: {' '.join(command)} failed, see {done}")
    return seed


def robust_files(name: str) -> list[Path]:
    """The shipped ``<name>-robust*.yaml`` files, in the order the search tries them."""
    return sorted(LIBRARY.glob(f"{name}{SUFFIX}*.yaml"))


def candidates(work: Path, seeds: list[int], name: str) -> list[Candidate]:
    """The shipped gaits for preset ``name``, then every gait the robots' searches wrote for
    it (the file, or the new gait that lost to the old one, kept in ``.history``); no gait
    twice (a search that found a shipped gait again counts as the shipped one)."""
    config = sq._config(0, False)
    found: list[Candidate] = []
    for path in (LIBRARY / f"{name}.yaml", *robust_files(name)):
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


Job = tuple[int, str, tuple[tuple[str, Pair], ...]]  # robot, preset, the gait's pairs


def value(job: Job) -> float:
    """The gait's value on robot ``seed`` (search_quality's: the mean over its places)."""
    seed, name, pairs = job
    return statistics.fmean(sq.places(sq._config(seed, False), preset(name), dict(pairs), 0.0))


def values(pool: ProcessPoolExecutor, jobs: list[Job], cache: Path) -> dict[Job, float]:
    """:func:`value` of each job, those in ``cache`` (a JSON file, rewritten with the new
    ones) read from it: the valuation is seeded, so a value once measured stays."""
    stored: dict[str, float] = json.loads(cache.read_text()) if cache.is_file() else {}

    def key(job: Job) -> str:
        return json.dumps([job[0], job[1], [list(leg) for leg in job[2]]])

    todo = [job for job in jobs if key(job) not in stored]
    for job, v in zip(todo, pool.map(value, todo, chunksize=4), strict=True):
        stored[key(job)] = v
    if todo:
        atomic_write_text(cache, json.dumps(stored, indent=0))
    return {job: stored[key(job)] for job in jobs}


def pick(fractions: dict[Candidate, list[float]], keep: int) -> list[tuple[Candidate, float]]:
    """``keep`` candidates, each with the mean over the robots of the best fraction among the
    picks so far: first the best mean fraction, then each time the one that raises that most
    (ties to the better mean fraction)."""
    ranked = sorted(fractions, key=lambda c: -statistics.fmean(fractions[c]))
    picks: list[tuple[Candidate, float]] = []
    cover = [-float("inf")] * len(next(iter(fractions.values())))
    for _ in range(min(keep, len(ranked))):
        chosen = max(
            (c for c in ranked if all(c != p for p, _ in picks)),
            key=lambda c: statistics.fmean(map(max, cover, fractions[c])),
        )
        cover = list(map(max, cover, fractions[chosen]))
        picks.append((chosen, statistics.fmean(cover)))
    return picks


def prepare(c: Candidate, out_name: str) -> Gait:
    """The pick as ``out_name``, read before anything is written (a pick may be a shipped
    ``-robust`` file that installing replaces). Its search log stays where the search wrote
    it: the shipped gait names none."""
    gait = load_gait(c.path, sq._config(0, False))
    provenance = {k: v for k, v in gait.provenance.items() if k != "log"}
    # The search's online estimate is its robot's: another robot starts its own.
    return replace(gait, name=out_name, provenance=provenance, online=None, ignored_online=None)


def install(picks: list[Candidate], name: str) -> list[Path]:
    """Write ``picks`` as ``<name>-robust.yaml``, ``-robust2.yaml``, ... in the shipped
    library (a pick that is the shipped ``<name>.yaml`` is a hint already: skipped); the
    ``-robust`` files they replace are removed."""
    shipped = LIBRARY / f"{name}.yaml"
    chosen = [c for c in picks if c.path != shipped]
    outs = [f"{name}{SUFFIX}{'' if i == 0 else i + 1}" for i in range(len(chosen))]
    ready = [prepare(c, out) for c, out in zip(chosen, outs, strict=True)]
    for old in robust_files(name):
        old.unlink()
    written: list[Path] = []
    for gait, out in zip(ready, outs, strict=True):
        save_gait(gait, LIBRARY / f"{out}.yaml")
        written.append(LIBRARY / f"{out}.yaml")
    return written


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="11,12,13,14,15,16,17,18,19,20")
    parser.add_argument("--work", type=Path, required=True, help="folder for the searches")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--keep", type=int, default=3, help="gaits picked per preset")
    parser.add_argument(
        "--install", action="store_true", help="write hsagait/data/gaits/<preset>-robust*.yaml"
    )
    args = parser.parse_args()
    seeds = [int(s) for s in args.seeds.split(",")]
    if args.keep < 1:
        raise SystemExit(f"--keep {args.keep}: must be at least 1")
    work = args.work.resolve()
    work.mkdir(parents=True, exist_ok=True)
    with ProcessPoolExecutor(args.jobs) as pool:
        list(pool.map(search_robot, [(s, work, run) for s in seeds for run in RUNS]))
        picks: dict[str, list[Candidate]] = {}
        for name in PRESETS:
            found = candidates(work, seeds, name)
            jobs = [(s, name, c.pairs) for c in found for s in seeds]
            valued = values(pool, jobs, work / "values.json")
            best = {s: max(valued[(s, name, c.pairs)] for c in found) for s in seeds}
            fractions = {c: [valued[(s, name, c.pairs)] / best[s] for s in seeds] for c in found}
            ranked = sorted(found, key=lambda c: -statistics.fmean(fractions[c]))
            print(f"{name}: {len(found)} gaits, mean fraction of each robot's best over {seeds}")
            for rank, c in enumerate(ranked, start=1):
                if rank > 4 and c.robot is not None:
                    continue  # the four best, and the shipped gaits wherever they rank
                print(
                    f"  {rank:2d}. {statistics.fmean(fractions[c]):.3f} "
                    f"(worst {min(fractions[c]):.3f}) {describe(c)}"
                )
            chosen = pick(fractions, args.keep)
            for i, (c, cover) in enumerate(chosen, start=1):
                worst = min(max(fractions[p][k] for p, _ in chosen[:i]) for k in range(len(seeds)))
                print(
                    f"  pick {i}: {describe(c)}; with the picks before it {cover:.3f} "
                    f"(worst {worst:.3f})"
                )
            picks[name] = [c for c, _ in chosen]
    if args.install:
        for name, chosen in picks.items():
            written = install(chosen, name)
            print(f"{name}: wrote " + (", ".join(str(p) for p in written) or "nothing"))


def describe(c: Candidate) -> str:
    """``shipped forward.yaml`` or ``robot 13``, and the gait's pairs."""
    source = "shipped " + c.path.name if c.robot is None else f"robot {c.robot}"
    return f"{source}: " + json.dumps({leg: list(p) for leg, p in c.pairs})


if __name__ == "__main__":
    main()
