"""Test helpers for LTL: a direct evaluator of path formulas on lasso words, random formulas.

The evaluator is deliberately naive and independent of :mod:`pnl.compiler.analysis.buchi`: it works
on
the :mod:`pnl.temporal` tree itself (no negation normal form), with fixpoint iteration over
the positions of a lasso ``u · v^ω``.
"""

from __future__ import annotations

from collections.abc import Callable

from hypothesis import strategies as st

from pnl.ir import Compare
from pnl.temporal import (
    And,
    Atom,
    Const,
    Deadlock,
    Finally,
    Fireable,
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

StateTruth = Callable[[Formula, int], bool]  # (state formula, position) -> truth


def lasso_truth(f: Formula, n: int, loop: int, state: StateTruth) -> list[bool]:
    """The truth of path formula ``f`` at each position ``0..n-1`` of the lasso whose
    positions are ``0..n-1`` and where position ``n-1`` is followed by ``loop``."""

    def succ(i: int) -> int:
        return i + 1 if i + 1 < n else loop

    def ev(g: Formula) -> list[bool]:
        if is_state_formula(g):
            return [state(g, i) for i in range(n)]
        if isinstance(g, Not):
            return [not v for v in ev(g.item)]
        if isinstance(g, And):
            vals = [ev(h) for h in g.items]
            return [all(v[i] for v in vals) for i in range(n)]
        if isinstance(g, Or):
            vals = [ev(h) for h in g.items]
            return [any(v[i] for v in vals) for i in range(n)]
        if isinstance(g, Next):
            a = ev(g.item)
            return [a[succ(i)] for i in range(n)]
        if isinstance(g, Finally):
            return fix([True] * n, ev(g.item), least=True)
        if isinstance(g, Globally):
            return fix(ev(g.item), [False] * n, least=False, release=True)
        if isinstance(g, Until):
            return fix(ev(g.left), ev(g.right), least=True)
        if isinstance(g, WeakUntil):
            return fix(ev(g.left), ev(g.right), least=False)
        if isinstance(g, Release):
            return fix(ev(g.right), ev(g.left), least=False, release=True)
        raise TypeError(g)

    def fix(a: list[bool], b: list[bool], least: bool, release: bool = False) -> list[bool]:
        # until-like: x = b or (a and x');
        # release-like (a R b given as (b, a)): x = a and (b or x')
        x = [not least] * n
        for _ in range(2 * n + 2):
            if release:
                x = [a[i] and (b[i] or x[succ(i)]) for i in range(n)]
            else:
                x = [b[i] or (a[i] and x[succ(i)]) for i in range(n)]
        return x

    return ev(f)


def prop(i: int) -> Atom:
    """The proposition ``p_i``: place ``i`` is marked."""
    return Atom(Compare(((i, 1),), ">", 0))


def formulas(
    atoms: st.SearchStrategy[Formula], max_leaves: int = 8, with_next: bool = True
) -> st.SearchStrategy[Formula]:
    """Random quantifier-free path formulas over ``atoms`` with every operator (``X`` only
    ``with_next``)."""
    leaves = st.one_of(atoms, st.sampled_from([Const(True), Const(False)]))

    def extend(sub: st.SearchStrategy[Formula]) -> st.SearchStrategy[Formula]:
        one = st.sampled_from(
            [Not, Next, Finally, Globally] if with_next else [Not, Finally, Globally]
        )
        two = st.sampled_from([Until, Release, WeakUntil])
        many = st.sampled_from([And, Or])
        return st.one_of(
            st.builds(lambda op, a: op(a), one, sub),
            st.builds(lambda op, a, b: op(a, b), two, sub, sub),
            st.builds(lambda op, xs: op(tuple(xs)), many, st.lists(sub, min_size=2, max_size=3)),
        )

    return st.recursive(leaves, extend, max_leaves=max_leaves)


def atoms(n_p: int, n_t: int) -> st.SearchStrategy[Formula]:
    """Random propositions over places ``0..n_p-1`` and transitions ``0..n_t-1``: a place
    holding 1 or 2 tokens, a transition enabled, a deadlock."""
    return st.one_of(
        st.builds(
            lambda p, k: Atom(Compare(((p, 1),), ">=", k)),
            st.integers(0, n_p - 1),
            st.integers(1, 2),
        ),
        st.builds(lambda t: Fireable((t,)), st.integers(0, n_t - 1)),
        st.just(Deadlock()),
    )
