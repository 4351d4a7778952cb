"""A pnl net as a plain P/T net with inhibitor arcs: what ``pnlc export`` writes.

A reader that knows only ordinary arcs and ``type="inhibitor"`` arcs (and ignores every
``<toolspecific>`` element) must explore the same markings, edges and deadlocks as pnl does.
:func:`encode` builds that plain net from a :class:`~pnl.ir.Net` (usually the verifier's
abstraction, :func:`pnl.compiler.analysis.abstraction.abstract`):

**Read arcs.**  For a transition with input weight ``c``, read weight ``r`` and output weight
``w`` on a place (each 0 when absent), the pnl rule is: enabled iff ``m >= max(c, r)``, effect
``w - c``.  The plain net has an input arc of weight ``max(c, r)`` and an output arc of weight
``w + max(c, r) - c`` (each left out when 0): the same enabling, the same effect.

**Capacities, complement places.**  A place ``P`` with capacity ``k`` gets a complement place
``P:free`` holding ``k - m0`` tokens.  The pnl rule checks the capacity only for output places:
a transition with ``w > 0`` needs ``m - c + w <= k``.  While ``m <= k`` holds (always, when
``m0 <= k`` and every transition that can raise ``P`` is checked), this is ``k - m >= w - c``,
which only binds when ``w > c``.  So a transition with ``w > c`` takes ``w - c`` tokens from
``P:free``, one with ``c > w`` gives ``c - w`` back, one with ``c == w`` has no arc on it.

**Capacities, inhibitor fallback.**  When ``m <= k`` is not invariant (``m0 > k``, or a
transition in ``uncapped`` (delivered without a check, like a timed transition's finish) can
raise ``P`` past ``k``), ``P`` gets no complement; each checked transition with ``w > 0`` gets
an inhibitor arc of weight ``k + c - w + 1`` (``m < k + c - w + 1`` iff ``m - c + w <= k``),
merged with its own inhibitor arc on ``P`` (the smaller weight; the arc records the net's own).
A transition whose check can never pass (``w - c > k``) takes a token from the empty place
``pnl:never``.

>>> from pnl.build import NetBuilder
>>> b = NetBuilder("n"); _ = b.place("A", 1, capacity=2); _ = b.place("B")
>>> _ = b.transition("T", pre={"B": 1}, post={"A": 2}, read={"B": 3})
>>> e = encode(b.build())
>>> [(p.name, p.initial) for p in e.places]
[('A', 1), ('B', 0), ('A:free', 1)]
>>> sorted((e.places[a.place].name, a.kind, a.weight) for a in e.arcs)
[('A', 'output', 2), ('A:free', 'input', 2), ('B', 'input', 3), ('B', 'output', 2)]
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass

from pnl.ir import Net


@dataclass(frozen=True)
class PlainPlace:
    name: str
    initial: int
    role: str  # "place" (of the net), "complement" (of place `of`), "never"
    of: int | None = None  # the net place a complement stands for


@dataclass(frozen=True)
class PlainArc:
    transition: int
    place: int  # index into PlainNet.places
    kind: str  # "input", "output", "inhibitor"
    weight: int
    # the pnl arcs this arc stands for when they differ from its weight (read arcs):
    pnl: dict[str, int] | None = None
    role: str = "arc"  # "arc", "complement" (capacity bookkeeping), "capacity" (fallback check)


@dataclass(frozen=True)
class PlainNet:
    """The encoded net: its first ``len(net.places)`` places are the net's places, in order;
    transition ``i`` is the net's transition ``i``."""

    net: Net
    places: tuple[PlainPlace, ...]
    arcs: tuple[PlainArc, ...]
    complement: dict[int, int]  # net place -> its complement place
    fallback: frozenset[int]  # capacity places encoded with inhibitor arcs


def _fresh(name: str, used: set[str]) -> str:
    while name in used:
        name += "_"
    used.add(name)
    return name


_Weights = dict[int, int]  # place -> weight, the arcs of one transition


def encode(net: Net, uncapped: Collection[int] = ()) -> PlainNet:
    """The plain P/T net (with inhibitor arcs) that behaves as ``net`` under pnl's rule;
    transitions in ``uncapped`` skip the capacity check (as in the verifier)."""
    pre = [dict(t.pre) for t in net.transitions]
    post = [dict(t.post) for t in net.transitions]
    read = [dict(t.read) for t in net.transitions]
    inhibit = [dict(t.inhibit) for t in net.transitions]
    places = [PlainPlace(p.name, p.initial, "place") for p in net.places]
    used = {p.name for p in net.places} | {t.name for t in net.transitions}
    complement: dict[int, int] = {}
    fallback: set[int] = set()
    for p in net.places:
        if p.capacity is None:
            continue
        if _bounded(net, p.index, p.capacity, pre, post, inhibit, uncapped):
            complement[p.index] = len(places)
            places.append(
                PlainPlace(
                    _fresh(f"{p.name}:free", used), p.capacity - p.initial, "complement", p.index
                )
            )
        else:
            fallback.add(p.index)
    never: int | None = None
    arcs: list[PlainArc] = []
    for t in net.transitions:
        ti = t.index
        arcs += _flow_arcs(ti, pre[ti], read[ti], post[ti])
        checks: _Weights = {}
        dead = False
        if ti not in uncapped:
            checks, dead = _capacity_checks(net, fallback, pre[ti], post[ti], inhibit[ti])
        arcs += _inhibitor_arcs(ti, inhibit[ti], checks)
        arcs += _complement_arcs(ti, complement, pre[ti], post[ti])
        if dead:
            if never is None:
                never = len(places)
                places.append(PlainPlace(_fresh("pnl:never", used), 0, "never"))
            arcs.append(PlainArc(ti, never, "input", 1, None, "capacity"))
    return PlainNet(net, tuple(places), tuple(arcs), complement, frozenset(fallback))


def _bounded(
    net: Net,
    q: int,
    k: int,
    pre: list[_Weights],
    post: list[_Weights],
    inhibit: list[_Weights],
    uncapped: Collection[int],
) -> bool:
    """Whether ``m(q) <= k`` is invariant, so that a complement place can encode the
    capacity ``k`` of place ``q``: it holds initially and every unchecked (``uncapped``)
    transition that raises ``q`` is disabled by an inhibitor arc before it could pass ``k``."""
    if net.places[q].initial > k:
        return False
    for t in net.transitions:
        gain = post[t.index].get(q, 0) - pre[t.index].get(q, 0)
        if t.index in uncapped and gain > 0:
            stop = inhibit[t.index].get(q)  # disabled while m(q) >= stop
            if stop is None or stop > k - gain + 1:
                return False
    return True


def _flow_arcs(ti: int, pre: _Weights, read: _Weights, post: _Weights) -> list[PlainArc]:
    """The input and output arcs of transition ``ti``: per place, input ``max(c, r)`` and
    output ``w + max(c, r) - c`` (each left out when 0), recording the pnl weights when
    there is a read arc."""
    arcs: list[PlainArc] = []
    for q in sorted(set(pre) | set(read) | set(post)):
        c, r, w = pre.get(q, 0), read.get(q, 0), post.get(q, 0)
        i_w, o_w = max(c, r), w + max(c, r) - c
        pnl = {"pre": c, "read": r, "post": w} if r else None
        if i_w:
            arcs.append(PlainArc(ti, q, "input", i_w, pnl))
        if o_w:
            arcs.append(PlainArc(ti, q, "output", o_w, {"post": w} if r else None))
    return arcs


def _capacity_checks(
    net: Net, fallback: Collection[int], pre: _Weights, post: _Weights, inhibit: _Weights
) -> tuple[_Weights, bool]:
    """The capacity-check inhibitor weights (``k + c - w + 1``) a checked transition needs
    on its ``fallback`` output places where they are stronger than its own inhibitor arc,
    and whether some check can never pass (the transition is dead)."""
    checks: _Weights = {}
    dead = False
    for q, w in post.items():
        k = net.places[q].capacity
        if k is None or q not in fallback:
            continue
        lim = k + pre.get(q, 0) - w + 1
        if lim < 1:
            dead = True
        elif q not in inhibit or lim < inhibit[q]:
            checks[q] = lim
    return checks, dead


def _inhibitor_arcs(ti: int, inhibit: _Weights, checks: _Weights) -> list[PlainArc]:
    """The inhibitor arcs of transition ``ti``, its own merged with its capacity checks (a
    check keeps the net's own weaker weight for reading back)."""
    arcs: list[PlainArc] = []
    for q in sorted(set(inhibit) | set(checks)):
        if q in checks:
            own = {"inhibit": inhibit[q]} if q in inhibit else None
            arcs.append(PlainArc(ti, q, "inhibitor", checks[q], own, "capacity"))
        else:
            arcs.append(PlainArc(ti, q, "inhibitor", inhibit[q]))
    return arcs


def _complement_arcs(
    ti: int, complement: dict[int, int], pre: _Weights, post: _Weights
) -> list[PlainArc]:
    """The arcs of transition ``ti`` on the complement places: it takes ``w - c`` tokens
    from ``P:free`` when it raises ``P``, gives ``c - w`` back when it lowers it."""
    arcs: list[PlainArc] = []
    for q, cp in complement.items():
        c, w = pre.get(q, 0), post.get(q, 0)
        if w > c:
            arcs.append(PlainArc(ti, cp, "input", w - c, None, "complement"))
        elif c > w:
            arcs.append(PlainArc(ti, cp, "output", c - w, None, "complement"))
    return arcs
