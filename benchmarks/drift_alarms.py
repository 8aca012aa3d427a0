"""Drift alarms on fresh robots after the README's session (issue 33 item 2).

Run: python benchmarks/drift_alarms.py [--seeds 0-19] [--jobs 2] [--keep DIR] [--skip-search]
(about a minute of CPU a robot; 25 s with --skip-search)

For each simulator seed, in an empty folder, it runs the README's commands as a new user
does (``search --reward forward``, ``search --reward all``, ``measure`` of the six gaits,
``trace letter N``, ``trace letter N --open-loop``, ``trace shape circle --size 0.15``,
``goto 0.45 0.10 --theta 1.57``), each its own ``hsagait`` process on that seed, then judges
every gait file the session left with :func:`hsagait.adapt.drift_of`: a fresh robot has not
changed, so every flagged gait is a false alarm. So is every "changed suddenly" line a
command printed (hsagait/damage.py). ``--skip-search`` leaves the two searches out: the
commands then use the shipped library (copied into the folder as they go). It prints each
robot's alarms, then the count over all robots. ``--keep DIR`` keeps each robot's folder
(DIR/seed-K); with an existing DIR/seed-K it re-judges that folder's gaits without running
anything (to try another drift rule on the same data). Writes nothing else.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from walk_calibration import seeds_of

from hsagait.adapt import drift_of
from hsagait.config import load_config
from hsagait.gait import load_gait

GAITS = ("forward", "backward", "left", "right", "turn-left", "turn-right")
SESSION = (
    ("search", "--reward", "forward"),
    ("search", "--reward", "all"),
    ("measure", *(f"gaits/{g}.yaml" for g in GAITS)),
    ("trace", "letter", "N"),
    ("trace", "letter", "N", "--open-loop"),
    ("trace", "shape", "circle", "--size", "0.15"),
    ("goto", "0.45", "0.10", "--theta", "1.57"),
)


def run_session(folder: Path, seed: int, skip_search: bool) -> None:
    """The README's commands in ``folder`` on robot ``seed`` (exit codes are not judged:
    the open-loop N stops at the cage wall by design)."""
    folder.mkdir(parents=True, exist_ok=True)
    for args in SESSION:
        if skip_search and args[0] == "search":
            continue
        with open(folder / "session.txt", "a", encoding="utf-8") as out:
            subprocess.run(
                [sys.executable, "-m", "hsagait", *args, "--seed", str(seed)],
                cwd=folder,
                stdout=out,
                stderr=subprocess.STDOUT,
                check=False,
            )


def judge(folder: Path) -> list[str]:
    """One line per drifted gait of the session in ``folder``, and one per sudden change a
    command reported."""
    config = load_config(search_cwd=False)
    lines = [
        line.split(": ", 1)[1]
        for line in (folder / "session.txt").read_text(encoding="utf-8").splitlines()
        if line.startswith("warning: the robot changed suddenly")
    ]
    for name in GAITS:
        path = folder / "gaits" / f"{name}.yaml"
        if not path.exists():
            lines.append(f"{name}: no gait file (the session failed: see session.txt)")
            continue
        drift = drift_of(load_gait(path, config), config)
        if drift is not None and drift.flagged:
            lines.append(f"{name}: {drift.summary()} over {drift.cycles} cycles")
    return lines


def robot(seed: int, keep: Path | None, skip_search: bool) -> tuple[int, list[str]]:
    if keep is not None:
        folder = keep / f"seed-{seed}"
        if not (folder / "gaits").exists():
            run_session(folder, seed, skip_search)
        return seed, judge(folder)
    with tempfile.TemporaryDirectory(prefix="hsagait-drift-") as tmp:
        run_session(Path(tmp), seed, skip_search)
        return seed, judge(Path(tmp))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="0-19", help="simulator seeds: 0-19 or 1,4,7")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--keep", type=Path, help="keep (or re-judge) each robot's folder here")
    parser.add_argument("--skip-search", action="store_true", help="use the shipped library")
    args = parser.parse_args()
    seeds = seeds_of(args.seeds)
    alarms = 0
    n = len(seeds)
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        for seed, lines in pool.map(robot, seeds, [args.keep] * n, [args.skip_search] * n):
            alarms += len(lines)
            print(f"robot {seed}: " + ("; ".join(lines) if lines else "no alarm"), flush=True)
    print(f"{alarms} alarm(s) (drift or sudden change) on {n} fresh robots (target: at most 1)")


if __name__ == "__main__":
    main()
