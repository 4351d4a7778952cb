"""LTL model checking on an explicit reachability graph (the automata-theoretic method).

API (what the query engine calls)::

    check_ltl(ss: StateSpace, formula: Formula,
              truth: Mapping[Formula, NDArray[bool]] | None = None,
              limits: Limits = Limits()) -> LTLResult
    check_graph(graph: Graph, formula: Formula,
                truth: Mapping[Formula, NDArray[bool]] | None = None,
                limits: Limits = Limits()) -> LTLResult
    state_truth(ss: StateSpace, f: Formula) -> NDArray[bool]      # a state formula, per state
    graph_of(ss: StateSpace) -> Graph
    propositions(path: Formula) -> tuple[Formula, ...]  # the state formulas to evaluate

``formula`` is ``A φ`` (:func:`pnl.temporal.is_ltl`), ``E φ`` with ``φ`` quantifier-free, or a
bare path formula ``φ`` (read as ``A φ``).  The propositions are the maximal temporal-free
subformulas of ``φ`` (:func:`propositions`, outer ``not`` removed); their truth per state is taken
from ``truth`` where given (a numpy boolean array of length ``ss.n_states``, keyed by the state
formula itself; a key ``s`` also serves ``not s``), else computed by :func:`state_truth`
(``Atom``, ``Fireable``, ``Deadlock``, ``Const`` and their boolean combinations, over the
explored net's place and transition indices).

The result (:class:`LTLResult`) has ``status`` ``"holds"``, ``"violated"`` or ``"unknown"``
(with ``reason``: the state space is partial or has no stored edges, or a budget of
:class:`Limits` ran out).  For a violated ``A φ`` (and for a holding ``E φ``) ``lasso`` is a
run of the net on which ``φ`` is false (true for ``E``): ``prefix`` then ``cycle`` repeated
forever, as state indices of the :class:`StateSpace` and the transition indices fired between
them (:class:`Lasso`).  A transition index :data:`STUTTER` (``-1``) is the implicit self-loop
of a deadlocked marking (below); it occurs only as the one step of a one-state cycle.

**Semantics of deadlocks** (the Model Checking Contest's): LTL is evaluated on infinite
paths, and a deadlocked marking (no transition enabled) repeats forever, as if it had a
self-loop.  So in a deadlock ``X p`` is ``p``, ``G p`` holds from it iff ``p`` does, and every
path of the net is infinite.  This is what verifypn does (its product successor generator
"loops the marking" when a state has no successor) and it agrees with every oracle answer of
the corpus's LTLCardinality files (``tests/test_ltl_oracle.py``).

**Method.**  ``A φ`` holds iff no run of the net is accepted by the Büchi automaton of
``not φ`` (:func:`pnl.compiler.analysis.buchi.translate`).  The product of that automaton with the
graph is built whole, with numpy: a product state ``(q, s)`` exists when marking ``s``
satisfies the label of automaton state ``q``, and one vectorised pass per automaton edge
``q -> q'`` selects the graph edges ``s -> s'`` with ``s`` valid for ``q`` and ``s'`` for
``q'``.  Emptiness: the strongly connected components of the product (scipy's
``connected_components(connection='strong')``, iterative, in C) and the product states
reachable from the initial ones (``breadth_first_order``); a reachable non-trivial component
that meets every acceptance set holds an accepting run.  The witness: the breadth-first
predecessors give the shortest prefix to the first such component met; inside it, breadth-first
searches visit one state of each acceptance set in turn and come back.  Everything is linear
in the product size and runs in compiled code, so millions of product states are fine; the
price against an on-the-fly nested DFS is that the whole graph must be explored first (the
state space is needed anyway for the other verdicts), and that a violation is not found early.

>>> from pnl.build import NetBuilder
>>> from pnl.compiler.analysis.statespace import compile_net, explore
>>> from pnl.ir import Compare
>>> from pnl.temporal import All, Atom, Finally, Globally
>>> b = NetBuilder("n"); _ = b.place("A", 1); _ = b.place("B")
>>> _ = b.transition("T", pre={"A": 1}, post={"B": 1})
>>> ss = explore(compile_net(b.build()))
>>> at_b = Atom(Compare(((1, 1),), ">", 0))
>>> check_ltl(ss, All(Finally(Globally(at_b)))).status
'holds'
>>> r = check_ltl(ss, All(Globally(Finally(Not(at_b)))))
>>> r.status, r.lasso.prefix_states, r.lasso.prefix_transitions, r.lasso.cycle_transitions
('violated', (0,), (0,), (-1,))
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import breadth_first_order, connected_components

from pnl.compiler.analysis.buchi import Buchi, TooLarge, propositions, translate
from pnl.compiler.analysis.predicates import holds_on
from pnl.compiler.analysis.statespace import StateSpace
from pnl.temporal import (
    All,
    And,
    Atom,
    Const,
    Deadlock,
    Exists,
    Fireable,
    Formula,
    Not,
    Or,
    is_state_formula,
    walk,
)

BoolArray = npt.NDArray[np.bool_]
I32 = npt.NDArray[np.int32]
STUTTER = -1  # the implicit self-loop of a deadlocked marking
HOLDS, VIOLATED, UNKNOWN = "holds", "violated", "unknown"


@dataclass(frozen=True)
class Limits:
    """Budgets of one check (``None``: unlimited)."""

    max_automaton_states: int = 5000
    max_product_states: int = 60_000_000
    max_product_edges: int = 120_000_000
    timeout: float | None = None


@dataclass(frozen=True)
class Graph:
    """An explicit transition system: ``n`` states, state 0 initial, edges ``src -> dst``
    labelled by transition ``tr``; ``dead`` lists the deadlocked states (they stutter)."""

    n: int
    src: I32
    dst: I32
    tr: I32
    dead: npt.NDArray[np.int64]


@dataclass(frozen=True)
class Lasso:
    """A run ``prefix · cycle^ω``: ``prefix_transitions[i]`` leads from ``prefix_states[i]`` to
    the next state (``cycle_states[0]`` after the last); ``cycle_transitions[j]`` from
    ``cycle_states[j]`` to ``cycle_states[j + 1]`` (back to ``cycle_states[0]`` after the last).
    The prefix is empty when the cycle starts in the initial state."""

    prefix_states: tuple[int, ...]
    prefix_transitions: tuple[int, ...]
    cycle_states: tuple[int, ...]
    cycle_transitions: tuple[int, ...]

    def steps(self) -> tuple[int, ...]:
        """The transitions of the prefix and of one turn of the cycle, stutters left out."""
        return tuple(t for t in (*self.prefix_transitions, *self.cycle_transitions) if t >= 0)


@dataclass(frozen=True)
class LTLResult:
    status: str  # HOLDS | VIOLATED | UNKNOWN
    lasso: Lasso | None = None  # A φ violated: a run where φ fails; E φ holds: one where it holds
    reason: str | None = None  # for UNKNOWN
    automaton_states: int = 0
    product_states: int = 0
    product_edges: int = 0
    seconds: float = 0.0


# ---------------------------------------------------------------- state formulas


def _enabled(ss: StateSpace, t: int) -> BoolArray:
    net = ss.net
    out = np.ones(ss.n_states, dtype=bool)
    for idx, val, cmp in (
        (net.need_idx[t], net.need_val[t], np.greater_equal),
        (net.inh_idx[t], net.inh_val[t], np.less),
        (net.cap_idx[t], net.cap_val[t], np.less_equal),
    ):
        for p, v in zip(idx.tolist(), val.tolist(), strict=True):
            out &= cmp(ss.column(p), v)
    return out


def state_truth(ss: StateSpace, f: Formula) -> BoolArray:
    """The truth of the state formula ``f`` in every state of ``ss`` (a boolean per state).

    ``Fireable`` and ``Deadlock`` use the explored net's enabling rule (arcs, inhibitors,
    capacities; :class:`~pnl.compiler.analysis.statespace.CompiledNet`)."""
    n = ss.n_states
    if isinstance(f, Atom):
        return holds_on(f.pred, ss.view)
    if isinstance(f, Const):
        return np.full(n, f.value, dtype=bool)
    if isinstance(f, Deadlock):
        out = np.zeros(n, dtype=bool)
        out[ss.dead] = True
        return out
    if isinstance(f, Fireable):
        out = np.zeros(n, dtype=bool)
        for t in f.transitions:
            out |= _enabled(ss, t)
        return out
    if isinstance(f, Not):
        return ~state_truth(ss, f.item)
    if isinstance(f, And | Or):
        acc = np.full(n, isinstance(f, And), dtype=bool)
        for item in f.items:
            v = state_truth(ss, item)
            acc = acc & v if isinstance(f, And) else acc | v
        return acc
    raise ValueError(f"not a state formula: {f!r}")


def graph_of(ss: StateSpace) -> Graph:
    """The stored reachability graph of ``ss`` (needs ``Budget(keep_edges=True)``)."""
    if ss.edges is None:
        raise ValueError("the state space has no stored edges")
    src, dst, tr = ss.edges
    return Graph(ss.n_states, src, dst, tr, ss.dead)


# ---------------------------------------------------------------- checking


def _split(formula: Formula) -> tuple[Formula, bool]:
    """(path formula, universal?) of ``A φ``, ``E φ`` or ``φ``."""
    if isinstance(formula, All | Exists):
        path = formula.path
        universal = isinstance(formula, All)
    else:
        path, universal = formula, True
    if any(isinstance(g, All | Exists) for g in walk(path)):
        raise ValueError("not an LTL formula: a path quantifier inside the path formula")
    return path, universal


def check_ltl(
    ss: StateSpace,
    formula: Formula,
    truth: Mapping[Formula, BoolArray] | None = None,
    limits: Limits = Limits(),
) -> LTLResult:
    """Check the LTL ``formula`` on the state space ``ss`` (see the module doc)."""
    if not ss.complete:
        return LTLResult(UNKNOWN, reason=f"the state space is partial ({ss.reason})")
    if ss.edges is None:
        return LTLResult(UNKNOWN, reason="the edges of the state space were not stored (budget)")

    def base(f: Formula) -> BoolArray:
        return state_truth(ss, f)

    return _check(graph_of(ss), formula, _lookup(truth or {}, ss.n_states, base), limits)


def check_graph(
    graph: Graph,
    formula: Formula,
    truth: Mapping[Formula, BoolArray] | None = None,
    limits: Limits = Limits(),
) -> LTLResult:
    """Check ``formula`` on a plain :class:`Graph`; ``truth`` must give every proposition."""

    def base(f: Formula) -> BoolArray:
        raise KeyError(f"no truth values given for the proposition {f!r}")

    return _check(graph, formula, _lookup(truth or {}, graph.n, base), limits)


def _lookup(
    given: Mapping[Formula, BoolArray], n: int, base: Callable[[Formula], BoolArray]
) -> Callable[[Formula], BoolArray]:
    """Truth of a state formula: given, or composed from given parts, or from ``base``."""

    def get(f: Formula) -> BoolArray:
        if f in given:
            return np.asarray(given[f], dtype=bool)
        if isinstance(f, Const):
            return np.full(n, f.value, dtype=bool)
        if isinstance(f, Not):
            return ~get(f.item)
        if isinstance(f, And | Or):
            acc = np.full(n, isinstance(f, And), dtype=bool)
            for item in f.items:
                acc = acc & get(item) if isinstance(f, And) else acc | get(item)
            return acc
        return base(f)

    return get


def _check(
    graph: Graph, formula: Formula, lookup: Callable[[Formula], BoolArray], limits: Limits
) -> LTLResult:
    t0 = time.monotonic()
    path, universal = _split(formula)
    # A φ: search a run of not φ; E φ: search a run of φ (E φ = not A not φ)
    try:
        aut = translate(Not(path) if universal else path, limits.max_automaton_states)
    except TooLarge as e:
        return LTLResult(UNKNOWN, reason=str(e), seconds=time.monotonic() - t0)
    props = [np.asarray(lookup(p), dtype=bool) for p in aut.props]
    for p, v in zip(aut.props, props, strict=True):
        if v.shape != (graph.n,) or not is_state_formula(p):
            raise ValueError(f"truth of {p!r}: expected {graph.n} booleans")
    found = _search(graph, aut, props, limits, t0)
    secs = time.monotonic() - t0
    if isinstance(found, str):
        return LTLResult(UNKNOWN, reason=found, automaton_states=aut.n_states, seconds=secs)
    lasso, n_nodes, n_edges = found
    if universal:
        status = HOLDS if lasso is None else VIOLATED
    else:
        status = VIOLATED if lasso is None else HOLDS
    return LTLResult(status, lasso, None, aut.n_states, n_nodes, n_edges, secs)


def _search(
    g: Graph, aut: Buchi, props: list[BoolArray], limits: Limits, t0: float
) -> tuple[Lasso | None, int, int] | str:
    """An accepting run of the product of ``g`` and ``aut`` (or None), or why not decided."""
    n, n_q = g.n, aut.n_states
    valid = np.ones((n_q, n), dtype=bool)
    for q in range(n_q):
        for i in aut.pos[q]:
            valid[q] &= props[i]
        for i in aut.neg[q]:
            valid[q] &= ~props[i]
    counts = valid.sum(axis=1)
    n_nodes = int(counts.sum())
    if n_nodes > limits.max_product_states:
        return f"product of {n_nodes} states exceeds the budget of {limits.max_product_states}"
    root = n_nodes  # a super-root leading to the initial product states
    ids = np.full((n_q, n), -1, dtype=np.int64 if n_nodes >= 2**31 - 1 else np.int32)
    ids[valid] = np.arange(n_nodes, dtype=ids.dtype)  # row-major: ids of q's states contiguous
    # the graph's edges plus the stutter self-loops of deadlocks
    dead = g.dead.astype(np.int32)
    src = np.concatenate([g.src.astype(np.int32), dead])
    dst = np.concatenate([g.dst.astype(np.int32), dead])
    p_src: list[npt.NDArray[np.int64]] = []
    p_dst: list[npt.NDArray[np.int64]] = []
    n_edges = 0
    for q in range(n_q):
        if limits.timeout is not None and time.monotonic() - t0 > limits.timeout:
            return f"timeout after {limits.timeout:g} s building the product"
        if not aut.succ[q]:
            continue
        sel = np.flatnonzero(valid[q][src])
        s_sel, d_sel = src[sel], dst[sel]
        for q2 in aut.succ[q]:
            m = valid[q2][d_sel]
            p_src.append(ids[q, s_sel[m]])
            p_dst.append(ids[q2, d_sel[m]])
            n_edges += int(m.sum())
            if n_edges > limits.max_product_edges:
                return f"product of more than {limits.max_product_edges} edges exceeds the budget"
    init = [int(ids[q, 0]) for q in aut.initial if valid[q, 0]]
    if not init:
        return None, n_nodes, n_edges
    p_src.append(np.full(len(init), root, dtype=np.int64))
    p_dst.append(np.array(init, dtype=np.int64))
    rows = np.concatenate(p_src)
    cols = np.concatenate(p_dst)
    size = n_nodes + 1
    mat = csr_matrix((np.ones(rows.size, dtype=bool), (rows, cols)), shape=(size, size))
    del rows, cols, p_src, p_dst
    order, pred = breadth_first_order(mat, root, directed=True, return_predecessors=True)
    n_comp, labels = connected_components(mat, directed=True, connection="strong")
    comp_size = np.bincount(labels, minlength=n_comp)
    good = comp_size > 1
    loops = np.flatnonzero(mat.diagonal())
    good[labels[loops]] = True
    reached = np.zeros(n_comp, dtype=bool)
    reached[labels[order]] = True
    good &= reached
    q_of = np.repeat(np.arange(n_q), counts)
    s_of = np.flatnonzero(valid.ravel()) % n if n_nodes else np.zeros(0, np.int64)
    in_acc = [np.isin(q_of, sorted(a)) for a in aut.accepting]
    for mask in in_acc:
        hit = np.zeros(n_comp, dtype=bool)
        hit[labels[:n_nodes][mask]] = True
        good &= hit
    if not good.any():
        return None, n_nodes, n_edges
    # the first accepting component met in breadth-first order: the shortest prefix
    first = order[1:][good[labels[order[1:]]]]
    x = int(first[0])
    prefix = _back(pred, x, root)
    cycle = _cycle(mat, labels, x, [m for m in in_acc])
    states_pre = [int(s_of[v]) for v in prefix[:-1]]
    states_cyc = [int(s_of[v]) for v in cycle[:-1]]
    return _lasso(g, states_pre, states_cyc), n_nodes, n_edges


def _back(pred: npt.NDArray[np.int32], x: int, root: int) -> list[int]:
    """The nodes from the root's successor to ``x`` along breadth-first predecessors."""
    out = [x]
    while int(pred[out[-1]]) != root:
        out.append(int(pred[out[-1]]))
    out.reverse()
    return out


def _cycle(
    mat: csr_matrix, labels: npt.NDArray[np.int32], x: int, in_acc: list[BoolArray]
) -> list[int]:
    """A cycle ``x ... x`` (at least one edge) inside ``x``'s component through a state of
    every acceptance set."""
    comp = np.flatnonzero(labels == labels[x])
    local = {int(v): i for i, v in enumerate(comp.tolist())}
    sub = mat[comp][:, comp]
    lx = local[x]
    path = [lx]
    for mask in in_acc:
        targets = mask[comp] if mask.size else np.zeros(comp.size, bool)
        if targets[path[-1]]:
            continue
        path.extend(_bfs_to(sub, path[-1], targets)[1:])
    if len(path) == 1:  # close a non-empty cycle through x itself
        succ = sub.indices[sub.indptr[lx] : sub.indptr[lx + 1]]
        if lx in succ.tolist():
            path.append(lx)
        else:
            y = int(succ[0])
            target = np.zeros(comp.size, dtype=bool)
            target[lx] = True
            path.extend(_bfs_to(sub, y, target))
    elif path[-1] != lx:
        target = np.zeros(comp.size, dtype=bool)
        target[lx] = True
        path.extend(_bfs_to(sub, path[-1], target)[1:])
    return [int(comp[i]) for i in path]


def _bfs_to(sub: csr_matrix, start: int, targets: BoolArray) -> list[int]:
    """A shortest path ``start ... t`` to some target ``t`` (``[start]`` if it is one)."""
    order, pred = breadth_first_order(sub, start, directed=True, return_predecessors=True)
    hit = order[targets[order]]
    t = int(hit[0])
    out = [t]
    while out[-1] != start:
        out.append(int(pred[out[-1]]))
    out.reverse()
    return out


def _lasso(g: Graph, pre: list[int], cyc: list[int]) -> Lasso:
    """Name the transitions between consecutive states of the lasso."""
    seq = pre + cyc + [cyc[0]]
    wanted = np.unique(np.array(seq, dtype=np.int64))
    pick = np.flatnonzero(np.isin(g.src, wanted))
    step: dict[tuple[int, int], int] = {}
    for e in pick.tolist():
        step.setdefault((int(g.src[e]), int(g.dst[e])), int(g.tr[e]))
    trs = []
    for a, b in zip(seq[:-1], seq[1:], strict=True):
        t = step.get((a, b))
        if t is None:
            assert a == b, "a product edge that is no graph edge"
            t = STUTTER
        trs.append(t)
    k = len(pre)
    ptr, ctr = trs[:k], trs[k:]
    if all(t == STUTTER for t in ctr):  # the automaton moved while a deadlock stuttered
        cyc, ctr = cyc[:1], ctr[:1]
    # u·a·(v a)^ω is u·(a v)^ω: fold the prefix's tail into the cycle where it repeats it
    while pre and pre[-1] == cyc[-1] and ptr[-1] == ctr[-1]:
        pre, ptr = pre[:-1], ptr[:-1]
        cyc, ctr = [cyc[-1], *cyc[:-1]], [ctr[-1], *ctr[:-1]]
    return Lasso(tuple(pre), tuple(ptr), tuple(cyc), tuple(ctr))


__all__ = [
    "HOLDS",
    "STUTTER",
    "UNKNOWN",
    "VIOLATED",
    "Graph",
    "LTLResult",
    "Lasso",
    "Limits",
    "check_graph",
    "check_ltl",
    "graph_of",
    "propositions",
    "state_truth",
]
