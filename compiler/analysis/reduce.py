"""Structural reductions: a smaller net that answers the same query, with a way back.

:func:`reduce` applies the classical rules (Berthelot's agglomerations, as verifypn
implements them, plus removals of dead transitions and of places and transitions that
change nothing; :mod:`pnl.compiler.analysis.reduce_rules`) to an untimed P/T net (the firing rule of
:mod:`pnl.firing`; timing, priorities and guards are not read), keeping what the query
reads.  What survives keeps its name; a transition that absorbed others keeps the name of
the one that fired first.  ``preserve`` says what the reduced net must answer like the
original (``docs/verify.md``, "Structural reductions", gives every rule's side conditions
and why they suffice):

* ``"reachability"``: the projections onto the kept places of the reachable markings are
  the same sets (so ``E F p`` / ``A G p`` over them, and upper bounds of their sums, are
  the same), and each kept transition is enabled exactly when it is in the original;
* ``"deadlock"``: that, and deadlocks: every reduced marking's lifted witness ends in a
  marking with the same projection that is dead iff the reduced one is, and every dead
  original marking has a dead reduced one with its projection (so ``E F (deadlock and p)``
  is the same; ``deadlock`` may occur only positively under ``E F``);
* ``"bisimulation"``: only rules after which the reduced reachability graph is a
  bisimilar quotient respecting the kept places, kept transitions and deadlocks, so every
  CTL and LTL formula over them keeps its value (and lifted witnesses keep their loops).

:meth:`Reduction.lift` turns a firing sequence of the reduced net into one of the original:
the rules' initial firings first, then each step expanded into the original transitions it
stands for.

>>> from pnl.build import NetBuilder
>>> b = NetBuilder("n"); _ = b.place("A", 1); _ = b.place("B"); _ = b.place("C")
>>> _ = b.transition("T", pre={"A": 1}, post={"B": 1})
>>> _ = b.transition("U", pre={"B": 1}, post={"C": 1})
>>> _ = b.transition("V", pre={"C": 1}, post={"A": 1})
>>> r = reduce(b.build(), keep=frozenset({"A"}), preserve="reachability")
>>> [p.name for p in r.net.places], [t.name for t in r.net.transitions], r.rules
(['A', 'C'], ['T', 'V'], (('post-agglomeration', 1),))
>>> r.expansion["T"], r.lift(["T", "V"])
(('T', 'U'), ['T', 'U', 'V'])
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Literal

from pnl.build import NetBuilder
from pnl.compiler.analysis.predicates import places_of
from pnl.compiler.analysis.reduce_rules import RULES, Work
from pnl.ir import And as PAnd
from pnl.ir import BoolConst, Compare, Net, Predicate
from pnl.ir import Not as PNot
from pnl.ir import Or as POr
from pnl.temporal import (
    All,
    And,
    Atom,
    Const,
    Deadlock,
    Exists,
    Finally,
    Fireable,
    Formula,
    Globally,
    Next,
    Not,
    Or,
    Query,
    Release,
    Until,
    WeakUntil,
    reachability,
    walk,
)

Preserve = Literal["deadlock", "reachability", "bisimulation"]


@dataclass(frozen=True)
class Reduction:
    """The reduced net and the way back to the original."""

    original: Net
    net: Net
    preserve: Preserve
    rules: tuple[tuple[str, int], ...]  # (rule name, times applied), rules that applied
    prefix: tuple[str, ...]  # original firings the reductions moved into m0
    expansion: dict[str, tuple[str, ...]]  # reduced transition -> original firing sequence

    def lift(self, steps: Sequence[str]) -> list[str]:
        """The original firing sequence a firing sequence of the reduced net stands for."""
        out = list(self.prefix)
        for s in steps:
            out.extend(self.expansion[s])
        return out

    def place_index(self, p: int) -> int | None:
        """The reduced index of original place ``p`` (``None``: reduced away)."""
        try:
            return self.net.place_index(self.original.places[p].name)
        except KeyError:
            return None

    def translate(self, f: Formula) -> Formula:
        """``f`` (over the original net's indices) over the reduced net's indices.  Every
        place and transition it reads must have been kept (``KeyError`` otherwise)."""
        return _translate(self, f)

    def translate_query(self, q: Query) -> Query:
        """``q`` asked of the reduced net (formula or bounded places translated)."""
        if q.formula is not None:
            return replace(q, formula=self.translate(q.formula))
        bound = tuple(_kept_place(self, p) for p in q.bound or ())
        return replace(q, bound=bound)

    def summary(self) -> str:
        """``places 25 -> 10, transitions 25 -> 12 (post-agglomeration 8, ...)``."""
        o, n = self.original, self.net
        rules = ", ".join(f"{name} {k}" for name, k in self.rules) or "no rule applied"
        return (
            f"places {len(o.places)} -> {len(n.places)}, "
            f"transitions {len(o.transitions)} -> {len(n.transitions)} ({rules})"
        )


def reduce(
    net: Net,
    keep: frozenset[str] = frozenset(),
    transitions_kept: frozenset[str] = frozenset(),
    preserve: Preserve = "deadlock",
    max_rounds: int = 100,
) -> Reduction:
    """Reduce ``net`` keeping the places ``keep`` and the transitions ``transitions_kept``
    (names; ``KeyError`` for an unknown one) as the preserved class ``preserve`` needs.

    The rules run in the order of :data:`pnl.compiler.analysis.reduce_rules.RULES` until none
    applies
    (at most ``max_rounds`` rounds).  The reduced net has no properties or finals: their
    indices refer to the original (:meth:`Reduction.translate` maps formulas).
    """
    if preserve not in ("deadlock", "reachability", "bisimulation"):
        raise ValueError(f"unknown preserved class {preserve!r}")
    w = Work.of(
        net,
        frozenset(net.place_index(p) for p in keep),
        frozenset(net.transition_index(t) for t in transitions_kept),
    )
    rules = [r for r in RULES if preserve in r.preserves]
    counts = dict.fromkeys((r.name for r in rules), 0)
    for _ in range(max_rounds):
        changed = False
        for rule in rules:
            k = rule.apply(w)
            counts[rule.name] += k
            changed |= k > 0
        if not changed:
            break
    reduced = _build(w)
    return Reduction(
        original=net,
        net=reduced,
        preserve=preserve,
        rules=tuple((n, k) for n, k in counts.items() if k),
        prefix=tuple(w.prefix),
        expansion={w.names[t]: tuple(w.expansion[t]) for t in w.alive_transitions()},
    )


def _build(w: Work) -> Net:
    net = w.net
    b = NetBuilder(net.name, net.origin)
    names = net.place_names
    for p in w.alive_places():
        pl = net.places[p]
        b.place(pl.name, w.initial[p], pl.capacity, pl.host, pl.origin)
    for t in w.alive_transitions():
        tr = net.transitions[t]

        def arcs(a: dict[int, int]) -> dict[str, int]:
            return {names[p]: v for p, v in a.items()}

        b.transition(
            tr.name,
            arcs(w.pre[t]),
            arcs(w.post[t]),
            arcs(w.inhibit[t]),
            arcs(w.read[t]),
            tr.timing,
            tr.priority,
            tr.guard,
            tr.action,
            tr.origin,
        )
    return b.build()


# ---------------------------------------------------------------- queries


def reduce_for_query(net: Net, query: Query) -> Reduction:
    """The reduction that preserves the answer of ``query``.

    An upper bound keeps its places (``"reachability"``); ``E F p`` / ``A G p`` keep the
    places and transitions the atoms of ``p`` read, ``"deadlock"`` when ``p`` reads
    ``deadlock`` (only positively under ``E F``, only negatively under ``A G``), else
    ``"reachability"``; any other formula (and a ``deadlock`` of the other polarity) gets
    ``"bisimulation"``.
    """
    if query.formula is None:
        keep = frozenset(net.places[p].name for p in query.bound or ())
        return reduce(net, keep, preserve="reachability")
    places: set[int] = set()
    transitions: set[int] = set()
    for g in walk(query.formula):
        if isinstance(g, Atom):
            places |= places_of(g.pred)
        elif isinstance(g, Fireable):
            transitions.update(g.transitions)
    keep = frozenset(net.places[p].name for p in places)
    kept = frozenset(net.transitions[t].name for t in transitions)
    preserve: Preserve = "bisimulation"
    reach = reachability(query.formula)
    if reach is not None:
        kind, p = reach
        polarities = _deadlock_polarities(p, True)
        if not polarities:
            preserve = "reachability"
        elif polarities == {kind == "EF"}:
            preserve = "deadlock"
    return reduce(net, keep, kept, preserve)


def _deadlock_polarities(f: Formula, positive: bool) -> set[bool]:
    """The polarities (True: under an even number of negations) of ``deadlock`` in the
    state formula ``f``."""
    if isinstance(f, Deadlock):
        return {positive}
    if isinstance(f, Not):
        return _deadlock_polarities(f.item, not positive)
    if isinstance(f, (And, Or)):
        out: set[bool] = set()
        for g in f.items:
            out |= _deadlock_polarities(g, positive)
        return out
    return set()


def _kept_place(r: Reduction, p: int) -> int:
    q = r.place_index(p)
    if q is None:
        raise KeyError(f"place {r.original.places[p].name} was reduced away")
    return q


def _translate(r: Reduction, f: Formula) -> Formula:
    def place(p: int) -> int:
        return _kept_place(r, p)

    def pred(x: Predicate) -> Predicate:
        if isinstance(x, Compare):
            return Compare(tuple(sorted((place(p), c) for p, c in x.terms)), x.op, x.const)
        if isinstance(x, BoolConst):
            return x
        if isinstance(x, PNot):
            return PNot(pred(x.item))
        if isinstance(x, PAnd):
            return PAnd(tuple(pred(i) for i in x.items))
        return POr(tuple(pred(i) for i in x.items))

    def go(g: Formula) -> Formula:
        if isinstance(g, Atom):
            return Atom(pred(g.pred))
        if isinstance(g, Fireable):
            names = [r.original.transitions[t].name for t in g.transitions]
            return Fireable(tuple(r.net.transition_index(n) for n in names))
        if isinstance(g, (Deadlock, Const)):
            return g
        if isinstance(g, (And, Or)):
            return replace(g, items=tuple(go(i) for i in g.items))
        if isinstance(g, (Until, Release, WeakUntil)):
            return replace(g, left=go(g.left), right=go(g.right))
        if isinstance(g, (Not, Next, Finally, Globally)):
            return replace(g, item=go(g.item))
        assert isinstance(g, (All, Exists))
        return replace(g, path=go(g.path))

    return go(f)
