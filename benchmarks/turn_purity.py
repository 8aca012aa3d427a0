"""How pure are the searched turns? Each method's turn gaits from a search_quality run, measured.

The purity of a turn (issue 10's target: at least 3) is how much farther a point half a body
length (75 mm) from the centre moves by the rotation than the centre itself moves, per
cycle. ``benchmarks/search_quality.py --json FILE`` keeps every gait each method found (per
robot, preset and method seed); this script measures the turn-left and turn-right ones as
``sim_plausibility.py`` measures its own (a fresh robot at the cage centre, one cycle to
start, then 3 runs of 5 cycles at 0.1 s steps; on the harder robot aged 2 h as there) and
prints, per method and preset, the median purity over the rows, how many reach 3, and the
median turn speed. A few seconds: no search runs.

    python benchmarks/turn_purity.py FILE.json [--methods model+lib,"model+lib x2"]
"""

from __future__ import annotations

import argparse
import json
import statistics
from collections import defaultdict
from pathlib import Path

from search_quality import _config
from sim_plausibility import Measured, measure

from hsagait.gait import gait_from_pairs

TURNS = ("turn-left", "turn-right")
TARGET = 3.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("json", type=Path, help="a search_quality.py --json file")
    parser.add_argument(
        "--methods",
        default=None,
        help="comma-separated method labels as in the file (default: every method's gaits)",
    )
    args = parser.parse_args()
    try:
        rows = json.loads(args.json.read_text())
    except (OSError, ValueError) as exc:
        raise SystemExit(
            f"{args.json}: cannot read a search_quality.py --json file ({exc})"
        ) from None
    wanted = None if args.methods is None else [m.strip() for m in args.methods.split(",")]
    found: dict[tuple[str, str], list[Measured]] = defaultdict(list)
    for row in rows:
        if row.get("preset") not in TURNS:
            continue
        config = _config(int(row["seed"]), bool(row.get("harder")))
        for label, pairs in row["gaits"].items():
            if label.startswith("ref-") or (wanted is not None and label not in wanted):
                continue
            legs = {leg: (str(a), str(b)) for leg, (a, b) in pairs.items()}
            gait = gait_from_pairs(config, legs, name=row["preset"])
            hours = 2.0 if row.get("harder") else 0.0
            found[(row["preset"], label)].append(measure(config, gait, 0.1, hours=hours))
    if not found:
        raise SystemExit(f"{args.json}: no turn gaits for methods {wanted or 'any'}")
    print(f"turn purity of the gaits in {args.json} (point 75 mm out / centre, per cycle):")
    print(f"{'preset':11s} {'method':16s} {'rows':>4s} {'median':>6s} {'>= 3':>6s} {'°/s':>6s}")
    for (name, label), ms in sorted(found.items()):
        ratios = [m.turn_ratio for m in ms]
        speed = statistics.median(abs(m.speed(2)) for m in ms)
        ok = sum(r >= TARGET for r in ratios)
        print(
            f"{name:11s} {label:16s} {len(ms):4d} {statistics.median(ratios):6.1f} "
            f"{ok:3d}/{len(ms):<2d} {speed:6.2f}"
        )


if __name__ == "__main__":
    main()
