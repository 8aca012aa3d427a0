"""Online gait velocities on a wearing simulated robot: open loop, sessions, detection.

Run: python benchmarks/adaptation.py [--gaits gaits] [--seed 0] [--hours 2] [--size 0.3]
     [--repeats 3] [--ns 5] [--maintain-after 3] [--pairs 30] [--quick] [--tracker]
     [--markdown] [--write]

Every run works on a copy of ``--gaits`` (the library's files are never changed) and places
the robot at the N's first point facing along its first stroke, as benchmarks/trace.py does.
Poses are the simulator's truth (fast) unless ``--tracker`` (rendered camera + AprilTag).

1. **Open loop after one closed-loop N.** A robot aged ``--hours``: the open-loop N
   (``primary`` and ``aimed`` plans) from the measured velocities alone; then, on another
   robot aged the same, one closed-loop N (predictive tracer) whose readings become the
   gaits' online estimates, and the open-loop N again from those (the aimed plan
   ``--repeats`` times: open loop on this robot varies from run to run; the estimates are
   frozen after the closed-loop N). "completed": played to its end without a safety stop.
2. **Detection.** The gaits that N flagged as drifted, against the truth: each gait
   re-measured on that aged robot (10 x 5 cycles, as ``hsagait measure``) and judged by the
   same rule (``adapt.drift_sigmas``, ``adapt.drift_relative``) against its measured
   velocity; and the gaits flagged after the same closed-loop N on the fresh robot (false
   alarms).
3. **A session on a robot that keeps wearing** (``sim.fast_wear``: 60 x): ``--ns``
   closed-loop Ns in a row on one robot, without online estimates, with them (the library
   re-read before each N), and with them plus ``hsagait maintain`` (one refinement round per
   drifted gait, :mod:`hsagait.maintain`) after N ``--maintain-after``. Per N: duration
   (simulated s), corrective gaits, max cross-track error, the wear reached (mean servo
   hours) and the gaits flagged as drifted before it.

4. **Pairs** (``--pairs K``, part of ``--only open``): on one robot aged ``--hours`` that goes
   on wearing, K times in a row a closed-loop N (its readings update the online estimates)
   and right after it the aimed open-loop N from those estimates: how the open loop's
   figures spread over K draws of the same experiment, each with fresh estimates.

``--quick``: a 0.2 m N, one repeat, a session of 3 Ns with maintenance after N 2, and a
refinement budget of 60 evaluations. Prints tables; ``--write`` also writes them into
docs/adaptation.md ("## Measured figures").
"""

from __future__ import annotations

import argparse
import atexit
import dataclasses
import importlib.util
import math
import re
import shutil
import statistics
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from types import ModuleType

from hsagait.adapt import compare, drift_of, primary_axis
from hsagait.config import RobotConfig, load_config
from hsagait.factory import make_rig
from hsagait.library import shipped_folder
from hsagait.maintain import plan_maintenance, run_maintenance
from hsagait.measure import measure_gait
from hsagait.rig import Rig
from hsagait.search import RunSettings
from hsagait.trace import (
    GAIT_NAMES,
    TraceResult,
    TraceStopped,
    letter,
    load_library,
    trace,
    trace_open_loop,
)
from hsagait.trace.library import GaitLibrary
from hsagait.trace.paths import Polyline, check_in_workspace, place

REPO = Path(__file__).resolve().parents[1]
DOC = REPO / "docs" / "adaptation.md"
SECTION = "Measured figures"


def _trace_benchmark() -> ModuleType:
    """benchmarks/trace.py (its ``covered``), loaded by path: ``trace`` is also a stdlib name."""
    spec = importlib.util.spec_from_file_location(
        "bench_trace", Path(__file__).with_name("trace.py")
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


covered = _trace_benchmark().covered


def copy_library(source: Path) -> Path:
    """A scratch copy of the library's gait files (removed when the benchmark exits)."""
    scratch = tempfile.mkdtemp(prefix="hsagait-adaptation-")
    atexit.register(shutil.rmtree, scratch, ignore_errors=True)
    folder = Path(scratch) / "gaits"
    folder.mkdir()
    for path in sorted(source.glob("*.yaml")):
        shutil.copy(path, folder / path.name)
    return folder


def set_down(rig: Rig, path: Polyline) -> None:
    assert rig.sim is not None
    heading = math.atan2(path[1][1] - path[0][1], path[1][0] - path[0][0])
    rig.sim.place(path[0], heading)


def run_trace(rig: Rig, path: Polyline, library: GaitLibrary, plan: str | None) -> TraceResult:
    """One N from the path's first point: closed loop (``plan`` None) or open loop."""
    set_down(rig, path)
    try:
        if plan is None:
            return trace(rig, path, library)
        return trace_open_loop(rig, path, library, plan=plan)
    except TraceStopped as stop:
        return stop.result


def frozen(library: GaitLibrary) -> GaitLibrary:
    """The library with its online estimates in use but no longer updated."""
    return dataclasses.replace(library, recorder=None)


def wear_hours(rig: Rig) -> float:
    assert rig.sim is not None
    return float(rig.sim.wear.mean())  # type: ignore[attr-defined]


def _short(reason: str | None) -> str:
    if reason is None:
        return "-"
    wall = re.match(r"robot at \(([^)]*)\) came within", reason)
    return f"cage margin at ({wall.group(1)})" if wall else reason[:50]


def completed(result: TraceResult) -> str:
    """ "yes" for a run that played to its end; else the share of the path it had covered
    when a safety stop ended it (and where)."""
    s = result.summary
    if s.stopped is None:
        return "yes"
    return f"no: {100 * covered(result):.0f} %, {_short(s.stopped)}"


def trace_row(label: str, estimates: str, result: TraceResult) -> tuple[str, ...]:
    s = result.summary
    return (
        label,
        estimates,
        f"{1000 * s.max_cross_track:.1f}",
        f"{1000 * s.rms_cross_track:.1f}",
        f"{1000 * s.final_error:.1f}",
        f"{s.duration:.0f}",
        completed(result),
    )


def table(header: Sequence[str], rows: Sequence[Sequence[str]], markdown: bool) -> str:
    if markdown:
        lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        lines += ["| " + " | ".join(r) + " |" for r in rows]
        return "\n".join(lines)
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(header)]
    lines = ["  ".join(h.ljust(w) for h, w in zip(header, widths, strict=True))]
    lines += ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)) for r in rows]
    return "\n".join(lines)


# -- 1 and 2: open loop after one closed-loop N, detection --------------------------------------


def open_loop_and_detection(
    config: RobotConfig, source: Path, path: Polyline, hours: float, repeats: int, markdown: bool
) -> list[str]:
    out = []
    rows = []
    plans = ("primary", "aimed")
    with make_rig(config) as rig:
        assert rig.sim is not None
        rig.sim.age(hours)
        measured = load_library(source, config)
        for plan in plans:
            rows.append(
                trace_row(f"open loop, {plan}", "measured", run_trace(rig, path, measured, plan))
            )

    folder = copy_library(source)
    with make_rig(config) as rig:
        assert rig.sim is not None
        rig.sim.age(hours)
        closed = run_trace(rig, path, load_library(folder, config, online=True), None)
        rows.append(trace_row("closed loop (gathers the estimates)", "measured", closed))
        online = frozen(load_library(folder, config, online=True))
        notes = online.notes(config).online
        used = ", ".join(f"{name} {use.cycles}" for name, use in notes)
        for plan in plans:
            for k in range(repeats if plan == "aimed" else 1):
                label = f"open loop, {plan}" + (f" #{k + 1}" if repeats > 1 else "")
                rows.append(trace_row(label, "online", run_trace(rig, path, online, plan)))
        flagged = {name: drift_of(online[name], config) for name in GAIT_NAMES}
        truth = []
        for name in GAIT_NAMES:
            gait = online[name]
            velocity, _ = measure_gait(
                rig, gait, cycles=10, repeats=5, step_delay=online.delay(name)
            )
            assert gait.velocity is not None and velocity.std is not None
            se = tuple(s / math.sqrt(velocity.repeats) for s in velocity.std)
            axis = primary_axis(gait, config.body_length)
            truth.append(compare(gait.velocity, velocity.mean, se, axis, config.adapt))  # type: ignore[arg-type]

    fresh_folder = copy_library(source)
    with make_rig(config) as rig:
        run_trace(rig, path, load_library(fresh_folder, config, online=True), None)
        fresh = load_library(fresh_folder, config, online=True)
        false_alarms = {name: drift_of(fresh[name], config) for name in GAIT_NAMES}

    header = (
        "run",
        "velocities",
        "max xtrack mm",
        "RMS xtrack mm",
        "final err mm",
        "duration s",
        "completed",
    )
    out.append(
        f"### Open loop after one closed-loop N (robot aged {hours:g} h, seed {config.sim.seed})\n"
    )
    out.append(table(header, rows, markdown))
    out.append(f"\nonline estimates in use (steady cycles): {used}\n")

    def cell(drift: object) -> str:
        if drift is None:
            return "not judged"
        d = drift  # type: ignore[assignment]
        rel = "-" if d.relative is None else f"{100 * d.relative:+.0f} %"  # type: ignore[attr-defined]
        worst = max((z for z in d.sigmas if z is not None), default=0.0)  # type: ignore[attr-defined]
        mark = "DRIFTED" if d.flagged else "ok"  # type: ignore[attr-defined]
        return f"{mark} ({rel}, {worst:.1f} σ)"

    detection = []
    agree = judged = 0
    for name, real in zip(GAIT_NAMES, truth, strict=True):
        online_drift = flagged[name]
        if online_drift is not None:
            judged += 1
            agree += online_drift.flagged == real.flagged
        cycles = "-" if online_drift is None else str(online_drift.cycles)
        detection.append((name, cycles, cell(online_drift), cell(real), cell(false_alarms[name])))
    out.append(f"### Detection after {hours:g} h of wear\n")
    out.append(
        table(
            (
                "gait",
                "online cycles",
                "online estimate (worn)",
                "truth: re-measured (worn)",
                "online estimate (fresh robot)",
            ),
            detection,
            markdown,
        )
    )
    out.append(
        f"\n{judged} of {len(GAIT_NAMES)} gaits had enough online cycles to be judged; "
        f"{agree} of those judged as the re-measurement judges them. Cells: verdict (change "
        "along the gait's own axis, largest deviation in combined σ)\n"
    )
    return out


# -- 3: a session on a robot that keeps wearing ---------------------------------------------------


def session(
    config: RobotConfig,
    source: Path,
    path: Polyline,
    ns: int,
    mode: str,
    maintain_after: int,
    settings: RunSettings,
) -> list[tuple[str, ...]]:
    rows = []
    folder = copy_library(source)
    with make_rig(config.with_sim(fast_wear=True)) as rig:
        for n in range(1, ns + 1):
            online = mode != "without"
            library = load_library(folder if online else source, config, online=online)
            drifted = [
                name for name in GAIT_NAMES if (d := drift_of(library[name], config)) and d.flagged
            ]
            before = wear_hours(rig)
            t0 = time.perf_counter()
            result = run_trace(rig, path, library, None)
            s = result.summary
            rows.append(
                (
                    mode,
                    str(n),
                    f"{s.duration:.0f}",
                    str(s.corrections),
                    f"{1000 * s.max_cross_track:.1f}",
                    f"{before:.1f}",
                    ", ".join(drifted) if online else "-",
                    f"{time.perf_counter() - t0:.0f}",
                    completed(result),
                )
            )
            if mode == "maintain" and n == maintain_after:
                t1 = time.perf_counter()
                maintenance = plan_maintenance(folder, config, settings, logs_dir=folder / "logs")
                done = run_maintenance(rig, maintenance, settings)
                names = ", ".join(d.job.name + (" (old kept)" if d.kept else "") for d in done)
                names = names or "none drifted"
                rows.append(
                    (
                        mode,
                        "maintain",
                        "-",
                        "-",
                        "-",
                        f"{wear_hours(rig):.1f}",
                        names,
                        f"{time.perf_counter() - t1:.0f}",
                        "-",
                    )
                )
    return rows


def pairs(
    config: RobotConfig, source: Path, path: Polyline, hours: float, k: int, markdown: bool
) -> list[str]:
    """Part 4: ``k`` pairs of a closed-loop N and the aimed open-loop N right after it."""
    folder = copy_library(source)
    rows = []
    crosses = []
    done = 0
    with make_rig(config) as rig:
        assert rig.sim is not None
        rig.sim.age(hours)
        for n in range(k):
            wear = wear_hours(rig)
            closed = run_trace(rig, path, load_library(folder, config, online=True), None)
            online = frozen(load_library(folder, config, online=True))
            opened = run_trace(rig, path, online, "aimed")
            crosses.append(1000 * opened.summary.max_cross_track)
            done += opened.summary.stopped is None
            rows.append(
                (
                    str(n + 1),
                    f"{wear:.2f}",
                    f"{1000 * closed.summary.max_cross_track:.1f}",
                    f"{crosses[-1]:.1f}",
                    f"{1000 * opened.summary.rms_cross_track:.1f}",
                    completed(opened),
                )
            )
    header = (
        "pair",
        "wear h (start)",
        "closed loop max xtrack mm",
        "open loop (aimed, online) max xtrack mm",
        "its RMS mm",
        "completed",
    )
    within = sum(1 for c in crosses if c <= 60.0)
    return [
        f"### Pairs: a closed-loop N, then the aimed open loop from its estimates ({k} times, "
        f"robot aged {hours:g} h and wearing on, seed {config.sim.seed})\n",
        table(header, rows, markdown),
        f"\nopen loop max cross-track: median {statistics.median(crosses):.1f} mm, "
        f"from {min(crosses):.1f} to {max(crosses):.1f}; within 60 mm {within} of {k}, "
        f"completed {done} of {k}\n",
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gaits", type=Path, default=shipped_folder())
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--hours", type=float, default=2.0, help="wear for parts 1 and 2")
    parser.add_argument("--size", type=float, default=0.30, help="N height (m)")
    parser.add_argument("--repeats", type=int, default=3, help="open-loop runs per plan")
    parser.add_argument("--ns", type=int, default=5, help="closed-loop Ns per session")
    parser.add_argument("--maintain-after", type=int, default=3)
    parser.add_argument("--pairs", type=int, default=30, help="closed/open-loop pairs (part 4)")
    parser.add_argument("--budget", default=None, help="refinement budget (default: a round)")
    parser.add_argument("--quick", action="store_true", help="a smaller, shorter run")
    parser.add_argument("--tracker", action="store_true", help="poses through the tracker")
    parser.add_argument("--only", choices=("open", "session"), default=None)
    parser.add_argument("--markdown", action="store_true", help="Markdown tables")
    parser.add_argument(
        "--write", action="store_true", help=f'also write into docs/adaptation.md ("## {SECTION}")'
    )
    args = parser.parse_args()
    if args.quick:
        args.size, args.repeats, args.ns, args.maintain_after, args.pairs = 0.2, 1, 3, 2, 2
        args.budget = args.budget or "60"
    markdown = args.markdown or args.write
    config = load_config(search_cwd=False).with_robot("sim")
    config = config.with_sim(seed=args.seed, pose="tracker" if args.tracker else "truth")
    path = place(letter("N", args.size), "center", config.workspace)
    check_in_workspace(path, config.workspace, "N")
    started = time.perf_counter()
    out: list[str] = []
    if args.only in (None, "open"):
        out += open_loop_and_detection(config, args.gaits, path, args.hours, args.repeats, markdown)
        if args.pairs > 0:
            out += pairs(config, args.gaits, path, args.hours, args.pairs, markdown)
        print("\n".join(out), flush=True)
    if args.only in (None, "session"):
        settings = RunSettings(budget=args.budget)
        rows = []
        for mode in ("without", "online", "maintain"):
            rows += session(config, args.gaits, path, args.ns, mode, args.maintain_after, settings)
        header = (
            "estimates",
            "N",
            "duration s",
            "corrections",
            "max xtrack mm",
            "wear h (start)",
            "drifted (before)",
            "wall s",
            "completed",
        )
        part = [
            f"### A session of {args.ns} closed-loop Ns on a robot that keeps wearing "
            f"(fast wear, seed {args.seed}; maintain after N {args.maintain_after})\n",
            table(header, rows, markdown),
            "",
        ]
        print("\n".join(part), flush=True)
        out += part
    took = time.perf_counter() - started
    command = "python benchmarks/adaptation.py" + "".join(f" {a}" for a in sys.argv[1:])
    footer = f"({args.size * 100:.0f} cm N; `{command}`, {took:.0f} s wall)"
    print(footer)
    if args.write:
        write_section("\n".join([*out, footer]))


def write_section(body: str) -> None:
    from hsagait.fileio import write_markdown_section

    write_markdown_section(DOC, SECTION, body, "Adaptation")


if __name__ == "__main__":
    main()
