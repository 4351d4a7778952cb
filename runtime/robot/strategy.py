"""Component orderings and arm assignments (the paper's conclusion: "sorted/optimized
data ... would produce totally different results").

* ``order="file"``     the list as read (the paper's order)
* ``order="nearest"``  greedy nearest neighbour: from the arm's home, always the job
  whose feeder is nearest (in steps: x and y move together, so the time of a
  leg is ``max(|dx|, |dy|)``) to where the last job was placed
* ``assign="split"``   Robot 4: jobs sorted by the mean x of their feeder and their
  placement; the left half (rounded up) goes to arm 1, the right half to arm 2

>>> from pnl.runtime.robot.components import Component
>>> jobs = [Component(37, 400, 100), Component(0, 80, 100), Component(20, 250, 200)]
>>> halves = split(jobs)
>>> [c.feeder for c in halves[1]], [c.feeder for c in halves[2]]
([0, 20], [37])
>>> [c.feeder for c in nearest(jobs, (0, 14))]
[0, 20, 37]
"""

from __future__ import annotations

from collections.abc import Sequence

from pnl.runtime.robot.components import Component
from pnl.runtime.robot.geometry import GEOMETRY, Geometry, Position

ORDERS = ("file", "nearest")
ASSIGNMENTS = ("shared", "split")


def leg(a: Position, b: Position) -> int:
    """Time units of a move from ``a`` to ``b`` (x and y concurrently)."""
    return max(abs(a[0] - b[0]), abs(a[1] - b[1]))


def nearest(jobs: Sequence[Component], start: Position, g: Geometry = GEOMETRY) -> list[Component]:
    """Greedy nearest-neighbour order of ``jobs`` from ``start`` (ties: earlier in the list)."""
    left = list(jobs)
    out: list[Component] = []
    here = start
    while left:
        best = min(range(len(left)), key=lambda i: (leg(here, left[i].pick(g)), i))
        job = left.pop(best)
        out.append(job)
        here = job.place()
    return out


def split(jobs: Sequence[Component], g: Geometry = GEOMETRY) -> dict[int, list[Component]]:
    """Assign each job to the arm on its side; the two halves have equal size (+-1)."""
    keyed = sorted(range(len(jobs)), key=lambda i: (jobs[i].pick(g)[0] + jobs[i].place()[0], i))
    cut = (len(jobs) + 1) // 2
    left = sorted(keyed[:cut])
    right = sorted(keyed[cut:])
    return {1: [jobs[i] for i in left], 2: [jobs[i] for i in right]}


def prepare(
    jobs: Sequence[Component], order: str = "file", assign: str = "shared", g: Geometry = GEOMETRY
) -> list[Component] | dict[int, list[Component]]:
    """The component file(s) a robot reads: one shared list, or one list per arm."""
    if order not in ORDERS:
        raise ValueError(f"unknown order {order!r}: expected one of {', '.join(ORDERS)}")
    if assign not in ASSIGNMENTS:
        raise ValueError(f"unknown assignment {assign!r}: expected one of {', '.join(ASSIGNMENTS)}")
    if assign == "shared":
        return nearest(jobs, g.start(1), g) if order == "nearest" else list(jobs)
    halves = split(jobs, g)
    if order == "nearest":
        return {a: nearest(halves[a], g.start(a), g) for a in (1, 2)}
    return halves
