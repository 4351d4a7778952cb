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

Besides, ``swept`` counts the moves between consecutive states during which the
bodies would overlap if both arms moved linearly over the time unit (the
continuous-time view; exact interval arithmetic on the gaps DX(s), y1(s) - y2(s)).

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
from fractions import Fraction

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


def _open_interval(
    a: Fraction, b: Fraction, lo: Fraction, hi: Fraction
) -> tuple[Fraction, Fraction]:
    """``{s in [0, 1] : lo < a + b s < hi}`` as an interval (empty when start >= end)."""
    if b == 0:
        return (Fraction(0), Fraction(1)) if lo < a < hi else (Fraction(1), Fraction(0))
    s1, s2 = (lo - a) / b, (hi - a) / b
    if s1 > s2:
        s1, s2 = s2, s1
    return max(s1, Fraction(0)), min(s2, Fraction(1))


def swept_overlap(g: Geometry, a1: Position, a2: Position, b1: Position, b2: Position) -> bool:
    """Do the bodies overlap at some moment while arm 1 moves ``a1 -> b1`` and arm 2
    ``a2 -> b2`` linearly over one time unit?"""
    dx0 = Fraction(a2[0] - a1[0])
    dx1 = Fraction(b2[0] - b1[0])
    c0 = Fraction(a1[1] - a2[1])
    c1 = Fraction(b1[1] - b2[1])
    t = Fraction(g.thickness)
    big = Fraction(10**9)
    x_lo, x_hi = _open_interval(dx0, dx1 - dx0, -big, Fraction(0))
    y_lo, y_hi = _open_interval(c0, c1 - c0, -t, t)
    return max(x_lo, y_lo) < min(x_hi, y_hi)


@dataclass
class CheckReport:
    states: int = 0  # states checked
    collisions: int = 0  # states with overlapping bodies
    out_of_range: int = 0  # states with an arm outside its movable range
    swept: int = 0  # moves that overlap in continuous time (linear motion over the unit)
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
        self._last: tuple[Position, Position] | None = None

    def feed(self, time: int, p1: Position, p2: Position) -> None:
        g, rep = self.g, self.report
        rep.states += 1
        if self._last is not None and swept_overlap(g, *self._last, p1, p2):
            rep.swept += 1
        self._last = (p1, p2)
        if not (g.in_reach(1, p1) and g.in_reach(2, p2)):
            rep.out_of_range += 1
        if overlap(body(g, 1, p1), body(g, 2, p2)):
            rep.collisions += 1
            if rep.first is None:
                rep.first = time
            if len(rep.times) < 20:
                rep.times.append(time)
