"""Which gaits do the searches pick? A fingerprint for "behaviour unchanged" refactors.

Runs the searches of ``search_quality.py`` (same robots, rig and hints, no valuation) and
prints each case's chosen gait and evaluations used, then one digest over all of them. Run it
before and after a change that must not move the search: the digests match, or ``--compare``
names each case whose gait moved.

    python benchmarks/search_identity.py [--robots 1-10] [--methods model+lib,paper]
        [--method-seeds 0,1,2] [--twice] [--jobs 2] [--json FILE] [--compare FILE]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from search_quality import _config, method_gait
from walk_calibration import seeds_of

from hsagait.reward import PRESETS, preset

Job = tuple[int, str, str, int, int]


def one(job: Job) -> dict[str, Any]:
    seed, name, method, rounds, method_seed = job
    config = _config(seed, harder=False)
    pairs, used = method_gait(config, preset(name), method, rounds, 0.0, method_seed)
    return {
        "case": f"robot {seed} {name} {method} x{rounds} seed {method_seed}",
        "gait": {leg: list(pair) for leg, pair in sorted(pairs.items())},
        "used": round(used, 6),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", default="1-10", help="simulator seeds: 1-10 or 1,4,7")
    parser.add_argument("--presets", default=",".join(PRESETS))
    parser.add_argument("--methods", default="model+lib")
    parser.add_argument("--method-seeds", default="0,1,2")
    parser.add_argument("--twice", action="store_true", help="also at twice the robot time")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--json", default=None, help="write the cases here")
    parser.add_argument("--compare", default=None, help="an earlier --json: list what moved")
    args = parser.parse_args()
    jobs: list[Job] = [
        (s, p, m, r, ms)
        for ms in seeds_of(args.method_seeds)
        for m in args.methods.split(",")
        for r in ((1, 2) if args.twice else (1,))
        for s in seeds_of(args.robots)
        for p in args.presets.split(",")
    ]
    t0 = time.monotonic()
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        rows = list(pool.map(one, jobs))
    for row in rows:
        gait = " ".join(f"{leg}:{a}/{b}" for leg, (a, b) in row["gait"].items())
        print(f"{row['case']:<40} {gait}  used {row['used']:.3f}")
    digest = hashlib.sha256(json.dumps(rows, sort_keys=True).encode()).hexdigest()[:16]
    print(f"{len(rows)} searches in {time.monotonic() - t0:.0f} s; digest {digest}")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1), encoding="utf-8")
    if args.compare:
        before = {r["case"]: r for r in json.loads(Path(args.compare).read_text())}
        moved = [r["case"] for r in rows if before.get(r["case"]) != r]
        print(f"moved against {args.compare}: {len(moved)} of {len(rows)}")
        for case in moved:
            print(f"  {case}")
        sys.exit(1 if moved else 0)


if __name__ == "__main__":
    main()
