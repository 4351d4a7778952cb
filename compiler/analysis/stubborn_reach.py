"""Reachability-preserving stubborn sets: the partial-order reduction for ``E F p``/``A G p``.

:class:`ReachStubborn` fires, in each marking ``m``, the enabled transitions of a stubborn
set that is closed under the two rules of :class:`~pnl.compiler.analysis.stubborn.Stubborn` and
contains, for every target ``p`` still open, an *interesting set* ``A(m, p)``: transitions
of which every firing sequence from ``m`` to a marking satisfying ``p`` contains at least
one (Schmidt's "stubborn sets for standard properties"; verifypn's reachability
reduction).  Then the reduced space reaches a ``p``-marking whenever the full one does:
take a shortest sequence ``w`` from ``m`` to a ``p``-marking; it contains a stubborn
transition, and the first one, ``t``, is enabled in ``m`` (a disabled stubborn transition
stays disabled while only non-stubborn transitions fire, since the fixers of its scapegoat
are stubborn) and commutes to the front of ``w`` (no non-stubborn transition conflicts with
it).  So ``t`` is fired in the reduced space and the rest of ``w`` is one step shorter; by
induction on that length a ``p``-marking is reached.  No cycle proviso is needed: the
argument never relies on a transition being fired "eventually".  Every marking stored is
reachable, so a target seen is reachable (``E F`` holds, ``A G`` is violated, with the
path as witness), and a complete reduced space without one proves that no reachable
marking satisfies it.

``A(m, p)``, for ``p`` false in ``m``, by the shape of ``p`` in negation normal form:

* ``sum(c_i * m[p_i]) >= k`` (or ``>``, or ``==`` below ``k``): the transitions that
  increase the sum; ``<=``/``<``/``==`` above: those that decrease it; ``!=``: both;
* ``fireable(T)``: the abstract transitions starting ``T``, all disabled (the closure adds
  the fixers of their scapegoats); ``not fireable(T)``: one enabled transition among them
  (it must fire or be disabled, and what disables it conflicts with it);
* ``deadlock``: one enabled transition (likewise); ``not deadlock`` or ``false``: nothing
  (a dead marking has no successors anyway);
* ``p and q``: ``A`` of one false conjunct (the one whose closure fires fewest);
  ``p or q``: the union of ``A`` of every disjunct.

The choice depends on the status vector and on which linear atoms must rise or fall, so
the stubborn sets are cached on both (:meth:`ReachStubborn.signature`).

>>> from pnl.build import NetBuilder
>>> from pnl.compiler.analysis.statespace import compile_net
>>> from pnl.compiler.analysis.atoms import AtomContext
>>> from pnl.compiler.analysis.reach import ReachGoal
>>> from pnl.ir import Compare
>>> from pnl.temporal import Atom
>>> b = NetBuilder("n")
>>> for i in range(4): _ = b.place(f"a{i}", 1); _ = b.place(f"b{i}")
>>> for i in range(4): _ = b.transition(f"t{i}", pre={f"a{i}": 1}, post={f"b{i}": 1})
>>> cn = compile_net(b.build())
>>> g = ReachGoal(Atom(Compare(((1, 1),), "==", 1)), AtomContext(cn, {}))
>>> ss = search_reduced(cn, [g])
>>> ss.n_states, [cn.labels[t] for t in ss.path(g.first)]
(2, ['t0'])
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

from pnl import ir
from pnl.compiler.analysis.atoms import AtomContext
from pnl.compiler.analysis.reach import Goal, ReachGoal, feeder
from pnl.compiler.analysis.statespace import (
    Budget,
    CompiledNet,
    HashCollision,
    IntArray,
    Progress,
    StateSpace,
    VectorExplorer,
)
from pnl.compiler.analysis.stubborn import BoolArray, Stubborn, _bits
from pnl.temporal import And, Atom, Const, Deadlock, Fireable, Formula, Not, Or

# what a linear atom needs in a marking: nothing (it holds), a rise, a fall, any change
TRUE, RISE, FALL, CHANGE = 0, 1, 2, 3
_FLIP = {"==": "!=", "!=": "==", "<": ">=", ">=": "<", "<=": ">", ">": "<="}
MAX_ALTERNATIVES = 8  # closures tried for one node's alternatives


@dataclass(frozen=True)
class _Linear:
    """``sum(coef * m[place]) op const`` (one column of the signature)."""

    places: tuple[int, ...]
    coefs: tuple[int, ...]
    op: str
    const: int
    rise: int  # bitset: transitions that increase the sum
    fall: int


@dataclass(frozen=True)
class _Node:
    """A target in negation normal form.  ``kind``: ``lin`` (``index`` into the linear
    atoms), ``fire``/``nofire`` (abstract ``transitions``), ``dead``/``live``, ``const``,
    ``and``/``or`` (``items``)."""

    kind: str
    index: int = 0
    transitions: int = 0  # bitset
    value: bool = False
    items: tuple[_Node, ...] = ()


class ReachStubborn(Stubborn):
    """Stubborn sets preserving the reachability of ``goals``' targets (those not yet
    decided when a marking is expanded)."""

    def __init__(self, net: CompiledNet, goals: Sequence[ReachGoal]) -> None:
        super().__init__(net, "any")
        self.goals = list(goals)
        self.linear: list[_Linear] = []
        self.roots = [self._node(g.target, True, g.ctx) for g in self.goals]
        self.active: tuple[int, ...] = tuple(range(len(self.goals)))

    # ---------------------------------------------------------------- compilation

    def _linear(self, pred: ir.Compare, positive: bool) -> _Node:
        op = pred.op if positive else _FLIP[pred.op]
        places = tuple(p for p, _ in pred.terms)
        coefs = tuple(c for _, c in pred.terms)
        eff = np.zeros(self.n_t, dtype=np.int64)
        for p, c in pred.terms:
            eff += c * self.net.delta[:, p]
        lin = _Linear(places, coefs, op, pred.const, _bits(eff > 0), _bits(eff < 0))
        self.linear.append(lin)
        return _Node("lin", index=len(self.linear) - 1)

    def _pred(self, pred: ir.Predicate, positive: bool) -> _Node:
        if isinstance(pred, ir.Compare):
            return self._linear(pred, positive)
        if isinstance(pred, ir.BoolConst):
            return _Node("const", value=pred.value == positive)
        if isinstance(pred, ir.Not):
            return self._pred(pred.item, not positive)
        kind = "and" if isinstance(pred, ir.And) == positive else "or"
        return _Node(kind, items=tuple(self._pred(q, positive) for q in pred.items))

    def _node(self, f: Formula, positive: bool, ctx: AtomContext) -> _Node:
        if isinstance(f, Atom):
            return self._pred(f.pred, positive)
        if isinstance(f, Const):
            return _Node("const", value=f.value == positive)
        if isinstance(f, Fireable):
            ts = 0
            for t in f.transitions:
                for a in ctx.starts.get(t, ()):
                    ts |= 1 << a
            return _Node("fire" if positive else "nofire", transitions=ts)
        if isinstance(f, Deadlock):
            return _Node("dead" if positive else "live")
        if isinstance(f, Not):
            return self._node(f.item, not positive, ctx)
        if isinstance(f, And | Or):
            kind = "and" if isinstance(f, And) == positive else "or"
            return _Node(kind, items=tuple(self._node(g, positive, ctx) for g in f.items))
        raise TypeError(f"not a state formula: {f!r}")

    # ---------------------------------------------------------------- per marking

    def _refresh(self) -> None:
        """Forget the cached sets when a goal was decided (its target no longer counts)."""
        active = tuple(i for i, g in enumerate(self.goals) if not g.decided)
        if active != self.active:
            self.active = active
            self.cache.clear()

    def signature(self, frontier: IntArray) -> npt.NDArray[np.uint8] | None:
        """What each linear atom needs in each marking of ``frontier`` (TRUE, RISE, FALL,
        CHANGE), one column per atom."""
        self._refresh()
        out = np.zeros((frontier.shape[0], len(self.linear)), dtype=np.uint8)
        for j, lin in enumerate(self.linear):
            v = np.zeros(frontier.shape[0], dtype=np.int64)
            for p, c in zip(lin.places, lin.coefs, strict=True):
                v += c * frontier[:, p].astype(np.int64)
            k, op = lin.const, lin.op
            if op in (">=", ">"):
                ok = v >= k if op == ">=" else v > k
                out[:, j] = np.where(ok, TRUE, RISE)
            elif op in ("<=", "<"):
                ok = v <= k if op == "<=" else v < k
                out[:, j] = np.where(ok, TRUE, FALL)
            elif op == "==":
                out[:, j] = np.where(v == k, TRUE, np.where(v < k, RISE, FALL))
            else:
                out[:, j] = np.where(v != k, TRUE, CHANGE)
        return out

    def _holds(self, node: _Node, en: int, need: bytes) -> bool:
        k = node.kind
        if k == "lin":
            return need[node.index] == TRUE
        if k == "fire":
            return bool(node.transitions & en)
        if k == "nofire":
            return not node.transitions & en
        if k == "dead":
            return en == 0
        if k == "live":
            return en != 0
        if k == "const":
            return node.value
        if k == "and":
            return all(self._holds(n, en, need) for n in node.items)
        return any(self._holds(n, en, need) for n in node.items)

    def _alternatives(self, node: _Node, st: list[int], en: int, need: bytes) -> list[int]:
        """Interesting sets for ``node``, false in the marking: each one alone will do."""
        k = node.kind
        if k == "lin":
            lin = self.linear[node.index]
            code = need[node.index]
            return [{RISE: lin.rise, FALL: lin.fall, CHANGE: lin.rise | lin.fall}.get(code, 0)]
        if k == "fire":
            return [node.transitions]
        if k in ("nofire", "dead"):
            pool = node.transitions & en if k == "nofire" else en
            out = []
            while pool:
                low = pool & -pool
                pool ^= low
                out.append(low)
            out.sort(key=lambda b: self.rank[b.bit_length() - 1])
            return out[:MAX_ALTERNATIVES]
        if k in ("live", "const"):
            return [0]
        false = [n for n in node.items if not self._holds(n, en, need)]
        if k == "and":
            return [a for n in false for a in self._alternatives(n, st, en, need)]
        union = 0
        for n in false:
            union |= self._best(self._alternatives(n, st, en, need), st, en)
        return [union]

    def _best(self, alternatives: list[int], st: list[int], en: int) -> int:
        """The alternative whose closure has the fewest enabled transitions."""
        if len(alternatives) == 1:
            return alternatives[0]
        best, best_n = alternatives[0], 1 << 62
        for seed in alternatives:
            _, n_en, _, _ = self.closure(st, seed, en, best_n)
            if n_en < best_n:
                best, best_n = seed, n_en
        return best

    def choose(self, status: npt.NDArray[np.unsignedinteger], extra: bytes) -> BoolArray:
        st = status.tolist()
        en = _bits(status == 0)
        if en == 0:
            return np.zeros(self.n_t, dtype=bool)
        seed = 0
        for i in self.active:
            root = self.roots[i]
            if self._holds(root, en, extra):
                continue  # a target marking: seen by its goal when stored
            seed |= self._best(self._alternatives(root, st, en, extra), st, en)
        s, _, _, _ = self.closure(st, seed, en)
        return self.mask(s & en)


def search_reduced(
    net: CompiledNet,
    goals: Sequence[Goal],
    budget: Budget | None = None,
    progress: Progress | None = None,
) -> StateSpace:
    """:func:`pnl.compiler.analysis.reach.search` on the space reduced by :class:`ReachStubborn` for
    ``goals`` (all :class:`~pnl.compiler.analysis.reach.ReachGoal`): breadth first, stopped when
    every
    goal is decided; a goal's ``first`` is a state of the reduced space and ``path`` to it a
    firing sequence of ``net``.  Edges are not kept.  ``stats["stubborn_sets"]`` counts the
    distinct stubborn sets computed."""
    reach = [g for g in goals if isinstance(g, ReachGoal)]
    if len(reach) != len(goals):
        raise TypeError("search_reduced takes reachability goals only")
    b = replace(budget or Budget(), keep_edges=False)
    before = [(g.first, g.decided) for g in reach]
    for seed in (0x5EED, 0xC0FFEE, 0xBADC0DE):
        sb = ReachStubborn(net, reach)
        stop, flush = feeder(goals)
        try:
            ss = VectorExplorer(seed=seed, reducer=sb.reduce).explore(
                net, replace(b, stop=stop), progress
            )
        except HashCollision:
            for g, (first, decided) in zip(reach, before, strict=True):
                g.first, g.decided = first, decided
            continue
        flush()
        ss.stats["stubborn_sets"] = sb.misses
        return ss
    raise HashCollision("three hash functions collided; this should never happen")


__all__ = ["ReachStubborn", "search_reduced"]
