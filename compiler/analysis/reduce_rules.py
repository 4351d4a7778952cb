"""The structural reduction rules of :mod:`pnl.compiler.analysis.reduce`, on a mutable working net.

:class:`Work` holds the net being reduced (arcs as dicts, places and transitions that are
still alive), the places and transitions the query reads (``keep``, ``kept``) and the witness
map: ``expansion[t]``, the firing sequence of the *original* net that one firing of working
transition ``t`` stands for, and ``prefix``, the original firings that the reductions moved
into the initial marking.  Each rule is a function ``rule(work) -> int`` (how many times it
applied); :data:`RULES` lists them with the preserved classes they are sound for.  The side
conditions and why they suffice are in ``docs/verify.md`` ("Structural reductions").

Words used below: a place is *plain* when no inhibitor or read arc touches it and it has no
capacity; a transition is *plain* when it has no inhibitor or read arc and outputs to no place
with a capacity (so enabling it is only ``m >= pre``).

>>> from pnl.build import NetBuilder
>>> b = NetBuilder("n"); _ = b.place("A", 1); _ = b.place("B"); _ = b.place("C")
>>> _ = b.transition("T", pre={"A": 1}, post={"B": 1})
>>> _ = b.transition("U", pre={"B": 1}, post={"C": 1})
>>> w = Work.of(b.build(), frozenset({2}), frozenset())
>>> post_agglomeration(w), [w.names[t] for t in w.alive_transitions()], w.prefix
(1, ['U'], ['T'])
>>> w.initial
[0, 1, 0]
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from fractions import Fraction
from math import gcd

from pnl.ir import Net

Arcs = dict[int, int]


@dataclass
class Work:
    """The net being reduced (see the module docstring)."""

    net: Net
    keep: set[int]  # places the query reads (with the places the kept transitions test)
    kept: set[int]  # transitions the query reads: never removed, never changed
    initial: list[int]
    capacity: list[int | None]
    names: list[str]  # transition names
    pre: list[Arcs]
    post: list[Arcs]
    read: list[Arcs]
    inhibit: list[Arcs]
    place_alive: list[bool]
    trans_alive: list[bool]
    expansion: list[list[str]]
    prefix: list[str] = field(default_factory=list)

    @classmethod
    def of(cls, net: Net, keep: frozenset[int], kept: frozenset[int]) -> Work:
        k = set(keep)
        for t in kept:  # a kept transition's enabling reads these places
            tr = net.transitions[t]
            k.update(p for p, _ in (*tr.pre, *tr.read, *tr.inhibit))
            k.update(p for p, _ in tr.post if net.places[p].capacity is not None)
        return cls(
            net=net,
            keep=k,
            kept=set(kept),
            initial=[p.initial for p in net.places],
            capacity=[p.capacity for p in net.places],
            names=[t.name for t in net.transitions],
            pre=[dict(t.pre) for t in net.transitions],
            post=[dict(t.post) for t in net.transitions],
            read=[dict(t.read) for t in net.transitions],
            inhibit=[dict(t.inhibit) for t in net.transitions],
            place_alive=[True] * len(net.places),
            trans_alive=[True] * len(net.transitions),
            expansion=[[t.name] for t in net.transitions],
        )

    # ------------------------------------------------------------ queries on the net

    def alive_places(self) -> list[int]:
        return [p for p, a in enumerate(self.place_alive) if a]

    def alive_transitions(self) -> list[int]:
        return [t for t, a in enumerate(self.trans_alive) if a]

    def consumers(self) -> dict[int, list[int]]:
        out: dict[int, list[int]] = {p: [] for p in self.alive_places()}
        for t in self.alive_transitions():
            for p in self.pre[t]:
                out[p].append(t)
        return out

    def producers(self) -> dict[int, list[int]]:
        out: dict[int, list[int]] = {p: [] for p in self.alive_places()}
        for t in self.alive_transitions():
            for p in self.post[t]:
                out[p].append(t)
        return out

    def guarded(self) -> set[int]:
        """Places that are not plain: tested by an inhibitor or read arc, or capacitated."""
        out = {p for p in self.alive_places() if self.capacity[p] is not None}
        for t in self.alive_transitions():
            out.update(self.read[t])
            out.update(self.inhibit[t])
        return out

    def plain_transition(self, t: int) -> bool:
        return (
            not self.read[t]
            and not self.inhibit[t]
            and all(self.capacity[p] is None for p in self.post[t])
        )

    # ------------------------------------------------------------ edits

    def remove_transition(self, t: int) -> None:
        assert t not in self.kept
        self.trans_alive[t] = False

    def remove_place(self, p: int) -> None:
        """Drop ``p`` and every arc on it (the caller has shown that no arc on it matters)."""
        self.place_alive[p] = False
        for t in self.alive_transitions():
            for arcs in (self.pre[t], self.post[t], self.read[t], self.inhibit[t]):
                arcs.pop(p, None)


# ---------------------------------------------------------------- rules


def dead_transitions(w: Work) -> int:
    """Remove transitions that can never fire.  A place no transition increases
    (``post(p) <= pre(p)`` for all) never has more than ``m0[p]`` tokens, so an input or read
    arc asking for more is never satisfied; a place no transition decreases never has fewer,
    so an inhibitor arc of weight ``<= m0[p]`` always blocks.  Repeated to a fixpoint."""
    count = 0
    while True:
        up: set[int] = set()
        down: set[int] = set()
        for t in w.alive_transitions():
            for p in set(w.pre[t]) | set(w.post[t]):
                d = w.post[t].get(p, 0) - w.pre[t].get(p, 0)
                if d > 0:
                    up.add(p)
                elif d < 0:
                    down.add(p)
        dead = [
            t
            for t in w.alive_transitions()
            if t not in w.kept
            and (
                any(
                    v > w.initial[p] and p not in up
                    for arcs in (w.pre[t], w.read[t])
                    for p, v in arcs.items()
                )
                or any(v <= w.initial[p] and p not in down for p, v in w.inhibit[t].items())
            )
        ]
        if not dead:
            return count
        for t in dead:
            w.remove_transition(t)
        count += len(dead)


def irrelevant_places(w: Work) -> int:
    """Remove places the query does not read whose marking no transition tests: in no input,
    read or inhibitor arc and without a capacity (only their producers' output arcs go)."""
    tested: set[int] = set()
    for t in w.alive_transitions():
        tested.update(w.pre[t], w.read[t], w.inhibit[t])
    gone = [
        p for p in w.alive_places() if p not in w.keep and p not in tested and w.capacity[p] is None
    ]
    for p in gone:
        w.remove_place(p)
    return len(gone)


def constant_places(w: Work) -> int:
    """Remove places the query does not read that keep their initial marking (every arc
    pair on them is balanced, ``pre(p) == post(p)``) and whose every test passes at it."""
    balanced = {p: True for p in w.alive_places()}
    for t in w.alive_transitions():
        for p in set(w.pre[t]) | set(w.post[t]):
            if w.pre[t].get(p, 0) != w.post[t].get(p, 0):
                balanced[p] = False
    gone: list[int] = []
    for p, ok in balanced.items():
        if not ok or p in w.keep:
            continue
        m, cap = w.initial[p], w.capacity[p]
        if all(_passes(w, t, p, m, cap) for t in w.alive_transitions()):
            gone.append(p)
    for p in gone:
        w.remove_place(p)
    return len(gone)


def _passes(w: Work, t: int, p: int, m: int, cap: int | None) -> bool:
    """Does every arc of ``t`` on ``p`` let ``t`` fire when ``p`` holds ``m`` tokens?"""
    if w.pre[t].get(p, 0) > m or w.read[t].get(p, 0) > m:
        return False
    if p in w.inhibit[t] and w.inhibit[t][p] <= m:
        return False
    # balanced: m - pre + post == m
    return not (cap is not None and p in w.post[t] and m > cap)


def parallel_transitions(w: Work, multiples: bool) -> int:
    """Remove a transition that duplicates another (the same arcs of every kind).  With
    ``multiples``, also a plain transition whose arcs are ``k >= 2`` times those of another
    plain one: its firing is ``k`` firings of the other, and it is enabled only when the
    other is."""
    seen: dict[tuple[object, ...], int] = {}
    count = 0
    order = sorted(w.alive_transitions(), key=lambda t: t not in w.kept)
    for t in order:
        key = tuple(
            tuple(sorted(a.items())) for a in (w.pre[t], w.post[t], w.read[t], w.inhibit[t])
        )
        if key in seen and t not in w.kept:
            w.remove_transition(t)
            count += 1
        else:
            seen.setdefault(key, t)
    if not multiples:
        return count
    groups: dict[tuple[object, ...], list[tuple[int, int]]] = {}
    for t in w.alive_transitions():
        if not w.plain_transition(t) or not (w.pre[t] or w.post[t]):
            continue
        g = 0
        for v in (*w.pre[t].values(), *w.post[t].values()):
            g = gcd(g, v)
        key = (
            tuple(sorted((p, v // g) for p, v in w.pre[t].items())),
            tuple(sorted((p, v // g) for p, v in w.post[t].items())),
        )
        groups.setdefault(key, []).append((g, t))
    for members in groups.values():
        members.sort()
        for i, (g2, t2) in enumerate(members):
            if t2 in w.kept:
                continue
            if any(g2 % g1 == 0 and g1 < g2 for g1, _ in members[:i]):
                w.remove_transition(t2)
                count += 1
    return count


def parallel_places(w: Work) -> int:
    """Remove a place ``p2`` whose input arcs never disable anything because another place
    ``p1`` always holds enough: with ``r`` the largest ``pre(p2) / pre(p1)`` over the
    consumers of ``p2``, ``m[p2] >= r * m[p1]`` is an invariant (initially, and every
    transition changes ``p2`` by at least ``r`` times its change of ``p1``) and every consumer
    of ``p2`` consumes from ``p1`` (so it is enabled only with ``m[p1] >= pre(p1)``, when
    ``m[p2] >= r * pre(p1) >= pre(p2)``).  ``p2`` is plain and not read by the query."""
    guarded = w.guarded()
    cons = w.consumers()
    prods = w.producers()
    count = 0
    for p2 in w.alive_places():
        if p2 in w.keep or p2 in guarded or not cons[p2]:
            continue
        common = set.intersection(*(set(w.pre[t]) for t in cons[p2])) - {p2}
        for p1 in sorted(common):
            if not w.place_alive[p1]:
                continue
            r = max(Fraction(w.pre[t][p2], w.pre[t][p1]) for t in cons[p2])
            if w.initial[p2] < r * w.initial[p1]:
                continue
            touching = {*cons[p1], *cons[p2], *prods[p1], *prods[p2]}
            if all(
                w.post[t].get(p2, 0) - w.pre[t].get(p2, 0)
                >= r * (w.post[t].get(p1, 0) - w.pre[t].get(p1, 0))
                for t in touching
            ):
                w.remove_place(p2)
                count += 1
                cons, prods = w.consumers(), w.producers()
                break
    return count


def identity_transitions(w: Work) -> int:
    """Remove transitions whose firing changes nothing (``pre == post``): they add no
    marking.  Not for deadlocks (an enabled one keeps a marking from being dead)."""
    gone = [t for t in w.alive_transitions() if t not in w.kept and w.pre[t] == w.post[t]]
    for t in gone:
        w.remove_transition(t)
    return len(gone)


def post_agglomeration(w: Work) -> int:
    """verifypn's Rule A.  A plain transition ``t`` whose only input is a plain place ``p``
    (``pre = {p: v}``), ``t`` the only consumer of ``p``, every producer of ``p`` putting a
    multiple ``k * v`` there, no place of ``t``'s output tested by an inhibitor arc or a
    capacity, none of ``p`` and ``t``'s outputs read by the query: ``t`` can fire as soon as
    ``p`` gets the tokens, so each producer fires ``t`` ``k`` times at once, ``p`` and ``t``
    go, and the ``m0[p] // v`` firings the initial marking allows go into the prefix."""
    guarded = w.guarded()  # the rule changes output arcs only: this stays right
    cons = {p: set(ts) for p, ts in w.consumers().items()}
    prods = {p: set(ts) for p, ts in w.producers().items()}
    count = 0
    for t in w.alive_transitions():
        if w.trans_alive[t] and _post_agglomerate(w, t, guarded, cons, prods):
            count += 1
    return count


def _post_agglomerate(
    w: Work, t: int, guarded: set[int], cons: dict[int, set[int]], prods: dict[int, set[int]]
) -> bool:
    if t in w.kept or len(w.pre[t]) != 1 or not w.plain_transition(t):
        return False
    ((p, v),) = w.pre[t].items()
    if p in w.keep or p in w.post[t] or p in guarded or cons[p] != {t}:
        return False
    if any(q in guarded or q in w.keep for q in w.post[t]):
        return False
    producers = sorted(prods[p])
    if any(u in w.kept or w.post[u][p] % v for u in producers):
        return False
    fires = w.initial[p] // v
    for _ in range(fires):
        w.prefix.extend(w.expansion[t])
    for q, x in w.post[t].items():
        w.initial[q] += fires * x
    for u in producers:
        k = w.post[u].pop(p) // v
        for q, x in w.post[t].items():
            w.post[u][q] = w.post[u].get(q, 0) + k * x
            prods[q].add(u)
        w.expansion[u] = w.expansion[u] + w.expansion[t] * k
    for q in w.post[t]:
        prods[q].discard(t)
    w.initial[p] = 0
    w.remove_transition(t)
    w.remove_place(p)
    del cons[p], prods[p]
    return True


def pre_agglomeration(w: Work) -> int:
    """A restricted form of verifypn's Rule B.  A plain transition ``u`` whose only output is
    one token into a plain, initially empty place ``p`` that only the plain transition ``t``
    consumes (one token), ``u``'s inputs plain and not read by the query: ``u`` can wait
    until ``t`` fires, so ``u`` becomes ``u`` followed by ``t`` (``pre = pre(u) + pre(t) - p``,
    ``post = post(t)``).  Not for deadlocks: in the net ``u`` may fire and then ``t`` wait
    forever for its other inputs."""
    count = 0
    guarded = w.guarded()
    for p in w.alive_places():
        if p in w.keep or p in guarded or w.initial[p] != 0:
            continue
        cons = [t for t in w.alive_transitions() if p in w.pre[t]]
        if len(cons) != 1:
            continue
        (t,) = cons
        if t in w.kept or w.pre[t][p] != 1 or not w.plain_transition(t):
            continue
        for u in w.alive_transitions():
            if u == t or u in w.kept or w.post[u] != {p: 1} or not w.plain_transition(u):
                continue
            if any(q in guarded or q in w.keep for q in w.pre[u]):
                continue
            for q, x in w.pre[t].items():
                if q != p:
                    w.pre[u][q] = w.pre[u].get(q, 0) + x
            w.post[u] = dict(w.post[t])
            w.expansion[u] = w.expansion[u] + w.expansion[t]
            count += 1
    return count


@dataclass(frozen=True)
class Rule:
    name: str
    apply: Callable[[Work], int]
    preserves: frozenset[str]  # the classes it is sound for


ALL = frozenset({"bisimulation", "deadlock", "reachability"})
RULES: tuple[Rule, ...] = (
    Rule("dead-transition", dead_transitions, ALL),
    Rule("irrelevant-place", irrelevant_places, ALL),
    Rule("constant-place", constant_places, ALL),
    Rule("duplicate-transition", lambda w: parallel_transitions(w, False), ALL),
    Rule(
        "multiple-transition",
        lambda w: parallel_transitions(w, True),
        frozenset({"deadlock", "reachability"}),
    ),
    Rule("parallel-place", parallel_places, ALL),
    Rule("identity-transition", identity_transitions, frozenset({"reachability"})),
    Rule("post-agglomeration", post_agglomeration, frozenset({"deadlock", "reachability"})),
    Rule("pre-agglomeration", pre_agglomeration, frozenset({"reachability"})),
)
