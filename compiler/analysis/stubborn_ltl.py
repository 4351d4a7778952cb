"""Stubborn sets that preserve LTL without next (LTL-X): a reduced reachability graph on which
every stutter-invariant LTL formula has the truth value it has on the full graph.

In each marking :func:`explore_ltl_reduced` fires the enabled transitions of a stubborn set
(:class:`~pnl.compiler.analysis.stubborn.Stubborn`: closed under conflicts of its enabled
members and the fixers of the scapegoat of its disabled ones, so every enabled member is a
key transition) that passes two provisos, the one with the fewest enabled transitions, or
every enabled transition when none does (Peled's ample-set conditions, Valmari's stubborn
sets):

* **visibility**: the set holds no enabled *visible* transition (one that can change the
  truth of a proposition of the formula);
* **cycles**: none of the set's successors is stored already (nor the marking itself).  A
  marking where every candidate fails is fully expanded.  Every cycle of the reduced
  graph then holds a fully expanded marking: on a cycle whose every edge led to a new
  marking, each marking would be stored after its
  predecessor on the cycle, all around, which is impossible.  So no enabled transition is
  ignored forever along a cycle.

With the conflict closure (no transition outside the set can disable, or be disabled by, an
enabled member before a member fires), these are the conditions under which the reduced
graph is stutter-equivalent to the full one for the propositions (Peled 1993; Valmari
1990; for inhibitor and read arcs and capacities the conflict and fixer relations of
:mod:`pnl.compiler.analysis.stubborn` carry over, ``docs/verify.md``).  Dead markings are
kept (a marking with an enabled transition has a non-empty stubborn set), so the contest's
deadlock semantics (a dead marking repeats forever) carries over too.

A transition is visible when it changes a place that a proposition reads: a comparison's
places; for ``fireable(T)`` the places of ``T``'s conditions; for ``deadlock`` the places
of every transition's conditions (little reduction remains then, but it stays sound).

The search is a breadth-first search in Python (a marking at a time: the provisos depend on
what is stored), so it pays where the reduction is large.

>>> from pnl.build import NetBuilder
>>> from pnl.compiler.analysis.statespace import compile_net
>>> b = NetBuilder("n")
>>> for i in range(4): _ = b.place(f"a{i}", 1); _ = b.place(f"b{i}")
>>> for i in range(4): _ = b.transition(f"t{i}", pre={f"a{i}": 1}, post={f"b{i}": 1})
>>> cn = compile_net(b.build())
>>> g, rows = explore_ltl_reduced(cn, np.zeros(4, dtype=bool))
>>> g.n, rows.shape[0]   # one interleaving of 16 markings' worth
(5, 5)
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence

import numpy as np
import numpy.typing as npt

from pnl.compiler.analysis.buchi import propositions
from pnl.compiler.analysis.ltl import Graph, Limits, LTLResult, check_graph
from pnl.compiler.analysis.predicates import places_of
from pnl.compiler.analysis.statespace import CompiledNet, IntArray
from pnl.compiler.analysis.stubborn import Stubborn, _bits
from pnl.temporal import (
    All,
    And,
    Atom,
    Const,
    Deadlock,
    Exists,
    Fireable,
    Formula,
    Next,
    Not,
    Or,
    walk,
)

BoolArray = npt.NDArray[np.bool_]


def _read_places(net: CompiledNet, t: int) -> set[int]:
    """The places whose marking decides whether ``t`` is enabled."""
    out: set[int] = set()
    for idx in (net.need_idx[t], net.inh_idx[t], net.cap_idx[t]):
        out.update(int(p) for p in idx)
    return out


def _places(net: CompiledNet, f: Formula) -> set[int]:
    if isinstance(f, Atom):
        return set(places_of(f.pred))
    if isinstance(f, Const):
        return set()
    if isinstance(f, Fireable | Deadlock):
        ts = f.transitions if isinstance(f, Fireable) else range(net.n_transitions)
        out: set[int] = set()
        for t in ts:
            out |= _read_places(net, t)
        return out
    if isinstance(f, Not):
        return _places(net, f.item)
    if isinstance(f, And | Or):
        acc: set[int] = set()
        for g in f.items:
            acc |= _places(net, g)
        return acc
    raise ValueError(f"not a state formula: {f!r}")


def visible_transitions(net: CompiledNet, props: Sequence[Formula]) -> BoolArray:
    """Per transition: can it change the truth of one of the state formulas ``props``
    (it changes the marking of a place one of them reads)?"""
    read: set[int] = set()
    for f in props:
        read |= _places(net, f)
    out = np.zeros(net.n_transitions, dtype=bool)
    if read:
        cols = np.array(sorted(read), dtype=np.int64)
        out = np.any(np.asarray(net.delta)[:, cols] != 0, axis=1)
    return out


class _Chooser(Stubborn):
    """The stubborn sets of :class:`Stubborn` with the visibility proviso: the smallest set
    without an enabled visible transition, seeded by an invisible one; every enabled
    transition when there is none."""

    def __init__(self, net: CompiledNet, visible: BoolArray) -> None:
        super().__init__(net, "any")
        self.visible_bits = _bits(np.asarray(visible, dtype=bool))

    def candidates(self, status: npt.NDArray[np.unsignedinteger]) -> list[IntArray]:
        """The distinct stubborn sets without an enabled visible transition, seeded by
        each enabled invisible transition, as arrays of their enabled transitions, fewest
        first (each closure after the first within ``work`` visits, as in
        :meth:`Stubborn.fired`)."""
        st = status.tolist()
        en = _bits(status == 0)
        vis = self.visible_bits
        order = self.seed_order(en & ~vis)
        found: dict[int, int] = {}
        work = -1
        for seed in order:
            if any(b >> seed & 1 for b in found):
                continue  # inside a set found already: its closure is no smaller
            s, n_en, done, work = self.closure(st, 1 << seed, en, en.bit_count(), work)
            if done and not (s & en & vis):
                found[s & en] = n_en
            if work < 0:
                work = self.work
            elif work == 0:
                break
        return [np.flatnonzero(self.mask(b)) for b in sorted(found, key=found.__getitem__)]


def explore_ltl_reduced(
    net: CompiledNet,
    visible: BoolArray,
    max_states: int = 1_000_000,
    timeout: float | None = None,
) -> tuple[Graph, IntArray] | None:
    """The reduced graph (see the module's docstring) and its markings (one row per
    state, state 0 initial), or ``None`` when it passes ``max_states`` markings or
    ``timeout`` seconds."""
    sb = _Chooser(net, visible)
    delta = np.asarray(net.delta, dtype=np.int64)
    end = None if timeout is None else time.monotonic() + timeout
    rows: list[IntArray] = [np.asarray(net.initial, dtype=np.int64)]
    index: dict[bytes, int] = {rows[0].tobytes(): 0}
    src: list[int] = []
    dst: list[int] = []
    tr: list[int] = []
    dead: list[int] = []
    cache: dict[bytes, list[IntArray]] = {}
    i = 0
    while i < len(rows):
        if end is not None and (i & 255) == 0 and time.monotonic() > end:
            return None
        m = rows[i]
        st = sb.status(m[None, :])[0]
        en = st == 0
        if not en.any():
            dead.append(i)
            i += 1
            continue
        key = st.tobytes()
        cands = cache.get(key)
        if cands is None:
            cands = sb.candidates(st)
            cache[key] = cands
        ts = np.flatnonzero(en)  # full expansion unless a set passes the cycle proviso
        for c in cands:
            if c.size == ts.size:
                break
            succ = m[None, :] + delta[c]
            if not any(s.tobytes() in index for s in succ):
                ts = c
                break
        succ = m[None, :] + delta[ts]
        for t, s in zip(ts.tolist(), succ, strict=True):
            k = s.tobytes()
            j = index.get(k)
            if j is None:
                j = len(rows)
                if j >= max_states:
                    return None
                index[k] = j
                rows.append(s)
            src.append(i)
            dst.append(j)
            tr.append(t)
        i += 1
    i32 = np.int32
    graph = Graph(
        len(rows),
        np.array(src, dtype=i32),
        np.array(dst, dtype=i32),
        np.array(tr, dtype=i32),
        np.array(dead, dtype=np.int64),
    )
    return graph, np.vstack(rows)


def without_next(formula: Formula) -> bool:
    """Is ``formula`` free of ``X`` (so stutter-invariant, and preserved by the reduction)?"""
    return not any(isinstance(g, Next) for g in walk(formula))


def check_ltl_reduced(
    net: CompiledNet,
    formula: Formula,
    evaluate: Callable[[Formula, IntArray, BoolArray], BoolArray],
    max_states: int = 1_000_000,
    timeout: float | None = None,
) -> tuple[LTLResult, int] | None:
    """Check the LTL-X ``formula`` (``A φ``, ``E φ`` or ``φ``; no ``X``) on the reduced graph:
    the result (its lasso's states index the reduced graph) and the markings stored, or
    ``None`` when the exploration passes its budgets.  ``evaluate(p, rows, dead)``: the
    truth of proposition ``p`` in each marking of ``rows`` (``dead``: which are dead)."""
    path = formula.path if isinstance(formula, All | Exists) else formula
    if not without_next(path):
        raise ValueError("the reduction preserves LTL without X only")
    props = propositions(path)
    t0 = time.monotonic()
    got = explore_ltl_reduced(net, visible_transitions(net, props), max_states, timeout)
    if got is None:
        return None
    graph, rows = got
    dead = np.zeros(graph.n, dtype=bool)
    dead[graph.dead] = True
    truth = {p: evaluate(p, rows, dead) for p in props}
    left = None if timeout is None else max(0.01, timeout - (time.monotonic() - t0))
    return check_graph(graph, formula, truth, Limits(timeout=left)), graph.n


__all__ = ["check_ltl_reduced", "explore_ltl_reduced", "visible_transitions", "without_next"]
