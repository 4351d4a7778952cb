"""CTL by fixpoints over an explicit reachability graph.

:class:`Graph` holds the edges of a state space as index arrays (successor and predecessor
lists in CSR form).  :class:`CTLChecker` computes, for a CTL formula of :mod:`pnl.temporal`,
the set of states where it holds (a boolean mask), bottom-up with memoisation: state atoms
come from a labelling function, ``E X`` is a scatter over predecessors, ``E [p U q]`` a
backward breadth-first search from ``q`` through ``p``, ``E G p`` a greatest fixpoint by
counting, for each state, its successors still in the set (a state is removed when the count
drops to zero).  Every other operator is reduced to these three:

* ``A X p = not E X not p``, ``A F p = not E G not p``, ``A G p = not E F not p``;
* ``A [p U q] = not (E [not q U (not p and not q)] or E G not q)``;
* ``E [p R q] = not A [not p U not q]``, ``A [p R q] = not E [not p U not q]``;
* ``E [p W q] = E [p U q] or E G p``, ``A [p W q] = not E [not q U (not p and not q)]``.

Paths are *maximal*: a path ends in a deadlock (a state without successor) or is infinite.
So in a deadlock ``E X p`` is false, ``A X p`` is true, ``E G p`` and ``A G p`` are ``p``.
This is the Model Checking Contest's semantics (its CTL answers agree with it and not with
the alternative, see ``docs/verify.md``).  ``Graph.with_deadlock_loops()`` adds a self-loop
to every deadlock instead (then ``E X p`` and ``A X p`` are ``p`` in a deadlock).

>>> g = Graph(3, np.array([0, 1]), np.array([1, 2]), np.array([0, 1]))
>>> from pnl.temporal import Const, Exists, Globally, Next, All, Finally
>>> c = CTLChecker(g, lambda f: np.full(3, f.value))  # states 0 -> 1 -> 2, 2 is dead
>>> c.sat(Exists(Globally(Const(True)))).tolist(), c.sat(All(Next(Const(False)))).tolist()
([True, True, True], [False, False, True])
>>> c.sat(Exists(Next(Const(True)))).tolist(), c.sat(All(Finally(Const(False)))).tolist()
([True, True, False], [False, False, False])
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from pnl.temporal import (
    All,
    And,
    Exists,
    Finally,
    Formula,
    Globally,
    Next,
    Not,
    Or,
    Release,
    Until,
    WeakUntil,
    is_state_formula,
)

BoolArray = npt.NDArray[np.bool_]
IdxArray = npt.NDArray[Any]  # int32 or int64 indices


def _csr(keys: IdxArray, n: int) -> tuple[IdxArray, IdxArray]:
    """(indptr, order): the edges with key ``k`` are ``order[indptr[k]:indptr[k+1]]``."""
    order = np.argsort(keys, kind="stable").astype(np.int32)
    counts = np.bincount(keys, minlength=n)
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(counts, out=indptr[1:])
    return indptr, order


def _gather(indptr: IdxArray, order: IdxArray, nodes: IdxArray) -> IdxArray:
    """The edge ids of all ``nodes`` (concatenated, with repetitions)."""
    starts = indptr[nodes]
    lens = indptr[nodes + 1] - starts
    total = int(lens.sum())
    if total == 0:
        return np.zeros(0, dtype=np.int32)
    offs = np.repeat(starts - np.cumsum(lens) + lens, lens)
    out: IdxArray = order[offs + np.arange(total, dtype=np.int64)]
    return out


@dataclass
class Graph:
    """A directed multigraph on states ``0..n-1``; edge ``e`` is ``src[e] -> dst[e]`` by
    transition ``tr[e]`` (``-1`` for an added deadlock self-loop)."""

    n: int
    src: IdxArray
    dst: IdxArray
    tr: IdxArray

    def __post_init__(self) -> None:
        self.src = np.asarray(self.src, dtype=np.int32)  # int32: a few bytes per edge
        self.dst = np.asarray(self.dst, dtype=np.int32)
        self.tr = np.asarray(self.tr, dtype=np.int32)
        self.fwd = _csr(self.src, self.n)
        self.rev = _csr(self.dst, self.n)
        self.dead: BoolArray = np.diff(self.fwd[0]) == 0

    def with_deadlock_loops(self) -> Graph:
        """The same graph with a self-loop (transition ``-1``) on every deadlock."""
        d = np.flatnonzero(self.dead).astype(np.int32)
        return Graph(
            self.n,
            np.concatenate([self.src, d]),
            np.concatenate([self.dst, d]),
            np.concatenate([self.tr, np.full(d.size, -1, dtype=np.int32)]),
        )

    def successors(self, nodes: IdxArray) -> IdxArray:
        """Edge ids leaving ``nodes``."""
        return _gather(*self.fwd, nodes)

    def predecessors(self, nodes: IdxArray) -> IdxArray:
        """Edge ids entering ``nodes``."""
        return _gather(*self.rev, nodes)


class NotCTL(ValueError):
    """The formula is not in CTL (a path formula that is not one temporal operator over
    state formulas)."""


class CTLChecker:
    """Satisfaction sets of CTL formulas over ``graph``; ``label(f)`` gives the mask of a
    state formula without temporal operators (atoms and their boolean combinations)."""

    def __init__(self, graph: Graph, label: Callable[[Formula], BoolArray]) -> None:
        self.g = graph
        self.label = label
        self.memo: dict[Formula, BoolArray] = {}

    # ------------------------------------------------------------ the three primitives

    def ex(self, p: BoolArray) -> BoolArray:
        out = np.zeros(self.g.n, dtype=bool)
        out[self.g.src[p[self.g.dst]]] = True
        return out

    def eu(self, p: BoolArray, q: BoolArray) -> BoolArray:
        z = q.copy()
        frontier = np.flatnonzero(z)
        while frontier.size:
            pre = self.g.src[self.g.predecessors(frontier)]
            new = np.unique(pre[p[pre] & ~z[pre]])  # filter first: the rest is small
            z[new] = True
            frontier = new
        return z

    def eg(self, p: BoolArray) -> BoolArray:
        g = self.g
        z = p.copy()
        cnt = np.bincount(g.src[z[g.dst]], minlength=g.n)
        out = np.flatnonzero(z & ~g.dead & (cnt == 0))
        while out.size:
            z[out] = False
            pre = g.src[g.predecessors(out)]
            np.subtract.at(cnt, pre, 1)
            pre = pre[z[pre] & (cnt[pre] == 0) & ~g.dead[pre]]
            out = np.unique(pre)
        return z

    # ------------------------------------------------------------ formulas

    def sat(self, f: Formula) -> BoolArray:
        got = self.memo.get(f)
        if got is None:
            got = self._sat(f)
            self.memo[f] = got
        return got

    def _sat(self, f: Formula) -> BoolArray:
        if is_state_formula(f):
            return self.label(f)
        if isinstance(f, Not):
            return ~self.sat(f.item)
        if isinstance(f, And):
            out = np.ones(self.g.n, dtype=bool)
            for g in f.items:
                out &= self.sat(g)
            return out
        if isinstance(f, Or):
            out = np.zeros(self.g.n, dtype=bool)
            for g in f.items:
                out |= self.sat(g)
            return out
        if isinstance(f, Exists):
            return self._exists(f.path)
        if isinstance(f, All):
            return self._all(f.path)
        raise NotCTL("a temporal operator outside a path quantifier")

    def _exists(self, path: Formula) -> BoolArray:
        n = self.g.n
        if isinstance(path, Next):
            return self.ex(self.sat(path.item))
        if isinstance(path, Finally):
            return self.eu(np.ones(n, dtype=bool), self.sat(path.item))
        if isinstance(path, Globally):
            return self.eg(self.sat(path.item))
        if isinstance(path, Until):
            return self.eu(self.sat(path.left), self.sat(path.right))
        if isinstance(path, WeakUntil):
            p, q = self.sat(path.left), self.sat(path.right)
            return self.eu(p, q) | self.eg(p)
        if isinstance(path, Release):
            return ~self._a_until(~self.sat(path.left), ~self.sat(path.right))
        raise NotCTL("a path quantifier over a formula that is not one temporal operator")

    def _all(self, path: Formula) -> BoolArray:
        n = self.g.n
        if isinstance(path, Next):
            return ~self.ex(~self.sat(path.item))
        if isinstance(path, Finally):
            return ~self.eg(~self.sat(path.item))
        if isinstance(path, Globally):
            return ~self.eu(np.ones(n, dtype=bool), ~self.sat(path.item))
        if isinstance(path, Until):
            return self._a_until(self.sat(path.left), self.sat(path.right))
        if isinstance(path, WeakUntil):
            p, q = self.sat(path.left), self.sat(path.right)
            return ~self.eu(~q, ~p & ~q)
        if isinstance(path, Release):
            return ~self.eu(~self.sat(path.left), ~self.sat(path.right))
        raise NotCTL("a path quantifier over a formula that is not one temporal operator")

    def _a_until(self, p: BoolArray, q: BoolArray) -> BoolArray:
        return ~(self.eu(~q, ~p & ~q) | self.eg(~q))

    # ------------------------------------------------------------ witnesses

    def path_to(self, allowed: BoolArray, target: BoolArray, start: int = 0) -> list[int] | None:
        """Edge ids of a shortest path from ``start`` to a ``target`` state whose states
        before the last are all ``allowed`` (``None`` if there is none)."""
        g = self.g
        if target[start]:
            return []
        if not allowed[start]:
            return None
        via = np.full(g.n, -1, dtype=np.int64)
        seen = np.zeros(g.n, dtype=bool)
        seen[start] = True
        frontier = np.array([start], dtype=np.int64)
        while frontier.size:
            es = g.successors(frontier)
            d = g.dst[es]
            fresh = ~seen[d]
            es, d = es[fresh], d[fresh]
            d, first = np.unique(d, return_index=True)
            es = es[first]
            seen[d] = True
            via[d] = es
            hits = d[target[d]]
            if hits.size:
                return self._unwind(via, int(hits[0]), start)
            frontier = d[allowed[d]]
        return None

    def _unwind(self, via: IdxArray, i: int, start: int) -> list[int]:
        out: list[int] = []
        while i != start:
            e = int(via[i])
            out.append(e)
            i = int(self.g.src[e])
        out.reverse()
        return out

    def lasso_in(self, z: BoolArray, start: int = 0) -> tuple[list[int], int | None]:
        """A path from ``start`` staying in ``z`` (an ``E G`` set): edge ids, and the position
        where its cycle starts (``None``: it ends in a deadlock, a maximal finite path)."""
        g = self.g
        order: dict[int, int] = {start: 0}
        edges: list[int] = []
        i = start
        while True:
            es = g.successors(np.array([i], dtype=np.int64))
            es = es[z[g.dst[es]]]
            if es.size == 0:
                return edges, None
            # prefer a successor already on the path (closes the cycle soonest)
            on = [e for e in es.tolist() if int(g.dst[e]) in order]
            e = on[0] if on else int(es[0])
            edges.append(e)
            j = int(g.dst[e])
            if j in order:
                return edges, order[j]
            order[j] = len(edges)
            i = j

    def witness(self, f: Formula) -> tuple[list[int], int | None] | None:
        """Edge ids of a witness at state 0 (and where its cycle starts, ``None`` for a
        finite path): of ``f`` when it is ``E φ`` and holds, of its negation when it is
        ``A φ`` and is violated (``not`` at the root flips).  ``None`` otherwise."""
        holds = bool(self.sat(f)[0])
        neg = False
        while isinstance(f, Not):
            f, neg = f.item, not neg
        if isinstance(f, Exists) and holds != neg:
            return self._e_witness(f.path, False)
        if isinstance(f, All) and holds == neg:
            return self._e_witness(f.path, True)
        return None

    def _e_witness(self, path: Formula, negated: bool) -> tuple[list[int], int | None] | None:
        """A witness of ``E path`` (``negated``: of ``E not path``) at state 0."""
        n = self.g.n
        every = np.ones(n, dtype=bool)

        def until_or_g(p: BoolArray, q: BoolArray) -> tuple[list[int], int | None] | None:
            # E [p U q] if possible, else E G p
            if self.eu(p, q)[0]:
                found = self.path_to(p, q)
                return None if found is None else (found, None)
            return self.lasso_in(self.eg(p))

        if isinstance(path, Next):
            p = self.sat(path.item)
            target = ~p if negated else p
            es = self.g.successors(np.array([0], dtype=np.int64))
            es = es[target[self.g.dst[es]]]
            return ([int(es[0])], None) if es.size else None
        if isinstance(path, Finally | Globally):
            p = self.sat(path.item)
            if isinstance(path, Finally) != negated:  # E F p  /  E not G p = E F not p
                found = self.path_to(every, p if not negated else ~p)
                return None if found is None else (found, None)
            return self.lasso_in(self.eg(~p if negated else p))
        assert isinstance(path, Until | WeakUntil | Release)
        a, b = self.sat(path.left), self.sat(path.right)
        if isinstance(path, Until):
            return until_or_g(~b, ~a & ~b) if negated else self._finite(a, b)
        if isinstance(path, WeakUntil):
            return self._finite(~b, ~a & ~b) if negated else until_or_g(a, b)
        return self._finite(~a, ~b) if negated else until_or_g(b, a & b)

    def _finite(self, p: BoolArray, q: BoolArray) -> tuple[list[int], int | None] | None:
        found = self.path_to(p, q)
        return None if found is None else (found, None)
