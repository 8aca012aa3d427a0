"""How good are the searches' gaits? Seeded simulated robots x reward presets, same robot time.

For each robot (simulator seed) and preset, each method's gait at Algorithm 1's robot time
(196 evaluations of the preset's default cycles) and, where asked, at twice that time:

- ``paper``: Algorithm 1 from all-neutral (legs A-D); ``paper x2``: one refinement round more;
- ``model``: the default method (hsagait.search.methods); ``model x2``: its budget doubled;
- ``random``: the best of 196 uniformly random gaits (every leg a random pair of the 49);
- ``model+lib``: the model with the shipped library's hints, as ``hsagait search`` runs in
  a fresh folder (``hsagait.search.hints.folder_hints`` for the shipped
  ``hsagait/data/gaits/<preset>.yaml``: that gait and the robot's mirror images of the
  library's gaits). The library was searched on
  one simulated robot (its provenance seed): that robot is left out of every row when
  ``model+lib`` is asked for, so no case is judged on the robot its hints were found on.

Each gait is measured again on freshly built robots (same seed) from each of ``PLACES`` (the
cage centre and four places 15 cm from it, each with its own heading) as the mean reward of
5 consecutive evaluations there, and its **value** is the mean over the places (25
evaluations). A gait's reward depends on the patch of table under it and drifts as the
robot walks, so one place's 5 evaluations could make a gait lucky or unlucky for good (the
simulator is seeded: the same gait on the same robot measures the same there every time),
and the best of some 30 such gaits would be the luckiest; over five places that luck
mostly averages out. Each gait is reported as a fraction of the **best-known** gait for that
robot and preset: the best valued gait among every method's gait above, the gaits after
each of ``--big-rounds`` chained rounds of Algorithm 1 in each of ``--orders`` leg orders
(each order on its own fresh robot) and the 5 best random samples. Every search runs on its
own fresh robot, with the simulator's noise and wear, measuring ground-truth poses. The
centre's figures alone are printed too (as this benchmark measured before 2026-12-21).

``--harder``: the same on a harder robot: twice the noise, +-30 % variation, aged 2 h.
``--quick``: 3 robots x 3 presets (forward, left, turn-right), 2 leg orders x 3 rounds for
the reference: a few minutes, for trying changes.
``--reference FILE``: the best-known rewards recorded in an earlier run's ``--json`` file, so
that no reference search runs: with ``--methods model --method-seeds 0,1,2`` a method change
is judged on 18 cases x 3 seeds in about two minutes (the method's own spread shows).

    python benchmarks/search_quality.py [--robots 10] [--methods paper,model,random,model+lib]
        [--twice] [--harder] [--quick] [--jobs 2] [--json FILE]
        [--reference FILE] [--method-seeds 0,1,2]
"""

from __future__ import annotations

import argparse
import json
import math
import random
import statistics
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from hsagait.config import RobotConfig, load_config
from hsagait.gait import Pair, load_gait, neutral_pairs
from hsagait.library import shipped_folder
from hsagait.reward import PRESETS, Reward, preset
from hsagait.search import search
from hsagait.search.hints import folder_hints
from hsagait.search.methods import MODEL, PAPER, evaluations, run_method
from hsagait.search.run import RigEvaluator
from hsagait.search.settings import RunSettings, SearchSettings

ORDERS = ("ABCD", "DCBA", "BADC", "CDAB")
LIBRARY = shipped_folder()  # the shipped library (package data), as a fresh folder's search sees it
HINTED = f"{MODEL}+lib"  # the model with the library's gait as its hint
QUICK_PRESETS = ("forward", "left", "turn-right")
# Where each gait is measured: the cage centre as the robot is built (None), and four places
# 15 cm from it (offset x, y m; heading rad).
Spot = tuple[tuple[float, float], float]
PLACES: tuple[Spot | None, ...] = (
    None,
    *(
        ((0.15 * math.cos(a), 0.15 * math.sin(a)), a + 1.0)
        for a in (k * math.pi / 2 for k in range(4))
    ),
)
# Recorded in every row: files measured otherwise cannot be a --reference.
TRUTH = f"mean of {len(PLACES)} places x 5 evaluations"
Pairs = dict[str, Pair]


def _config(seed: int, harder: bool) -> RobotConfig:
    # Ground-truth poses: the figures are about the search, not the tracker's noise.
    config = load_config(search_cwd=False).with_sim(seed=seed, pose="truth")
    if harder:
        config = config.with_sim(noise=2 * config.sim.noise, variation=0.3)
    return config


def _evaluator(config: RobotConfig, reward: Reward, cycles: int, aged: float) -> RigEvaluator:
    from hsagait.factory import make_sim_rig

    rig = make_sim_rig(config)
    if aged > 0 and rig.sim is not None:
        rig.sim.age(aged)
    return RigEvaluator(
        rig,
        reward,
        cycles=cycles,
        step_delay=config.step_delay,
        settle_time=config.search.settle_time,
    )


def _cycles(config: RobotConfig, reward: Reward) -> int:
    return config.search.cycles_rotation if reward.rotation else config.search.cycles_translation


def remeasure(
    config: RobotConfig,
    reward: Reward,
    pairs: Pairs,
    aged: float,
    spot: Spot | None = None,
) -> float:
    """Mean reward of 5 consecutive evaluations on a fresh robot (set down at ``spot``, an
    offset from the cage centre and a heading, instead of the centre, if given)."""
    ev = _evaluator(config, reward, _cycles(config, reward), aged)
    if spot is not None and ev.rig.sim is not None:
        (dx, dy), heading = spot
        cx, cy = config.workspace.center
        ev.rig.sim.place((cx + dx, cy + dy), heading)
    return statistics.fmean(ev(pairs).reward for _ in range(5))


def places(config: RobotConfig, reward: Reward, pairs: Pairs, aged: float) -> list[float]:
    """:func:`remeasure` from each of ``PLACES`` (the gait's value is their mean)."""
    return [remeasure(config, reward, pairs, aged, spot) for spot in PLACES]


def library_gait(config: RobotConfig, name: str) -> tuple[Pairs, int | None]:
    """The shipped library's gait for preset ``name`` and the simulator seed it was searched on."""
    gait = load_gait(LIBRARY / f"{name}.yaml", config, online=False)
    if gait.legs is None:
        raise SystemExit(f"{LIBRARY / name}.yaml: not a searched gait; it cannot be a hint")
    seed = gait.provenance.get("seed")
    return dict(gait.legs), None if seed is None else int(seed)


def library_hints(config: RobotConfig, reward: Reward) -> tuple[Pairs, ...]:
    """The hints ``hsagait search`` takes in a fresh folder for ``reward``'s preset."""
    return tuple(h.pairs for h in folder_hints(config, reward, LIBRARY / f"{reward.name}.yaml"))


def method_gait(
    config: RobotConfig, reward: Reward, method: str, rounds: int, aged: float, seed: int = 0
) -> tuple[Pairs, float]:
    """The gait ``method`` finds in ``rounds`` x Algorithm 1's robot time, on a fresh robot
    (``seed``: the method's own, ``--method-seed``; ``model+lib``: the library's gait as the
    model's hint), and the share of that robot time it used (the model stops when it has
    settled)."""
    ev = _evaluator(config, reward, _cycles(config, reward), aged)
    hints = library_hints(config, reward) if method == HINTED else ()
    settings = SearchSettings.defaults(
        config, reward, rounds=rounds, method=MODEL if method == HINTED else method,
        method_seed=seed, hints=hints,
    )  # fmt: skip
    result = run_method(settings, ev)
    return result.pairs, result.evaluations / evaluations(settings)


def rounds_of(
    config: RobotConfig, reward: Reward, order: Sequence[str], rounds: int, aged: float
) -> list[Pairs]:
    """The gait after each of ``rounds`` chained rounds of Algorithm 1 on one fresh robot."""
    ev = _evaluator(config, reward, _cycles(config, reward), aged)
    result = search(ev, config.primitive_names, neutral_pairs(config), tuple(order), rounds=rounds)
    return [r.pairs for r in result.rounds]


def random_search(
    config: RobotConfig, reward: Reward, seed: int, aged: float
) -> list[tuple[float, Pairs]]:
    """(measured reward, pairs) of 196 random gaits on one fresh robot, best first."""
    rng = random.Random(seed)
    ev = _evaluator(config, reward, _cycles(config, reward), aged)
    names = config.primitive_names
    samples = []
    for _ in range(196):
        pairs = {leg: (rng.choice(names), rng.choice(names)) for leg in config.legs}
        samples.append((ev(pairs).reward, pairs))
    samples.sort(key=lambda s: -s[0])
    return samples


Job = tuple[int, str, tuple[str, ...], bool, int, int, bool, int, tuple[float, float] | None]


def one(job: Job) -> dict[str, Any]:
    """All measurements for one robot and preset (and method seed). ``known``: the best-known
    value and centre reward recorded by an earlier run (``--reference``); then no reference
    search is run."""
    seed, name, methods, twice, orders, big_rounds, harder, method_seed, known = job
    t0 = time.monotonic()
    config = _config(seed, harder)
    aged = 2.0 if harder else 0.0
    reward = preset(name)
    candidates: dict[str, Pairs] = {}
    used: dict[str, float] = {}  # share of the robot time each search method used
    for method in methods:
        if method == "random":
            samples = random_search(config, reward, 1000 + seed + 7919 * method_seed, aged)
            candidates["random"] = samples[0][1]
            for k, (_, pairs) in enumerate(samples[1:5], start=2):
                candidates[f"ref-random-{k}"] = pairs
            continue
        for rounds in (1, 2) if twice else (1,):
            label = method if rounds == 1 else f"{method} x2"
            candidates[label], used[label] = method_gait(
                config, reward, method, rounds, aged, method_seed
            )
    for order in ORDERS[:orders] if known is None else ():
        for r, pairs in enumerate(rounds_of(config, reward, order, big_rounds, aged)):
            candidates[f"ref-{order}-round-{r + 1}"] = pairs
    measured: dict[str, float] = {}
    centre: dict[str, float] = {}
    cache: dict[str, list[float]] = {}
    for label, pairs in candidates.items():
        key = json.dumps(pairs, sort_keys=True)
        if key not in cache:
            cache[key] = places(config, reward, pairs, aged)
        measured[label] = statistics.fmean(cache[key])
        centre[label] = cache[key][0]
    if known is not None:
        measured["ref-recorded"], centre["ref-recorded"] = known
    best_label = max(measured, key=lambda k: measured[k])
    old_best = max(
        (v for k, v in measured.items() if k.startswith("ref-") or k.startswith(PAPER)),
        default=-math.inf,
    )
    return {
        "seed": seed,
        "preset": name,
        "harder": harder,
        "method_seed": method_seed,
        "truth": TRUTH,
        "measured": measured,
        "centre": centre,
        "best_label": best_label,
        "best": measured[best_label],
        "best_without_model": old_best,
        "best_centre": max(centre.values()),
        # the row's own best gait's centre reward over its value (not for a recorded one)
        "luck": (
            centre[best_label] / measured[best_label]
            if best_label != "ref-recorded" and measured[best_label] > 0
            else None
        ),
        "gaits": candidates,
        "used": used,
        "seconds": time.monotonic() - t0,
    }


def share_best(rows: list[dict[str, Any]]) -> None:
    """One best-known per robot and preset: the best over all its rows (method seeds)."""
    groups: dict[tuple[int, str], list[dict[str, Any]]] = {}
    for row in rows:
        groups.setdefault((row["seed"], row["preset"]), []).append(row)
    for group in groups.values():
        top = max(group, key=lambda r: r["best"])
        centre = max(r["best_centre"] for r in group)
        for row in group:
            row["best"], row["best_label"] = top["best"], top["best_label"]
            row["best_centre"] = centre


def recorded_best(path: str, harder: bool) -> dict[tuple[int, str], tuple[float, float]]:
    """Best-known value and centre reward per (robot seed, preset) from an earlier run's
    ``--json`` file."""
    with open(path, encoding="utf-8") as handle:
        rows = json.load(handle)
    best: dict[tuple[int, str], tuple[float, float]] = {}
    for row in rows:
        if row.get("truth") != TRUTH:
            raise SystemExit(
                f"--reference {path}: its gaits were not valued as this benchmark values them "
                f"({TRUTH}); run the reference again"
            )
        if "harder" in row and bool(row["harder"]) != harder:  # files before it was recorded
            continue
        key = (int(row["seed"]), str(row["preset"]))
        value, centre = best.get(key, (-math.inf, -math.inf))
        best[key] = (max(value, float(row["best"])), max(centre, float(row["best_centre"])))
    return best


def fraction(value: float, best: float) -> float | None:
    return value / best if best > 0 else None


def cell(fractions: list[float], width: int) -> str:
    """A table cell: the median and the worst fraction (n/a without any)."""
    if not fractions:
        return f"{'n/a':>{width + 7}}"
    return f"{statistics.median(fractions):>{width}.3f}{min(fractions):>7.3f}"


def report(
    rows: list[dict[str, Any]], methods: list[str], value: str = "measured", best: str = "best"
) -> None:
    """Median and worst fraction of the best-known per preset and method: ``value`` and
    ``best`` name the rows' fields (the five places' mean, or the centre alone)."""
    presets = [p for p in PRESETS if any(r["preset"] == p for r in rows)]
    width = {m: max(13, len(m) + 6) for m in methods}  # column of "<method> med"
    header = f"{'preset':<11}" + "".join(f"{m + ' med':>{width[m]}}{'worst':>7}" for m in methods)
    print(header + f"{'best-known':>12}")
    overall: dict[str, list[float]] = {m: [] for m in methods}
    for p in presets:
        mine = [r for r in rows if r["preset"] == p]
        line = f"{p:<11}"
        for m in methods:
            fr = [f for r in mine if (f := fraction(r[value][m], r[best])) is not None]
            overall[m] += fr
            line += cell(fr, width[m])
        print(line + f"{statistics.median(r[best] for r in mine):>12.4f}")
    line = f"{'all':<11}"
    for m in methods:
        line += cell(overall[m], width[m])
    print(line + f"   ({len(rows)} cases)")
    if value != "measured":
        return
    wins: dict[str, int] = {}
    for r in rows:
        kind = (
            r["best_label"].rsplit("-round", 1)[0]
            if r["best_label"].startswith("ref-")
            else r["best_label"]
        )
        kind = "reference (long Algorithm 1 / random)" if kind.startswith("ref-") else kind
        wins[kind] = wins.get(kind, 0) + 1
    print("best-known gait came from: " + ", ".join(f"{k} {v}" for k, v in sorted(wins.items())))
    shares = {m: [r["used"][m] for r in rows if m in r.get("used", {})] for m in methods}
    if any(shares.values()):
        print(
            "robot time used, mean share of the budget (the model stops when it has settled): "
            + ", ".join(
                f"{m} {100 * statistics.fmean(v):.1f} % ({sum(x < 1 for x in v)} of {len(v)} "
                "stopped early)"
                for m, v in shares.items()
                if v
            )
        )
    moved = [r["best"] / r["best_without_model"] for r in rows if r["best_without_model"] > 0]
    if moved:
        print(
            "the new method moved the best-known reward up by a median of "
            f"{100 * (statistics.median(moved) - 1):.1f} % (max {100 * (max(moved) - 1):.1f} %)"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, default=10, help="seeds 0..N-1")
    parser.add_argument("--seeds", type=str, default=None, help="explicit seeds, e.g. 3,7")
    parser.add_argument("--presets", type=str, default=",".join(PRESETS))
    parser.add_argument("--methods", type=str, default=f"{PAPER},{MODEL},random")
    parser.add_argument("--twice", action="store_true", help="also at twice the robot time")
    parser.add_argument("--orders", type=int, default=4, help="leg orders for best-known")
    parser.add_argument("--big-rounds", type=int, default=4, help="rounds per order")
    parser.add_argument("--harder", action="store_true", help="2x noise, +-30 %%, aged 2 h")
    parser.add_argument("--quick", action="store_true", help="3 robots, 3 presets, short reference")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--json", type=str, default=None, help="write raw results here")
    parser.add_argument(
        "--reference",
        type=str,
        default=None,
        help="an earlier run's --json file: take each case's best-known from it (the long "
        "reference searches are skipped: about a minute for 18 cases, for trying method changes)",
    )
    parser.add_argument(
        "--method-seeds",
        type=str,
        default="0",
        help="method seeds (--method-seed), e.g. 0,1,2: every case once per seed, pooled",
    )
    args = parser.parse_args()
    if args.quick:
        args.robots, args.presets = 3, ",".join(QUICK_PRESETS)
        args.orders, args.big_rounds = 2, 3
    seeds = [int(s) for s in args.seeds.split(",")] if args.seeds else list(range(args.robots))
    presets = [p.strip() for p in args.presets.split(",") if p.strip()]
    methods = tuple(m.strip() for m in args.methods.split(",") if m.strip())
    for p in presets:
        preset(p)  # refuse unknown names before any work
    for m in methods:
        if m not in ("random", HINTED):
            RunSettings(method=m).check()
    if HINTED in methods:
        found = (library_gait(load_config(search_cwd=False), p)[1] for p in presets)
        own = {seed for seed in found if seed is not None}
        if set(seeds) & own:
            print(f"{HINTED}: the library was searched on robot(s) {sorted(own)}: left out")
            seeds = [s for s in seeds if s not in own]
    method_seeds = [int(s) for s in args.method_seeds.split(",")]
    known = recorded_best(args.reference, args.harder) if args.reference else None
    if known is not None:
        missing = [(s, p) for s in seeds for p in presets if (s, p) not in known]
        if missing:
            raise SystemExit(f"--reference {args.reference}: no best-known for {missing}")
    jobs: list[Job] = [
        (s, p, methods, args.twice, args.orders, args.big_rounds, args.harder, ms,
         None if known is None else known[(s, p)])
        for ms in method_seeds
        for s in seeds
        for p in presets
    ]  # fmt: skip
    labels = [m for m in methods] + (
        [f"{m} x2" for m in methods if m != "random"] if args.twice else []
    )
    t0 = time.monotonic()
    rows: list[dict[str, Any]] = []
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        for row in pool.map(one, jobs):
            rows.append(row)
            m = row["measured"]
            print(
                f"seed {row['seed']:>2} {row['preset']:<10} "
                + (f"method seed {row['method_seed']} " if len(method_seeds) > 1 else "")
                + " ".join(f"{k} {m[k]:+.4f}" for k in labels)
                + f" best {row['best']:+.4f} ({row['best_label']}) {row['seconds']:.0f} s",
                flush=True,
            )
    share_best(rows)
    robot = (
        "harder robot (2x noise, +-30 % variation, aged 2 h)" if args.harder else "default robot"
    )
    print(
        f"\n{len(seeds)} robots x {len(presets)} presets"
        + (f" x {len(method_seeds)} method seeds" if len(method_seeds) > 1 else "")
        + f" on the {robot}, "
        f"{time.monotonic() - t0:.0f} s; fraction of the best-known gait's value ({TRUTH}):"
    )
    report(rows, labels)
    print("\nthe same at the cage centre alone (5 evaluations; the best-known the best there):")
    report(rows, labels, "centre", "best_centre")
    luck = [r["luck"] for r in rows if r["luck"] is not None]
    if luck:
        print(
            "the best-known's centre reward over its value: median "
            f"{statistics.median(luck):.3f} (from {min(luck):.3f} to {max(luck):.3f})"
        )
    if args.json:
        with open(args.json, "w", encoding="utf-8") as handle:
            json.dump(rows, handle, indent=1)


if __name__ == "__main__":
    main()
