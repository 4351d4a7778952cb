"""On-the-fly goals: reachability of a state formula and the maximum of a token sum.

A goal watches the markings of an exploration batch by batch (:meth:`Goal.feed`, with the
state index of the batch's first marking) and says when it is *decided*, i.e. when more
markings cannot change its answer.  :func:`search` runs one breadth-first exploration for a
list of goals and stops as soon as all are decided (:attr:`Budget.stop` of
:mod:`pnl.compiler.analysis.statespace`), so ``E F p`` with a witness at depth 10 needs only the
markings up to depth 10.  States are numbered breadth first, so the first marking a
:class:`ReachGoal` sees is one at minimal depth and ``StateSpace.path`` to it is a shortest
witness.  On a complete state space the same goals are fed the whole space at once.

>>> from pnl.build import NetBuilder
>>> from pnl.compiler.analysis.statespace import compile_net
>>> from pnl.compiler.analysis.atoms import AtomContext
>>> from pnl.ir import Compare
>>> from pnl.temporal import Atom
>>> b = NetBuilder("n"); _ = b.place("A", 3); _ = b.place("B")
>>> _ = b.transition("T", pre={"A": 1}, post={"B": 1})
>>> cn = compile_net(b.build())
>>> ctx = AtomContext(cn, {0: (0,)})
>>> g = ReachGoal(Atom(Compare(((1, 1),), ">=", 2)), ctx)
>>> ss = search(cn, [g])
>>> g.first, ss.path(g.first)
(2, [0, 0])
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import Any

import numpy as np
import numpy.typing as npt

from pnl.compiler.analysis.atoms import AtomContext, BoolArray, Cache
from pnl.compiler.analysis.statespace import Budget, CompiledNet, Progress, StateSpace, explore
from pnl.temporal import Formula


class Goal:
    """Something decided by looking at markings one batch at a time."""

    decided = False

    def feed(
        self,
        markings: Any,
        first: int,
        dead: BoolArray | None = None,
        cache: Cache | None = None,
    ) -> None:
        """Look at ``markings`` (state indices ``first``, ``first + 1``, ...); ``dead`` is
        their deadlock mask if known, ``cache`` shares enabled masks between goals.  A
        decided goal looks no further."""
        if not self.decided:
            self._look(markings, first, dead, cache)

    def _look(self, markings: Any, first: int, dead: BoolArray | None, cache: Cache | None) -> None:
        """:meth:`feed` on a goal not yet decided."""
        raise NotImplementedError


class ReachGoal(Goal):
    """Is a marking satisfying the state formula ``target`` reachable?  ``first`` is the
    index of the first such marking seen (``None`` while there is none)."""

    def __init__(self, target: Formula, ctx: AtomContext) -> None:
        self.target = target
        self.ctx = ctx
        self.first: int | None = None

    def _look(self, markings: Any, first: int, dead: BoolArray | None, cache: Cache | None) -> None:
        hit = np.flatnonzero(self.ctx.evaluate(self.target, markings, dead, cache))
        if hit.size:
            self.first = first + int(hit[0])
            self.decided = True


class MaxGoal(Goal):
    """The largest ``sum(m[p] for p in places)`` seen (and where); decided as soon as it
    reaches ``ceiling`` (a proven upper bound), if one is given."""

    def __init__(self, places: Sequence[int], ceiling: int | None) -> None:
        self.places = list(places)
        self.ceiling = ceiling
        self.best: int | None = None
        self.at: int | None = None

    def _look(self, markings: Any, first: int, dead: BoolArray | None, cache: Cache | None) -> None:
        total: npt.NDArray[np.int64] = np.zeros(markings.shape[0], dtype=np.int64)
        for p in self.places:
            total += markings[:, p].astype(np.int64)
        if total.size == 0:
            return
        i = int(np.argmax(total))
        if self.best is None or int(total[i]) > self.best:
            self.best, self.at = int(total[i]), first + i
        if self.ceiling is not None and self.best >= self.ceiling:
            self.decided = True

    def tighten(self, ceiling: int) -> None:
        """Lower the ceiling to ``ceiling`` (another proven upper bound)."""
        if self.ceiling is None or ceiling < self.ceiling:
            self.ceiling = ceiling
        if self.best is not None and self.best >= self.ceiling:
            self.decided = True


def feeder(
    goals: Sequence[Goal],
) -> tuple[Callable[[npt.NDArray[np.int64], int], BoolArray], Callable[[], bool]]:
    """A :attr:`Budget.stop <pnl.compiler.analysis.statespace.Budget.stop>` that feeds ``goals`` the
    stored markings and stops once every goal is decided, and the ``flush`` that feeds them
    what is still buffered (returns whether all are decided).

    Batches are small (a frontier chunk's new markings) and formulas large: the goals are
    fed buffered markings, at least 4096 and a quarter of the states so far at a time (the
    first hit is still found in BFS order; the exploration just stops a little later)."""
    buf: list[npt.NDArray[np.int64]] = []
    start = [0, 0]  # state index of the buffer's first row, rows buffered

    def flush() -> bool:
        if buf:
            rows = np.concatenate(buf)
            buf.clear()
            cache: Cache = {}
            for g in goals:
                g.feed(rows, start[0], None, cache)
            start[0] += rows.shape[0]
            start[1] = 0
        return all(g.decided for g in goals)

    def stop(rows: npt.NDArray[np.int64], first: int) -> BoolArray:
        buf.append(rows)
        start[1] += rows.shape[0]
        done = start[1] >= max(4096, first // 4) and flush()
        return np.full(rows.shape[0], done, dtype=bool)

    return stop, flush


def search(
    net: CompiledNet,
    goals: Sequence[Goal],
    budget: Budget | None = None,
    progress: Progress | None = None,
) -> StateSpace:
    """Explore breadth first until every goal is decided (or the space is complete, or the
    budget runs out).  Goals decided before the search are not fed."""
    stop, flush = feeder(goals)
    budget = budget if budget is not None else Budget(keep_edges=False)
    ss = explore(net, replace(budget, stop=stop), progress)
    flush()
    return ss
