"""The independent geometric collision checker.

It knows nothing of the collision manager, the net or the safety distance:
from the arms' recorded positions it builds each arm's body as a rectangle
(from its base to its tip, ``thickness`` high, centred on the arm's y) and
reports every time step at which the two bodies overlap with a positive area
(touching borders is no collision), plus every position outside the arm's
movable range.

``states`` are ``(time, (x1, y1), (x2, y2))`` in steps, in time order, one
per instant at which something happened; a position holds until the next
state, so checking every recorded state checks every time step.

>>> ok = check_states([(0, (0, 14), (50, 14)), (5, (30, 14), (31, 14))])
>>> ok.collisions, ok.states
(0, 2)
>>> bad = check_states([(0, (0, 14), (50, 14)), (5, (31, 14), (30, 17))])
>>> bad.collisions, bad.first
(1, 5)
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

from pnl.runtime.robot.geometry import GEOMETRY, Geometry, Position

Rect = tuple[float, float, float, float]  # x0, x1, y0, y1 (x0 < x1, y0 < y1)


def body(g: Geometry, arm: int, pos: Position) -> Rect:
    """The rectangle an arm occupies: base edge to tip in x, ``thickness`` around y."""
    x, y = pos
    half = g.thickness / 2
    if arm == 1:
        return (-1.0, float(x), y - half, y + half)  # the base rail lies left of x = 0
    return (float(x), g.width + 1.0, y - half, y + half)


def overlap(a: Rect, b: Rect) -> bool:
    """Positive-area intersection of two rectangles."""
    return min(a[1], b[1]) > max(a[0], b[0]) and min(a[3], b[3]) > max(a[2], b[2])


@dataclass
class CheckReport:
    states: int = 0  # states checked
    collisions: int = 0  # states with overlapping bodies
    out_of_range: int = 0  # states with an arm outside its movable range
    first: int | None = None  # time of the first collision
    times: list[int] = field(default_factory=list)  # first few collision times

    @property
    def ok(self) -> bool:
        return self.collisions == 0 and self.out_of_range == 0


def check_states(
    states: Iterable[tuple[int, Position, Position]], g: Geometry = GEOMETRY
) -> CheckReport:
    """Check every recorded state; see the module docstring."""
    checker = StreamingChecker(g)
    for time, p1, p2 in states:
        checker.feed(time, p1, p2)
    return checker.report


class StreamingChecker:
    """The same check, fed one state at a time (used during a run)."""

    def __init__(self, g: Geometry = GEOMETRY) -> None:
        self.g = g
        self.report = CheckReport()

    def feed(self, time: int, p1: Position, p2: Position) -> None:
        g, rep = self.g, self.report
        rep.states += 1
        if not (g.in_reach(1, p1) and g.in_reach(2, p2)):
            rep.out_of_range += 1
        if overlap(body(g, 1, p1), body(g, 2, p2)):
            rep.collisions += 1
            if rep.first is None:
                rep.first = time
            if len(rep.times) < 20:
                rep.times.append(time)
