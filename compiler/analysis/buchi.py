"""LTL to generalized Büchi automata: a tableau translation (Gerth, Peled, Vardi, Wolper 1995).

:func:`translate` takes a quantifier-free path formula of :mod:`pnl.temporal` (``X F G U R W``
over state formulas) and returns a :class:`Buchi`: a state-labelled generalized Büchi
automaton that accepts exactly the infinite words (sequences of markings) satisfying it.

* **Propositions.**  Every maximal temporal-free subformula (an ``Atom``, ``Fireable``,
  ``Deadlock`` or a boolean combination of them) is one proposition; a proposition and its
  negation share one index.  :attr:`Buchi.props` lists them: the caller evaluates each on the
  markings (a numpy boolean per state), the automaton only reads those truth values.
* **Negation normal form.**  ``not`` is pushed down to the propositions (``not X a = X not a``,
  ``not (a U b) = not a R not b``, ``F a = true U a``, ``G a = false R a``,
  ``a W b = b R (a or b)``), constants are folded.
* **States.**  A state ``q`` carries a label: the propositions that must be true
  (``pos[q]``) and false (``neg[q]``) in the marking read *in* ``q``.  A run reads marking
  ``m_i`` in state ``q_i``; it starts in one of ``initial``, moves along ``succ``, and is
  accepting when it visits every set of ``accepting`` infinitely often (one set per ``U``
  subformula; no set means every infinite run is accepting).
* **Size.**  The tableau merges nodes with equal obligations; a final pass merges states
  with the same label, successors, initial flag and acceptance (repeated until stable).

>>> from pnl.ir import Compare
>>> from pnl.temporal import Atom, Finally, Globally
>>> p = Atom(Compare(((0, 1),), ">", 0))
>>> a = translate(Globally(Finally(p)))
>>> len(a.props), a.n_states, len(a.accepting)
(1, 2, 1)
>>> translate(Globally(p)).n_states
1
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from pnl.temporal import (
    And,
    Const,
    Finally,
    Formula,
    Globally,
    Next,
    Not,
    Or,
    Release,
    Until,
    WeakUntil,
    children,
    is_state_formula,
)

# Internal NNF terms, hashable tuples:
#   ("t",) true, ("f",) false, ("p", i) proposition i, ("n", i) its negation,
#   ("and", a, b), ("or", a, b), ("X", a), ("U", a, b), ("R", a, b)
Term = tuple[object, ...]
TRUE_T: Term = ("t",)
FALSE_T: Term = ("f",)


class TooLarge(Exception):
    """The tableau grew past its node limit (the formula's automaton is too big)."""


@dataclass(frozen=True)
class Buchi:
    """A state-labelled generalized Büchi automaton over the truth values of ``props``."""

    props: tuple[Formula, ...]  # the state formulas read, by index
    pos: tuple[frozenset[int], ...]  # per state: propositions required true
    neg: tuple[frozenset[int], ...]  # per state: propositions required false
    succ: tuple[tuple[int, ...], ...]  # per state: successor states
    initial: tuple[int, ...]
    accepting: tuple[frozenset[int], ...]  # generalized Büchi sets of states

    @property
    def n_states(self) -> int:
        return len(self.pos)

    @property
    def n_edges(self) -> int:
        return sum(len(s) for s in self.succ)

    def reads(self, q: int, valuation: Sequence[bool]) -> bool:
        """Whether state ``q`` may read a marking where proposition ``i`` is ``valuation[i]``."""
        return all(valuation[i] for i in self.pos[q]) and not any(valuation[i] for i in self.neg[q])


class _Props:
    """Interning of state formulas as proposition indices (``not s`` shares ``s``'s index)."""

    def __init__(self) -> None:
        self.items: list[Formula] = []
        self.index: dict[Formula, int] = {}

    def literal(self, f: Formula, positive: bool) -> Term:
        while isinstance(f, Not):
            f, positive = f.item, not positive
        if isinstance(f, Const):
            return TRUE_T if f.value == positive else FALSE_T
        i = self.index.get(f)
        if i is None:
            i = self.index[f] = len(self.items)
            self.items.append(f)
        return ("p", i) if positive else ("n", i)


def _and(a: Term, b: Term) -> Term:
    if a == FALSE_T or b == FALSE_T:
        return FALSE_T
    if a == TRUE_T:
        return b
    if b == TRUE_T or a == b:
        return a
    return ("and", a, b)


def _or(a: Term, b: Term) -> Term:
    if a == TRUE_T or b == TRUE_T:
        return TRUE_T
    if a == FALSE_T:
        return b
    if b == FALSE_T or a == b:
        return a
    return ("or", a, b)


def _next(a: Term) -> Term:
    return a if a in (TRUE_T, FALSE_T) else ("X", a)


def _until(a: Term, b: Term) -> Term:
    if b in (TRUE_T, FALSE_T) or a == FALSE_T or a == b:
        return b  # a U true = true; a U false = false; false U b = b
    if b[0] == "U" and b[1] == TRUE_T and a == TRUE_T:
        return b  # F F b = F b
    return ("U", a, b)


def _release(a: Term, b: Term) -> Term:
    if b in (TRUE_T, FALSE_T) or a == TRUE_T or a == b:
        return b  # a R true = true; a R false = false; true R b = b
    if b[0] == "R" and b[1] == FALSE_T and a == FALSE_T:
        return b  # G G b = G b
    return ("R", a, b)


def nnf(f: Formula, props: _Props, positive: bool = True) -> Term:
    """``f`` (negated when not ``positive``) in negation normal form over ``props``."""
    if is_state_formula(f):
        return props.literal(f, positive)
    if isinstance(f, Not):
        return nnf(f.item, props, not positive)
    if isinstance(f, And | Or):
        join = _and if isinstance(f, And) == positive else _or
        out = TRUE_T if join is _and else FALSE_T
        for item in f.items:
            out = join(out, nnf(item, props, positive))
        return out
    if isinstance(f, Next):
        return _next(nnf(f.item, props, positive))
    if isinstance(f, Finally):  # F a = true U a ; not F a = false R not a
        a = nnf(f.item, props, positive)
        return _until(TRUE_T, a) if positive else _release(FALSE_T, a)
    if isinstance(f, Globally):
        a = nnf(f.item, props, positive)
        return _release(FALSE_T, a) if positive else _until(TRUE_T, a)
    if isinstance(f, Until | Release):
        a, b = nnf(f.left, props, positive), nnf(f.right, props, positive)
        return _until(a, b) if isinstance(f, Until) == positive else _release(a, b)
    if isinstance(f, WeakUntil):  # a W b = b R (a or b); not: not b U (not a and not b)
        a, b = nnf(f.left, props, positive), nnf(f.right, props, positive)
        if is_state_formula(f.left) and is_state_formula(f.right):
            ab = props.literal(Or((f.left, f.right)), positive)  # one proposition
        else:
            ab = _or(a, b) if positive else _and(a, b)
        return _release(b, ab) if positive else _until(b, ab)
    raise ValueError(f"not an LTL path formula (path quantifier inside): {f!r}")


def propositions(path: Formula) -> tuple[Formula, ...]:
    """The maximal temporal-free subformulas of ``path`` with their outer ``not`` removed:
    the state formulas whose truth an automaton of ``path`` (or of ``not path``) reads."""
    out: dict[Formula, None] = {}

    def visit(f: Formula) -> None:
        if is_state_formula(f):
            while isinstance(f, Not):
                f = f.item
            if not isinstance(f, Const):
                out.setdefault(f, None)
            return
        for c in children(f):
            visit(c)

    visit(path)
    return tuple(out)


def _subterms(t: Term) -> Iterable[Term]:
    yield t
    for c in t[1:]:
        if isinstance(c, tuple):
            yield from _subterms(c)


@functools.lru_cache(maxsize=4096)
def _order(t: Term) -> str:
    """A fixed order of terms, so that the automaton's states are numbered the same way in
    every process."""
    return repr(t)


def _tableau(
    root: Term, limit: int
) -> tuple[list[frozenset[Term]], list[set[int]], list[frozenset[Term]]]:
    """GPVW expansion: (old sets, incoming node ids (-1: initial), next sets) per node."""
    olds: list[frozenset[Term]] = []
    incoming: list[set[int]] = []
    nexts: list[frozenset[Term]] = []
    by_key: dict[tuple[frozenset[Term], frozenset[Term]], int] = {}
    # work items: (incoming, new, old, next)
    todo: list[tuple[set[int], set[Term], set[Term], set[Term]]] = [({-1}, {root}, set(), set())]
    while todo:
        inc, new, old, nxt = todo.pop()
        if not new:
            key = (frozenset(old), frozenset(nxt))
            j = by_key.get(key)
            if j is not None:
                incoming[j] |= inc
                continue
            j = by_key[key] = len(olds)
            if j >= limit:
                raise TooLarge(f"the automaton has more than {limit} states")
            olds.append(key[0])
            incoming.append(set(inc))
            nexts.append(key[1])
            todo.append(({j}, set(key[1]), set(), set()))
            continue
        f = min(new, key=_order)  # not set.pop(): its order follows the string hash seed
        new.remove(f)
        if f in old:
            todo.append((inc, new, old, nxt))
            continue
        tag = f[0]
        if tag == "f":
            continue
        if tag == "t":
            todo.append((inc, new, old, nxt))
            continue
        if tag in ("p", "n"):
            if ("n" if tag == "p" else "p", f[1]) in old:
                continue  # contradiction
            todo.append((inc, new, old | {f}, nxt))
            continue
        old2 = old | {f}
        a = f[1]
        assert isinstance(a, tuple)
        if tag == "X":
            todo.append((inc, new, old2, nxt | {a}))
        else:
            b = f[2]
            assert isinstance(b, tuple)
            first_next: set[Term]
            if tag == "and":
                todo.append((inc, new | ({a, b} - old2), old2, nxt))
                continue
            if tag == "or":
                first, first_next, second = {a}, set(), {b}
            elif tag == "U":  # a U b = b or (a and X (a U b))
                first, first_next, second = {a}, {f}, {b}
            else:  # "R": a R b = (a and b) or (b and X (a R b))
                first, first_next, second = {b}, {f}, {a, b}
            todo.append((set(inc), new | (first - old2), old2, nxt | first_next))
            todo.append((set(inc), new | (second - old2), old2, set(nxt)))
    return olds, incoming, nexts


def translate(path: Formula, max_states: int = 5000) -> Buchi:
    """The generalized Büchi automaton of the LTL path formula ``path`` (see module doc).

    Raises :class:`TooLarge` past ``max_states`` tableau nodes and ``ValueError`` when
    ``path`` holds a path quantifier.
    """
    props = _Props()
    root = nnf(path, props)
    return _automaton(root, tuple(props.items), max_states)


@functools.lru_cache(maxsize=512)
def _automaton(root: Term, props: tuple[Formula, ...], max_states: int) -> Buchi:
    """The reduced automaton of the NNF term ``root`` (cached: the engines ask the same
    formula more than once, e.g. ``A φ`` and ``E not φ``)."""
    olds, incoming, _ = _tableau(root, max_states)
    n = len(olds)
    pos = [frozenset(int(t[1]) for t in o if t[0] == "p") for o in olds]  # type: ignore[call-overload]
    neg = [frozenset(int(t[1]) for t in o if t[0] == "n") for o in olds]  # type: ignore[call-overload]
    succ: list[set[int]] = [set() for _ in range(n)]
    initial = set()
    for j, inc in enumerate(incoming):
        for i in inc:
            if i < 0:
                initial.add(j)
            else:
                succ[i].add(j)
    untils = sorted({t for t in _subterms(root) if t[0] == "U"}, key=repr)
    acc = [frozenset(j for j in range(n) if u not in olds[j] or u[2] in olds[j]) for u in untils]
    return _reduce(props, pos, neg, succ, initial, acc)


def _reduce(
    props: tuple[Formula, ...],
    pos: list[frozenset[int]],
    neg: list[frozenset[int]],
    succ: list[set[int]],
    initial: set[int],
    acc: list[frozenset[int]],
) -> Buchi:
    """The tableau's automaton, made smaller without changing its language."""
    a = Buchi(
        props,
        tuple(pos),
        tuple(neg),
        tuple(tuple(sorted(s)) for s in succ),
        tuple(sorted(initial)),
        tuple(acc),
    )
    a = _trim(_clean_acc(a))
    for _ in range(4):
        before = (a.n_states, a.n_edges, len(a.initial))
        a = _trim(_clean_acc(_simulate(_bisimulate(a))))
        if (a.n_states, a.n_edges, len(a.initial)) == before:
            break
    return a


def _quotient(a: Buchi, cls: list[int]) -> Buchi:
    """Merge the states of each class (``cls[q]``: the class of ``q``, numbered from 0 in
    order of first appearance); the class of a state keeps that state's label and acceptance."""
    m = max(cls) + 1 if cls else 0
    rep = [-1] * m
    for q, c in enumerate(cls):
        if rep[c] < 0:
            rep[c] = q
    succ: list[set[int]] = [set() for _ in range(m)]
    for q, c in enumerate(cls):
        succ[c] |= {cls[r] for r in a.succ[q]}
    return Buchi(
        a.props,
        tuple(a.pos[r] for r in rep),
        tuple(a.neg[r] for r in rep),
        tuple(tuple(sorted(s)) for s in succ),
        tuple(sorted({cls[q] for q in a.initial})),
        tuple(frozenset(cls[q] for q in f) for f in a.accepting),
    )


def _renumber(keys: Sequence[object]) -> list[int]:
    ids: dict[object, int] = {}
    return [ids.setdefault(k, len(ids)) for k in keys]


def _bisimulate(a: Buchi) -> Buchi:
    """Merge states with equal label, acceptance, initial flag and successors' classes,
    until stable (a bisimulation)."""
    cls = list(range(a.n_states))
    while True:
        keys = [
            (
                a.pos[q],
                a.neg[q],
                q in a.initial,
                tuple(q in f for f in a.accepting),
                frozenset(cls[r] for r in a.succ[q]),
            )
            for q in range(a.n_states)
        ]
        new = _renumber(keys)
        if len(set(new)) == len(set(cls)):
            return _quotient(a, new)
        cls = new


def _simulation(a: Buchi) -> npt.NDArray[np.bool_]:
    """``R[q1, q2]``: ``q2`` directly simulates ``q1`` (reads every letter ``q1`` reads, is
    in every acceptance set ``q1`` is in, and matches each move by a move to a state that
    simulates the target): then every run from ``q1`` has a run from ``q2`` on the same
    word that is accepting whenever it is."""
    n = a.n_states
    succ = np.zeros((n, n), dtype=np.int32)
    for q, rs in enumerate(a.succ):
        succ[q, list(rs)] = 1
    rel = np.array(
        [[a.pos[q2] <= a.pos[q1] and a.neg[q2] <= a.neg[q1] for q2 in range(n)] for q1 in range(n)],
        dtype=bool,
    ).reshape(n, n)
    for f in a.accepting:
        inside = np.zeros(n, dtype=bool)
        inside[list(f)] = True
        rel &= ~inside[:, None] | inside[None, :]
    while True:
        match = (rel.astype(np.int32) @ succ.T) > 0  # match[r1, q2]: some move of q2 covers r1
        bad = (succ @ (~match).astype(np.int32)) > 0  # some move of q1 is not covered
        new = rel & ~bad
        if np.array_equal(new, rel):
            return rel
        rel = new


def _simulate(a: Buchi) -> Buchi:
    """Merge simulation-equivalent states, then drop each move (and initial state) that a
    sibling strictly simulates (Somenzi and Bloem 2000, direct simulation)."""
    if a.n_states <= 1:
        return a
    for _ in range(a.n_states):
        rel = _simulation(a)
        eq = rel & rel.T
        if int(eq.sum()) == a.n_states:
            break
        a = _quotient(a, _renumber([int(np.flatnonzero(eq[q])[0]) for q in range(a.n_states)]))
    strict = rel & ~rel.T

    def prune(states: Sequence[int]) -> tuple[int, ...]:
        return tuple(r for r in states if not any(strict[r, r2] for r2 in states))

    return Buchi(
        a.props, a.pos, a.neg, tuple(prune(s) for s in a.succ), prune(a.initial), a.accepting
    )


def _trim(a: Buchi) -> Buchi:
    """Keep the states reachable from an initial state that can reach an accepting cycle."""
    if a.n_states == 0:
        return a
    preds: list[list[int]] = [[] for _ in range(a.n_states)]
    for q, rs in enumerate(a.succ):
        for r in rs:
            preds[r].append(q)
    useful = _closure(_accepting_cycles(a), preds, lambda q: True)
    keep = sorted(_closure({q for q in a.initial if q in useful}, a.succ, useful.__contains__))
    return _restrict(a, keep)


def _accepting_cycles(a: Buchi) -> set[int]:
    """The states of the strongly connected components that hold a cycle and meet every
    acceptance set (an accepting run can stay there forever)."""
    labels = _sccs(a.succ)
    members: dict[int, set[int]] = {}
    for q, c in enumerate(labels):
        members.setdefault(c, set()).add(q)
    out: set[int] = set()
    for qs in members.values():
        cyclic = len(qs) > 1 or any(q in a.succ[q] for q in qs)
        if cyclic and all(qs & f for f in a.accepting):
            out |= qs
    return out


def _closure(
    start: set[int], moves: Sequence[Sequence[int]], allowed: Callable[[int], bool]
) -> set[int]:
    """``start`` and every state reached from it by ``moves`` through ``allowed`` states."""
    seen = set(start)
    stack = list(seen)
    while stack:
        for r in moves[stack.pop()]:
            if r not in seen and allowed(r):
                seen.add(r)
                stack.append(r)
    return seen


def _restrict(a: Buchi, keep: Sequence[int]) -> Buchi:
    """``a`` on the states ``keep`` (sorted), renumbered in that order."""
    new = {q: i for i, q in enumerate(keep)}
    return Buchi(
        a.props,
        tuple(a.pos[q] for q in keep),
        tuple(a.neg[q] for q in keep),
        tuple(tuple(new[r] for r in a.succ[q] if r in new) for q in keep),
        tuple(new[q] for q in a.initial if q in new),
        tuple(frozenset(new[q] for q in f if q in new) for f in a.accepting),
    )


def _sccs(succ: Sequence[Sequence[int]]) -> list[int]:
    """The strongly connected component of each state (iterative Tarjan)."""
    n = len(succ)
    index = [-1] * n
    low = [0] * n
    comp = [-1] * n
    on_stack = [False] * n
    stack: list[int] = []
    counter = 0
    n_comp = 0
    for root in range(n):
        if index[root] >= 0:
            continue
        work = [(root, 0)]
        while work:
            v, i = work.pop()
            if i == 0:
                index[v] = low[v] = counter
                counter += 1
                stack.append(v)
                on_stack[v] = True
            if i < len(succ[v]):
                work.append((v, i + 1))
                w = succ[v][i]
                if index[w] < 0:
                    work.append((w, 0))
                elif on_stack[w]:
                    low[v] = min(low[v], index[w])
                continue
            if low[v] == index[v]:
                while True:
                    w = stack.pop()
                    on_stack[w] = False
                    comp[w] = n_comp
                    if w == v:
                        break
                n_comp += 1
            if work:
                u = work[-1][0]
                low[u] = min(low[u], low[v])
    return comp


def _clean_acc(a: Buchi) -> Buchi:
    """Drop acceptance sets holding every state, duplicates, and supersets of others."""
    sets = sorted(set(a.accepting), key=lambda f: (len(f), sorted(f)))
    kept: list[frozenset[int]] = []
    for f in sets:
        if len(f) < a.n_states and not any(k <= f for k in kept):
            kept.append(f)
    return Buchi(a.props, a.pos, a.neg, a.succ, a.initial, tuple(kept))


__all__ = ["Buchi", "TooLarge", "nnf", "propositions", "translate"]
