"""State formulas of :mod:`pnl.temporal` evaluated on many markings at once.

A state formula (atoms :class:`~pnl.temporal.Atom`, :class:`~pnl.temporal.Fireable`,
:class:`~pnl.temporal.Deadlock`, :class:`~pnl.temporal.Const` under ``not``/``and``/``or``)
is evaluated on a batch of markings of the explored net (a dense ``(n, P)`` array or a
:class:`~pnl.compiler.analysis.statespace.ColumnView`), giving one boolean per marking.

Enabledness is that of the compiled net (:class:`~pnl.compiler.analysis.statespace.CompiledNet`):
input and read arcs, inhibitor arcs, capacities.  ``Fireable`` names *model* transitions;
:class:`AtomContext` maps each to the abstract transitions that start it (the transition
itself when it is immediate, ``T:start`` when it is timed), so ``fireable(T)`` on a timed
model means "``T`` may start".  ``Deadlock`` means no abstract transition at all is enabled
(host moves and ``T:finish`` included).

>>> from pnl.build import NetBuilder
>>> from pnl.compiler.analysis.statespace import compile_net
>>> from pnl.temporal import Fireable, Deadlock, Or
>>> b = NetBuilder("n"); _ = b.place("A", 1); _ = b.place("B")
>>> _ = b.transition("T", pre={"A": 1}, post={"B": 1})
>>> ctx = AtomContext(compile_net(b.build()), {0: (0,)})
>>> rows = np.array([[1, 0], [0, 1]])
>>> ctx.evaluate(Fireable((0,)), rows).tolist(), ctx.evaluate(Deadlock(), rows).tolist()
([True, False], [False, True])
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from pnl.compiler.analysis.predicates import holds_on
from pnl.compiler.analysis.statespace import CompiledNet
from pnl.temporal import And, Atom, Const, Deadlock, Fireable, Formula, Not, Or

BoolArray = npt.NDArray[np.bool_]


def enabled_on(net: CompiledNet, t: int, markings: Any) -> BoolArray:
    """Whether abstract transition ``t`` is enabled in each marking (vectorised
    :meth:`CompiledNet.enabled`)."""
    n = markings.shape[0]
    out = np.ones(n, dtype=bool)
    dense = isinstance(markings, np.ndarray)
    for idx, val, op in (
        (net.need_idx[t], net.need_val[t], np.greater_equal),
        (net.inh_idx[t], net.inh_val[t], np.less),
        (net.cap_idx[t], net.cap_val[t], np.less_equal),
    ):
        if dense and idx.size > 1:
            out &= np.all(op(markings[:, idx], val), axis=1)
            continue
        for p, w in zip(idx.tolist(), val.tolist(), strict=True):
            out &= op(markings[:, p], w)
    return out


Cache = dict[int, BoolArray]  # abstract transition -> its enabled mask on one batch


class AtomContext:
    """How to evaluate state formulas on markings of ``net``.

    ``starts`` maps a model transition index to the abstract transitions that fire or start
    it.  ``dead`` optionally gives the deadlock mask of a whole state space (it is then used
    instead of recomputing enabledness when the markings are that state space's).
    """

    def __init__(self, net: CompiledNet, starts: Mapping[int, Sequence[int]]) -> None:
        self.net = net
        self.starts = {k: tuple(v) for k, v in starts.items()}

    def enabled(self, t: int, markings: Any, cache: Cache | None = None) -> BoolArray:
        """Abstract transition ``t`` enabled in each marking (remembered in ``cache``)."""
        if cache is None:
            return enabled_on(self.net, t, markings)
        got = cache.get(t)
        if got is None:
            got = cache[t] = enabled_on(self.net, t, markings)
        return got

    def fireable(
        self, transitions: Sequence[int], markings: Any, cache: Cache | None = None
    ) -> BoolArray:
        out = np.zeros(markings.shape[0], dtype=bool)
        for t in transitions:
            for a in self.starts.get(t, ()):
                out |= self.enabled(a, markings, cache)
        return out

    def deadlock(self, markings: Any, cache: Cache | None = None) -> BoolArray:
        out = np.ones(markings.shape[0], dtype=bool)
        for t in range(self.net.n_transitions):
            out &= ~self.enabled(t, markings, cache)
        return out

    def evaluate(
        self,
        f: Formula,
        markings: Any,
        dead: BoolArray | None = None,
        cache: Cache | None = None,
    ) -> BoolArray:
        """``f`` (a state formula) in each marking; raises ``TypeError`` on a temporal one.

        ``dead`` is the deadlock mask if known; ``cache`` keeps enabled masks between calls
        on the same markings."""
        if cache is None:
            cache = {}
        n = markings.shape[0]
        if isinstance(f, Atom):
            got: BoolArray = holds_on(f.pred, markings)
            return got
        if isinstance(f, Const):
            return np.full(n, f.value, dtype=bool)
        if isinstance(f, Fireable):
            return self.fireable(f.transitions, markings, cache)
        if isinstance(f, Deadlock):
            return dead.copy() if dead is not None else self.deadlock(markings, cache)
        if isinstance(f, Not):
            return ~self.evaluate(f.item, markings, dead, cache)
        if isinstance(f, And):
            out = np.ones(n, dtype=bool)
            for g in f.items:
                out &= self.evaluate(g, markings, dead, cache)
            return out
        if isinstance(f, Or):
            out = np.zeros(n, dtype=bool)
            for g in f.items:
                out |= self.evaluate(g, markings, dead, cache)
            return out
        raise TypeError(f"not a state formula: {f!r}")
