"""How much of a damaged robot's best gait a short search recovers (issue 32 items 3-4).

Run: python benchmarks/damage_recovery.py [--robot 41] [--presets forward,turn-left]
     [--faults all|dead|weak|A1,C2,weakB] [--budget 64] [--quick] [--jobs 2]
(``--quick``: one fault, one preset, about a minute; all 20 faults x 2 presets: about 15 min
of CPU.)

For each fault (a dead servo that died at neutral, ``dead A0``-``dead D3``, or a leg at 40 %
of its strength, ``weak A``-``weak D``: hsagait/sim/faults.py) on a held-out simulated robot
(``--robot``, a seed no tuning used) and each preset, every gait is valued by
search_quality's ``remeasure`` (mean reward of 5 evaluations on a fresh damaged robot,
ground-truth poses):

- **before**: the shipped library's gait, the one the robot had;
- **best-known**: the best gait any of the searches below found on the damaged robot, the
  long ones included: the default search at 4 rounds (784 evaluations) from scratch and from
  the library's gait;
- **refine**: the default search at ``--budget`` evaluations (64: about a minute of robot time
  at 0.1 s steps) from the library's gait, as re-learning without knowing the damage would;
- **map**: the same budget, but first a search on the simulator's nominal robot (no
  variation, another robot than this one) with the fault injected, whose gait is a hint
  beside the library's: what the simulator says about the damaged robot (IT&E's idea).

It prints per case the fractions of the best-known reward and the medians; the issue's
target is >= 0.80 in every case and a median >= 0.90 within 64 evaluations. Writes nothing.
"""

from __future__ import annotations

import argparse
import statistics
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace

from search_quality import _cycles, _evaluator, library_gait, remeasure

from hsagait.config import RobotConfig, SimFault, load_config
from hsagait.gait import Pair
from hsagait.reward import preset
from hsagait.search.methods import MODEL, run_method
from hsagait.search.settings import SearchSettings

Pairs = dict[str, Pair]
LONG_ROUNDS = 4
WEAK = 0.4


def faults_of(text: str) -> list[SimFault]:
    """``all``, ``dead``, ``weak`` or a list such as ``A1,C2,weakB``."""
    dead = [SimFault(kind="dead", servo=f"{leg}{i}") for leg in "ABCD" for i in range(4)]
    weak = [SimFault(kind="weak", leg=leg, strength=WEAK) for leg in ("A", "B", "C", "D")]
    if text in ("all", "dead", "weak"):
        return {"all": dead + weak, "dead": dead, "weak": weak}[text]
    out = []
    for item in text.split(","):
        if item.startswith("weak"):
            out.append(next(f for f in weak if f.leg == item[4:]))
        else:
            out.append(SimFault(kind="dead", servo=item))
    return out


def searched(
    config: RobotConfig, name: str, hints: tuple[Pairs, ...], *, rounds: int = 1,
    budget: int | None = None,
) -> Pairs:  # fmt: skip
    """The default search's gait on a fresh robot of ``config``."""
    reward = preset(name)
    settings = SearchSettings.defaults(
        config, reward, rounds=rounds, method=MODEL, method_seed=0, hints=hints
    )
    if budget is not None:
        settings = replace(settings, budget=budget)
    evaluator = _evaluator(config, reward, _cycles(config, reward), 0.0)
    return dict(run_method(settings, evaluator).pairs)


def case(job: tuple[int, str, SimFault, int]) -> dict[str, object]:
    seed, name, fault, budget = job
    base = load_config(search_cwd=False).with_sim(seed=seed, pose="truth")
    damaged = base.with_sim(faults=(fault,))
    reward = preset(name)
    before, _ = library_gait(base, name)
    nominal = base.with_sim(variation=0.0, faults=(fault,))
    map_gait = searched(nominal, name, (before,))
    gaits = {
        "before": before,
        "long": searched(damaged, name, (), rounds=LONG_ROUNDS),
        "long+lib": searched(damaged, name, (before,), rounds=LONG_ROUNDS),
        "refine": searched(damaged, name, (before,), budget=budget),
        "map": searched(damaged, name, (map_gait, before), budget=budget),
    }
    values = {k: remeasure(damaged, reward, g, 0.0) for k, g in gaits.items()}
    healthy = remeasure(base, reward, before, 0.0)
    best = max(values.values())
    return {
        "fault": fault.describe(),
        "preset": name,
        "healthy": healthy,
        "best": best,
        **{k: v / best if best > 0 else float("nan") for k, v in values.items()},
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", type=int, default=41, help="a held-out simulator seed")
    parser.add_argument("--presets", default="forward,turn-left")
    parser.add_argument("--faults", default="all")
    parser.add_argument("--budget", type=int, default=64, help="evaluations to recover in")
    parser.add_argument("--quick", action="store_true", help="one fault (weak C), forward")
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    presets = ["forward"] if args.quick else args.presets.split(",")
    faults = faults_of("weakC" if args.quick else args.faults)
    jobs = [(args.robot, p, f, args.budget) for p in presets for f in faults]
    print(
        f"robot {args.robot}; fractions of the damaged robot's best-known reward; "
        f"refine and map at {args.budget} evaluations"
    )
    print(f"{'fault':22s} {'preset':10s} {'healthy':>8s} {'best':>8s}  before   refine   map")
    rows = []
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        for row in pool.map(case, jobs):
            rows.append(row)
            print(
                f"{row['fault']:22s} {row['preset']:10s} {row['healthy']:+8.4f} "
                f"{row['best']:+8.4f}  {row['before']:6.2f}   {row['refine']:6.2f}   "
                f"{row['map']:6.2f}",
                flush=True,
            )
    for key in ("before", "refine", "map"):
        values = [float(r[key]) for r in rows]  # type: ignore[arg-type]
        print(
            f"{key}: median {statistics.median(values):.2f}, worst {min(values):.2f}, "
            f">= 0.80 in {sum(v >= 0.8 for v in values)}/{len(values)}"
        )


if __name__ == "__main__":
    main()
