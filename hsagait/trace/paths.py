"""Paths to trace: letters as continuous polylines, polylines from CSV or YAML, placement.

A path is a tuple of (x, y) waypoints in metres in the table frame. Letters are drawn in a
unit box (height 1) and scaled so their height is ``size``; the N is 0.75 wide, so the default
30 cm N is 22.5 cm wide, as in the paper.
"""

from __future__ import annotations

import csv
import io
import itertools
import math
from collections.abc import Iterable, Sequence
from pathlib import Path

from hsagait.config import WorkspaceConfig
from hsagait.errors import Choice, TraceError, choices, did_you_mean
from hsagait.fileio import read_yaml

Point = tuple[float, float]
Polyline = tuple[Point, ...]

DEFAULT_LETTER_HEIGHT = 0.30  # m: the paper's closed-loop N


class Placement(Choice):
    """Where a path goes in the table frame (the ``placement`` setting; :func:`place`)."""

    CENTER = "center"
    ROBOT = "robot"
    TABLE = "table"


PLACEMENTS = Placement.names()

# Unit-height letters drawn as one continuous stroke each (x right, y up), start first.
LETTERS: dict[str, Polyline] = {
    "C": ((0.75, 1.0), (0.0, 1.0), (0.0, 0.0), (0.75, 0.0)),
    "I": ((0.0, 0.0), (0.0, 1.0)),
    "L": ((0.0, 1.0), (0.0, 0.0), (0.6, 0.0)),
    "M": ((0.0, 0.0), (0.0, 1.0), (0.375, 0.4), (0.75, 1.0), (0.75, 0.0)),
    "N": ((0.0, 0.0), (0.0, 1.0), (0.75, 0.0), (0.75, 1.0)),
    "S": ((0.75, 1.0), (0.0, 1.0), (0.0, 0.5), (0.75, 0.5), (0.75, 0.0), (0.0, 0.0)),
    "U": ((0.0, 1.0), (0.0, 0.0), (0.75, 0.0), (0.75, 1.0)),
    "V": ((0.0, 1.0), (0.375, 0.0), (0.75, 1.0)),
    "W": ((0.0, 1.0), (0.1875, 0.0), (0.375, 0.6), (0.5625, 0.0), (0.75, 1.0)),
    "Z": ((0.0, 1.0), (0.75, 1.0), (0.0, 0.0), (0.75, 0.0)),
}


def known_letters() -> tuple[str, ...]:
    """The letters :func:`letter` can draw."""
    return tuple(sorted(LETTERS))


def letter(name: str, size: float = DEFAULT_LETTER_HEIGHT) -> Polyline:
    """The polyline of a letter ``size`` metres tall, bottom-left corner at the origin."""
    key = name.strip().upper()
    if key not in LETTERS:
        raise TraceError(
            f"unknown letter '{name}'{did_you_mean(key, LETTERS)}; "
            f"known letters: {choices(known_letters())}"
        )
    if not math.isfinite(size) or size <= 0:
        raise TraceError(
            f"{{size}}: value {size:g} must be a height in metres greater than 0",
            fields=("size",),
        )
    return tuple((x * size, y * size) for x, y in LETTERS[key])


def letter_size_range(
    name: str, workspace: WorkspaceConfig, tolerance: tuple[float, float, float]
) -> tuple[float, float]:
    """The letter heights (m) that a trace can follow: (smallest, largest).

    Smallest: the letter's shortest stroke is as long as the position drift tolerance (a
    shorter one lies inside the tolerance band, where the closed loop cannot tell strokes
    apart). Largest: the letter, centred, keeps ``workspace.margin`` plus that tolerance
    from every wall (the loop lets the robot drift by up to the tolerance before it
    corrects, and a pose within the margin stops the trace).
    """
    unit = LETTERS[name.strip().upper()]
    position = max(tolerance[0], tolerance[1])
    shortest = min(math.dist(a, b) for a, b in itertools.pairwise(unit))
    xmin, ymin, xmax, ymax = bounds(unit)
    room = workspace.size - 2 * (workspace.margin + position)
    return (position / shortest, room / max(xmax - xmin, ymax - ymin))


def check_letter_size(
    name: str, size: float, workspace: WorkspaceConfig, tolerance: tuple[float, float, float]
) -> None:
    """Refuse a letter height outside :func:`letter_size_range`, saying the range."""
    low, high = letter_size_range(name, workspace, tolerance)
    if high < low:
        raise TraceError(
            f"{{size}}: no letter {name.strip().upper()} fits this cage with drift tolerance "
            f"{max(tolerance[0], tolerance[1]):g} m: the {workspace.size:g} m cage less "
            f"{workspace.margin:g} m margin and the tolerance each side leaves "
            f"{workspace.size - 2 * (workspace.margin + max(tolerance[:2])):.3f} m; use a "
            "smaller {tolerance}",
            fields=("size", "tolerance"),
        )
    if not low - 1e-9 <= size <= high + 1e-9:
        why = (
            "its strokes would be shorter than the drift tolerance"
            if size < low
            else "it would come closer to the cage walls than the margin plus the drift tolerance"
        )
        raise TraceError(
            f"{{size}}: a letter {name.strip().upper()} {size:g} m tall cannot be traced: "
            f"{why}; use a height in [{low:.3f}, {high:.3f}] m",
            fields=("size",),
        )


def check_path(points: Sequence[Sequence[float]], source: str) -> Polyline:
    """Validate a polyline: finite numbers, at least two distinct points; drop repeats."""
    if len(points) == 0:
        raise TraceError(f"{source}: the path is empty; a path needs at least 2 points")
    out: list[Point] = []
    for i, p in enumerate(points):
        x, y = float(p[0]), float(p[1])
        if not (math.isfinite(x) and math.isfinite(y)):
            raise TraceError(f"{source}: point {i + 1} ({x:g}, {y:g}) is not a finite number")
        if out and math.hypot(x - out[-1][0], y - out[-1][1]) < 1e-9:
            continue
        out.append((x, y))
    if len(out) < 2:
        raise TraceError(
            f"{source}: the path has only 1 distinct point; a path needs at least 2 points"
        )
    return tuple(out)


def _number(text: str) -> float | None:
    try:
        value = float(text)
    except ValueError:
        return None
    return value


def _is_header(cells: Sequence[str]) -> bool:
    """Column names such as ``x,y`` or ``x_m, y_m``: two cells, each a name (starting with a
    letter, not a number such as ``nan``), never a malformed row of numbers."""
    return len(cells) == 2 and all(
        c[:1].isalpha() and _number(c) is None and all(ch.isalnum() or ch in "_ ()[]/" for ch in c)
        for c in cells
    )


def parse_csv(text: str, source: str) -> Polyline:
    """Points from CSV text: one ``x,y`` per line (metres), optional header, ``#`` comments."""
    points: list[Point] = []
    header_seen = False
    for lineno, row in enumerate(csv.reader(io.StringIO(text)), start=1):
        cells = [c.strip() for c in row]
        if not cells or all(c == "" for c in cells) or cells[0].startswith("#"):
            continue
        numbers = [_number(c) for c in cells]
        if len(cells) == 2 and all(n is not None for n in numbers):
            points.append((numbers[0], numbers[1]))  # type: ignore[arg-type]
            continue
        if not points and not header_seen and _is_header(cells):
            header_seen = True  # a header such as "x,y"
            continue
        shown = ",".join(cells)
        shown = shown if len(shown) <= 40 else shown[:37] + "..."
        raise TraceError(f"{source}: line {lineno}: expected two numbers 'x,y', got '{shown}'")
    return check_path(points, source)


def parse_yaml_points(data: object, source: str) -> Polyline:
    """Points from YAML data: a list of [x, y], or a mapping with ``points: [[x, y], ...]``."""
    raw = data.get("points") if isinstance(data, dict) else data
    if isinstance(data, dict) and "points" not in data:
        raise TraceError(f"{source}: expected a 'points' list of [x, y] pairs (metres)")
    if raw is None:
        raw = []
    if not isinstance(raw, list):
        raise TraceError(f"{source}: expected a list of [x, y] pairs (metres), got {raw!r:.40}")
    points: list[Point] = []
    for i, p in enumerate(raw):
        ok = (
            isinstance(p, (list, tuple))
            and len(p) == 2
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in p)
        )
        if not ok:
            raise TraceError(f"{source}: point {i + 1}: expected [x, y] (two numbers), got {p!r}")
        points.append((float(p[0]), float(p[1])))
    return check_path(points, source)


def load_path(path: Path) -> Polyline:
    """A polyline from a ``.csv`` file or a ``.yaml``/``.yml`` file."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in (".yaml", ".yml"):
        return parse_yaml_points(read_yaml(path, TraceError), str(path))
    if suffix != ".csv":
        raise TraceError(f"{path}: unknown path file type '{suffix}'; use .csv, .yaml or .yml")
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise TraceError(f"{path}: file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise TraceError(f"{path}: cannot read ({exc.__class__.__name__}: {exc})") from None
    return parse_csv(text, str(path))


def bounds(points: Iterable[Point]) -> tuple[float, float, float, float]:
    """(xmin, ymin, xmax, ymax)."""
    xs, ys = zip(*points, strict=True)
    return (min(xs), min(ys), max(xs), max(ys))


def translate(points: Polyline, dx: float, dy: float) -> Polyline:
    return tuple((x + dx, y + dy) for x, y in points)


def check_placement(placement: str) -> Placement:
    """The placement called ``placement``; an unknown name is refused."""
    return Placement.parse(placement, "placement", TraceError)


def place(
    points: Polyline, placement: str, workspace: WorkspaceConfig, robot: Point | None = None
) -> Polyline:
    """Put a path in the table frame.

    ``center``: its bounding box centred on the cage centre; ``robot``: its first point at
    ``robot`` (the robot's current position); ``table``: as given (table-frame coordinates).
    """
    chosen = check_placement(placement)
    if chosen == Placement.TABLE:
        return points
    if chosen == Placement.CENTER:
        xmin, ymin, xmax, ymax = bounds(points)
        cx, cy = workspace.center
        return translate(points, cx - (xmin + xmax) / 2, cy - (ymin + ymax) / 2)
    if chosen == Placement.ROBOT:
        if robot is None:
            raise TraceError("placement 'robot' needs the robot's position")
        return translate(points, robot[0] - points[0][0], robot[1] - points[0][1])
    return points


def check_in_workspace(
    points: Polyline, workspace: WorkspaceConfig, source: str, *, sized: bool = True
) -> None:
    """Refuse a path larger than the usable cage, or with a point closer to a wall than margin.
    ``sized``: the path was made at a size the user chose (a letter's, a shape's ``{size}``);
    else it is a file's points as given."""
    xmin, ymin, xmax, ymax = bounds(points)
    usable = workspace.size - 2 * workspace.margin
    width, height = xmax - xmin, ymax - ymin
    if width > usable + 1e-9 or height > usable + 1e-9:
        smaller = "use a smaller {size}" if sized else "scale the path's points down (metres)"
        raise TraceError(
            f"{source}: the path is {width:.3f} m x {height:.3f} m, larger than the workspace "
            f"({usable:.3f} m usable: {workspace.size:g} m cage less {workspace.margin:g} m "
            f"margin each side); {smaller}",
            fields=("size",) if sized else (),
        )
    for i, (x, y) in enumerate(points):
        d = workspace.distance_to_wall(x, y)
        if d < workspace.margin - 1e-9:
            raise TraceError(
                f"{source}: point {i + 1} ({x:.3f}, {y:.3f}) is {d:.3f} m from the cage wall; "
                f"points must stay {workspace.margin:g} m inside (workspace.margin); "
                "try {placement} center",
                fields=("placement",),
            )


def path_length(points: Polyline) -> float:
    return sum(math.dist(a, b) for a, b in itertools.pairwise(points))


def cross_track_error(points: Polyline, x: float, y: float) -> float:
    """Distance (m) from (x, y) to the nearest point of the polyline."""
    best = math.inf
    for (ax, ay), (bx, by) in itertools.pairwise(points):
        vx, vy = bx - ax, by - ay
        length2 = vx * vx + vy * vy
        u = 0.0 if length2 == 0 else max(0.0, min(1.0, ((x - ax) * vx + (y - ay) * vy) / length2))
        best = min(best, math.hypot(x - (ax + u * vx), y - (ay + u * vy)))
    return best
