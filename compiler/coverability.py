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
from collections.abc import Collection
from dataclasses import dataclass

from pnl.firing import Arcs, rules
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


def coverability(
    net: Net,
    uncapped: Collection[int] = (),
    max_nodes: int = 200_000,
    timeout: float = 10.0,
) -> Coverability:
    """Search for unboundedness proofs (see the module doc)."""
    t0 = time.monotonic()
    n_p = len(net.places)
    inhibited = {p for t in net.transitions for p, _ in t.inhibit}
    capped = {p.index for p in net.places if p.capacity is not None}
    blocked = inhibited | capped
    accelerate = not blocked
    trans: list[tuple[Arcs, Arcs, Arcs, tuple[int, ...]]] = []
    for r in rules(net, uncapped):
        delta = [0] * n_p
        for p, d in r.change:
            delta[p] = d
        trans.append((r.need, r.inhibit, r.room, tuple(delta)))

    m0 = net.initial_marking()
    nodes: list[tuple[int, ...]] = [m0]
    parent = [-1]
    via = [-1]
    seen = {m0: 0}
    unbounded: set[int] = set()
    pump: Pump | None = None
    head = 0

    def path(i: int) -> list[int]:
        out: list[int] = []
        while parent[i] >= 0:
            out.append(via[i])
            i = parent[i]
        out.reverse()
        return out

    complete = True
    reason = None
    while head < len(nodes):
        if len(nodes) > max_nodes or time.monotonic() - t0 > timeout:
            complete = False
            reason = (
                f"coverability budget of {max_nodes} nodes reached"
                if len(nodes) > max_nodes
                else f"coverability timeout after {timeout:g} s"
            )
            break
        m = nodes[head]
        for ti, (t_need, t_inh, t_caps, t_delta) in enumerate(trans):
            if any(m[p] != OMEGA and m[p] < w for p, w in t_need):
                continue
            if any(m[p] == OMEGA or m[p] >= w for p, w in t_inh):
                continue
            if any(m[p] == OMEGA or m[p] > lim for p, lim in t_caps):
                continue
            new = [v if v == OMEGA else v + d for v, d in zip(m, t_delta, strict=True)]
            # look for a covered ancestor (the parent chain of `head`, head included)
            a = head
            anc_parent = head
            while a >= 0:
                old = nodes[a]
                if all(
                    o == OMEGA and v == OMEGA or o != OMEGA and (v == OMEGA or v >= o)
                    for o, v in zip(old, new, strict=True)
                ) and any(
                    o != OMEGA and (v == OMEGA or v > o) for o, v in zip(old, new, strict=True)
                ):
                    up = [
                        p
                        for p in range(n_p)
                        if old[p] != OMEGA and (new[p] == OMEGA or new[p] > old[p])
                    ]
                    if not any(p in blocked for p in up):
                        if pump is None and OMEGA not in m:
                            prefix = path(a)
                            cycle = path(anc_parent)[len(prefix) :] + [ti]
                            pump = Pump(prefix, cycle, frozenset(up))
                        unbounded.update(up)
                        if accelerate:
                            for p in up:
                                new[p] = OMEGA
                a = parent[a]
            key = tuple(new)
            if key in seen:
                continue
            seen[key] = len(nodes)
            nodes.append(key)
            parent.append(head)
            via.append(ti)
        head += 1
        if not accelerate and unbounded:
            # one proof is enough when no acceleration is possible
            complete = False
            reason = "inhibitor arcs or capacities: no acceleration, stopped at the first pump"
            break
    bounds: dict[int, int] = {}
    for p in range(n_p):
        if p in unbounded:
            continue
        vals = [nd[p] for nd in nodes]
        if OMEGA not in vals:
            bounds[p] = max(vals)
    if not accelerate and complete:
        # the search saturated without a pump: this *is* the full state space, finite
        reason = None
    return Coverability(
        complete=complete,
        unbounded=frozenset(unbounded),
        bounds=bounds,
        pump=pump,
        nodes=len(nodes),
        reason=reason,
    )
