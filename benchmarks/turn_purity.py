"""How pure are the searched turns? Turn gaits measured: a search_quality run's, or searched here.

The purity of a turn (issue 10's target: at least 3) is how much farther a point half a body
length (75 mm) from the centre moves by the rotation than the centre itself moves, per
cycle. Every gait is measured as ``sim_plausibility.py`` measures its own (a fresh robot at
the cage centre, one cycle to start, then 3 runs of 5 cycles at 0.1 s steps; on the harder
robot aged 2 h). Two sources of gaits:

- ``FILE.json``, a ``benchmarks/search_quality.py --json`` run (its rows keep every gait
  each method found, per robot, preset and method seed): per method label and preset, the
  median purity over the rows, how many reach 3, the median turn speed. A few seconds.
- ``--search``: the default method from scratch (as ``sim_plausibility.py``'s turn section
  searches) on robots 0..``--robots``-1, for each of ``--rounds`` (Algorithm 1's robot time,
  twice it: the forward figure's "+1 refinement round"), on robots with ``--noise`` and
  ``--variation`` as given, scoring the turn presets with their drift penalties d and e
  multiplied by ``--penalty``: what makes the searched turns drift, the robot or the
  reward. About 1.5 s per search on one core.

    python benchmarks/turn_purity.py FILE.json [--methods model+lib,"model+lib x2"]
    python benchmarks/turn_purity.py --search [--robots 10] [--rounds 1,2] [--noise 1]
        [--variation 0.2] [--penalty 1] [--jobs 2]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import statistics
from collections import defaultdict
from collections.abc import Iterable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from search_quality import _config, method_gait
from sim_plausibility import Measured, measure

from hsagait.gait import gait_from_pairs
from hsagait.reward import preset
from hsagait.search.methods import MODEL

TURNS = ("turn-left", "turn-right")
TARGET = 3.0
Job = tuple[int, str, int, float, float, float]


def from_json(path: Path, methods: list[str] | None) -> dict[tuple[str, str], list[Measured]]:
    """Each method's turn gaits in a search_quality ``--json`` file, measured."""
    try:
        rows = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise SystemExit(f"{path}: cannot read a search_quality.py --json file ({exc})") from None
    found: dict[tuple[str, str], list[Measured]] = defaultdict(list)
    for row in rows:
        if row.get("preset") not in TURNS:
            continue
        config = _config(int(row["seed"]), bool(row.get("harder")))
        hours = 2.0 if row.get("harder") else 0.0
        for label, pairs in row["gaits"].items():
            if label.startswith("ref-") or (methods is not None and label not in methods):
                continue
            legs = {leg: (str(a), str(b)) for leg, (a, b) in pairs.items()}
            gait = gait_from_pairs(config, legs, name=row["preset"])
            found[(row["preset"], label)].append(measure(config, gait, 0.1, hours=hours))
    if not found:
        raise SystemExit(f"{path}: no turn gaits for methods {methods or 'any'}")
    return found


def searched(job: Job) -> tuple[str, str, Measured]:
    """One turn search from scratch (the default method, as search_quality's ``model``) and
    its gait, measured."""
    seed, name, rounds, noise, variation, penalty = job
    config = _config(seed, False).with_sim(noise=noise, variation=variation)
    base = preset(name)
    reward = dataclasses.replace(base, d=base.d * penalty, e=base.e * penalty)
    pairs, _ = method_gait(config, reward, MODEL, rounds, 0.0)
    gait = gait_from_pairs(config, pairs, name=name)
    return name, f"default {rounds}x", measure(config, gait, 0.1)


def report(title: str, found: Iterable[tuple[tuple[str, str], list[Measured]]]) -> None:
    print(title)
    print(f"{'preset':11s} {'method':16s} {'rows':>4s} {'median':>6s} {'>= 3':>6s} {'°/s':>6s}")
    for (name, label), ms in sorted(found):
        ratios = [m.turn_ratio for m in ms]
        speed = statistics.median(abs(m.speed(2)) for m in ms)
        ok = sum(r >= TARGET for r in ratios)
        print(
            f"{name:11s} {label:16s} {len(ms):4d} {statistics.median(ratios):6.1f} "
            f"{ok:3d}/{len(ms):<2d} {speed:6.2f}   " + " ".join(f"{r:.1f}" for r in ratios)
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("json", type=Path, nargs="?", help="a search_quality.py --json file")
    parser.add_argument("--methods", default=None, help="method labels as in the file")
    parser.add_argument("--search", action="store_true", help="search the turns here")
    parser.add_argument("--robots", type=int, default=10, help="--search: seeds 0..N-1")
    parser.add_argument("--rounds", default="1,2", help="--search: budgets in rounds")
    parser.add_argument("--noise", type=float, default=1.0)
    parser.add_argument("--variation", type=float, default=0.2)
    parser.add_argument("--penalty", type=float, default=1.0, help="x the presets' d and e")
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    if (args.json is None) == (not args.search):
        parser.error("give a search_quality.py --json file or --search (one of them)")
    if args.json is not None:
        wanted = None if args.methods is None else [m.strip() for m in args.methods.split(",")]
        report(
            f"turn purity of the gaits in {args.json} (point 75 mm out / centre, per cycle):",
            from_json(args.json, wanted).items(),
        )
        return
    try:
        rounds = [int(r) for r in args.rounds.split(",")]
    except ValueError:
        parser.error(f"--rounds {args.rounds!r}: whole numbers separated by commas, e.g. 1,2")
    if args.robots < 1 or min(rounds) < 1:
        parser.error("--robots and --rounds must be at least 1")
    jobs: list[Job] = [
        (seed, name, r, args.noise, args.variation, args.penalty)
        for r in rounds
        for name in TURNS
        for seed in range(args.robots)
    ]
    found: dict[tuple[str, str], list[Measured]] = defaultdict(list)
    with ProcessPoolExecutor(max(1, args.jobs)) as pool:
        for name, label, measured in pool.map(searched, jobs):
            found[(name, label)].append(measured)
    report(
        f"turn purity of the default method's turns from scratch, robots 0-{args.robots - 1}, "
        f"noise {args.noise:g}, variation ±{100 * args.variation:g} %, drift penalties "
        f"d, e x{args.penalty:g} (point 75 mm out / centre, per cycle):",
        found.items(),
    )


if __name__ == "__main__":
    main()
