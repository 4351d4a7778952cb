"""Unboundedness proofs: Karp-Miller coverability and pumping witnesses.

:func:`coverability` explores breadth first and, for every new marking ``m2``, looks for an
ancestor ``m1`` on its firing path with ``m2 >= m1`` and ``m2 != m1``.  The sequence ``s``
from ``m1`` to ``m2`` can then be fired again from ``m2`` and again forever — *provided* the
increase ``m2 - m1`` touches no place that an inhibitor arc reads and no place with a
capacity (those are the only non-monotone parts of the firing rule).  Such a pair is a
:class:`Pump`: a sound proof that every place in the increase is unbounded, with a replayable
witness (``prefix`` reaches ``m1``, then ``cycle`` may be repeated).

For nets without inhibitor arcs and capacities this is the Karp-Miller construction: the
increased places are accelerated to omega and the search goes on, so it terminates and yields
the exact set of unbounded places and the exact bound of every other place (the maxima of the
coverability set).  With inhibitor arcs or capacities there is no acceleration: a pump is
still a proof, but the absence of one within the budget proves nothing (``complete`` False).

>>> from pnl.build import NetBuilder
>>> b = NetBuilder("n"); _ = b.place("A", 1); _ = b.place("B")
>>> _ = b.transition("T", pre={"A": 1}, post={"A": 1, "B": 1})
>>> r = coverability(b.build())
>>> r.complete, r.unbounded, r.pump.cycle if r.pump else None
(True, frozenset({1}), [0])
"""

from __future__ import annotations

import time
from collections.abc import Collection, Sequence
from dataclasses import dataclass

from pnl.firing import rules
from pnl.ir import Net

OMEGA = -1


@dataclass(frozen=True)
class Pump:
    prefix: list[int]  # transitions from the initial marking to m1
    cycle: list[int]  # transitions from m1 to m2 >= m1, repeatable forever
    places: frozenset[int]  # the places it increases


@dataclass(frozen=True)
class Coverability:
    complete: bool  # True: `unbounded` is exactly the set of unbounded places, bounds exact
    unbounded: frozenset[int]
    bounds: dict[int, int]  # for the other places (exact only when complete)
    pump: Pump | None  # one witness for unboundedness (None if bounded or not found)
    nodes: int
    reason: str | None = None


@dataclass(frozen=True, slots=True)
class _Step:
    """A transition as the search fires it on markings with :data:`OMEGA` entries."""

    need: tuple[tuple[int, int], ...]  # (place, tokens): pre and read arcs, the largest weight
    inhibit: tuple[tuple[int, int], ...]  # (place, weight): enabled while m[p] < weight
    caps: tuple[tuple[int, int], ...]  # (place, limit): enabled while m[p] <= limit
    delta: tuple[int, ...]  # the change of every place

    def enabled(self, m: tuple[int, ...]) -> bool:
        """Whether the step may fire at ``m`` (omega covers any need, defeats any limit)."""
        return (
            all(m[p] == OMEGA or m[p] >= w for p, w in self.need)
            and not any(m[p] == OMEGA or m[p] >= w for p, w in self.inhibit)
            and not any(m[p] == OMEGA or m[p] > lim for p, lim in self.caps)
        )

    def fire(self, m: tuple[int, ...]) -> list[int]:
        """The marking after firing at ``m`` (omega stays omega)."""
        return [v if v == OMEGA else v + d for v, d in zip(m, self.delta, strict=True)]


def _steps(net: Net, uncapped: Collection[int]) -> list[_Step]:
    """The transitions of ``net`` as steps (the firing rule of :func:`pnl.firing.rules`);
    those in ``uncapped`` ignore capacities."""
    out = []
    for r in rules(net, uncapped):
        delta = [0] * len(net.places)
        for p, d in r.change:
            delta[p] = d
        out.append(_Step(r.need, r.inhibit, r.room, tuple(delta)))
    return out


def _increase(old: Sequence[int], new: Sequence[int]) -> list[int]:
    """The places where ``new`` exceeds ``old`` when ``new`` covers ``old`` (every place
    at least as large, omega only where ``new`` has it), else none."""
    covers = all(
        o == OMEGA and v == OMEGA or o != OMEGA and (v == OMEGA or v >= o)
        for o, v in zip(old, new, strict=True)
    )
    if not covers:
        return []
    return [
        p
        for p, (o, v) in enumerate(zip(old, new, strict=True))
        if o != OMEGA and (v == OMEGA or v > o)
    ]


class _Search:
    """The breadth-first coverability tree: markings by node, each node's parent and the
    transition leading there; the unbounded places found and the first pump."""

    def __init__(self, net: Net, uncapped: Collection[int]) -> None:
        inhibited = {p for t in net.transitions for p, _ in t.inhibit}
        capped = {p.index for p in net.places if p.capacity is not None}
        self.blocked = inhibited | capped  # an increase there repeats nothing
        self.accelerate = not self.blocked
        self.steps = _steps(net, uncapped)
        m0 = net.initial_marking()
        self.nodes: list[tuple[int, ...]] = [m0]
        self.parent = [-1]
        self.via = [-1]
        self.seen = {m0: 0}
        self.unbounded: set[int] = set()
        self.pump: Pump | None = None

    def path(self, i: int) -> list[int]:
        """The transitions from the root to node ``i``."""
        out: list[int] = []
        while self.parent[i] >= 0:
            out.append(self.via[i])
            i = self.parent[i]
        out.reverse()
        return out

    def expand(self, head: int) -> None:
        """Add the successors of node ``head`` not seen before (after acceleration)."""
        m = self.nodes[head]
        for ti, step in enumerate(self.steps):
            if not step.enabled(m):
                continue
            new = step.fire(m)
            self._pumps(head, ti, m, new)
            key = tuple(new)
            if key in self.seen:
                continue
            self.seen[key] = len(self.nodes)
            self.nodes.append(key)
            self.parent.append(head)
            self.via.append(ti)

    def _pumps(self, head: int, ti: int, m: tuple[int, ...], new: list[int]) -> None:
        """Look for covered ancestors of ``new`` (the successor of node ``head`` by ``ti``)
        on the parent chain of ``head``, head included: their increases are unbounded
        (kept as the pump when it is the first and ``m`` has no omega) and, when the net
        allows it, accelerated to omega in ``new``."""
        a = head
        while a >= 0:
            up = _increase(self.nodes[a], new)
            if up and not any(p in self.blocked for p in up):
                if self.pump is None and OMEGA not in m:
                    prefix = self.path(a)
                    cycle = self.path(head)[len(prefix) :] + [ti]
                    self.pump = Pump(prefix, cycle, frozenset(up))
                self.unbounded.update(up)
                if self.accelerate:
                    for p in up:
                        new[p] = OMEGA
            a = self.parent[a]

    def bounds(self, n_places: int) -> dict[int, int]:
        """The largest value of every place neither unbounded nor omega in some node."""
        bounds: dict[int, int] = {}
        for p in range(n_places):
            if p in self.unbounded:
                continue
            vals = [nd[p] for nd in self.nodes]
            if OMEGA not in vals:
                bounds[p] = max(vals)
        return bounds


def coverability(
    net: Net,
    uncapped: Collection[int] = (),
    max_nodes: int = 200_000,
    timeout: float = 10.0,
) -> Coverability:
    """Search for unboundedness proofs (see the module doc).

    The transitions in ``uncapped`` ignore the capacities of their output places.  The
    search stops after ``max_nodes`` nodes or ``timeout`` seconds (``complete`` False and
    the ``reason``), and, when the net allows no acceleration, at the first pump.
    """
    t0 = time.monotonic()
    search = _Search(net, uncapped)
    complete = True
    reason = None
    head = 0
    while head < len(search.nodes):
        if len(search.nodes) > max_nodes or time.monotonic() - t0 > timeout:
            complete = False
            reason = (
                f"coverability budget of {max_nodes} nodes reached"
                if len(search.nodes) > max_nodes
                else f"coverability timeout after {timeout:g} s"
            )
            break
        search.expand(head)
        head += 1
        if not search.accelerate and search.unbounded:
            # one proof is enough when no acceleration is possible
            complete = False
            reason = "inhibitor arcs or capacities: no acceleration, stopped at the first pump"
            break
    if not search.accelerate and complete:
        # the search saturated without a pump: this *is* the full state space, finite
        reason = None
    return Coverability(
        complete=complete,
        unbounded=frozenset(search.unbounded),
        bounds=search.bounds(len(net.places)),
        pump=search.pump,
        nodes=len(search.nodes),
        reason=reason,
    )
