"""LTL-X stubborn sets (pnl.compiler.analysis.stubborn_ltl): on random nets with weights,
inhibitor and read arcs and capacities and random LTL formulas without X, the reduced graph
gives the verdict of the full graph, its witnesses are runs of the net, and it stores fewer
markings where the net has independent work."""

from __future__ import annotations

import numpy as np
import pytest
from builders import Shape, nets
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from ltl_words import atoms, formulas

from pnl.build import NetBuilder
from pnl.compiler.analysis.ltl import check_ltl
from pnl.compiler.analysis.predicates import holds_on
from pnl.compiler.analysis.statespace import Budget, CompiledNet, compile_net, explore
from pnl.compiler.analysis.stubborn_ltl import check_ltl_reduced, without_next
from pnl.ir import Compare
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
)

NETS = nets(
    Shape(
        name=("rnd",),
        place_names=("P{i}",),
        transition_names="T{i}",
        places=(3, 7),
        transitions=(3, 7),
        capacities=(None, None, None, 2, 3),
        pre=(0, 2),
        post_weights=(1, 2),
        inhibit=(0, 2),
        inhibit_weights=(1, 2),
        inhibit_odds=3,
        read=(0, 1),
    )
)


def _truth(cn: CompiledNet, f: Formula, rows: np.ndarray, dead: np.ndarray) -> np.ndarray:
    """A reference evaluation of a state formula on explicit markings."""
    if isinstance(f, Atom):
        return holds_on(f.pred, rows)
    if isinstance(f, Const):
        return np.full(rows.shape[0], f.value, dtype=bool)
    if isinstance(f, Deadlock):
        return dead.copy()
    if isinstance(f, Fireable):
        return np.array([any(cn.enabled(t, m) for t in f.transitions) for m in rows], dtype=bool)
    if isinstance(f, Not):
        return ~_truth(cn, f.item, rows, dead)
    if isinstance(f, And | Or):
        parts = [_truth(cn, g, rows, dead) for g in f.items]
        return np.logical_and.reduce(parts) if isinstance(f, And) else np.logical_or.reduce(parts)
    raise ValueError(f)


def _replays(cn: CompiledNet, steps: tuple[int, ...]) -> None:
    m = np.asarray(cn.initial, dtype=np.int64)
    for t in steps:
        assert cn.enabled(t, m), (t, m)
        m = m + np.asarray(cn.delta)[t]


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_reduced_graph_gives_the_full_verdict(data: st.DataObject) -> None:
    net = data.draw(NETS)
    cn = compile_net(net)
    ss = explore(cn, Budget(max_states=2000, keep_edges=True))
    assume(ss.complete)
    n_p, n_t = len(net.places), len(net.transitions)
    # propositions over the first places and transitions only: the rest is invisible
    f = data.draw(formulas(atoms(min(n_p, 2), min(n_t, 2)), 4, with_next=False))
    quantified = data.draw(st.sampled_from([All, Exists]))(f)
    full = check_ltl(ss, quantified)
    got = check_ltl_reduced(cn, quantified, lambda p, rows, dead: _truth(cn, p, rows, dead))
    assert got is not None
    red, stored = got
    assert red.status == full.status
    assert stored <= ss.n_states
    if red.lasso is not None:
        _replays(cn, red.lasso.steps())


def _independent(n: int) -> CompiledNet:
    """Process 0 cycles a0 -> b0 -> a0; processes 1 to ``n - 1`` each do one step a -> b."""
    b = NetBuilder("ind")
    for i in range(n):
        b.place(f"a{i}", 1)
        b.place(f"b{i}")
        b.transition(f"go{i}", pre={f"a{i}": 1}, post={f"b{i}": 1})
    b.transition("back0", pre={"b0": 1}, post={"a0": 1})
    return compile_net(b.build())


def test_independent_work_reduces() -> None:
    """``G F b0`` and friends with 7 one-step processes beside process 0's cycle: 256
    markings in full, a few on the reduced graph (the invisible steps in one order), the
    same verdicts.  (Independent *cyclic* processes reduce little: the cycle proviso
    expands them fully wherever they come back to a stored marking.)"""
    cn = _independent(8)
    b0 = Atom(Compare(((1, 1),), ">=", 1))
    ss = explore(cn, Budget(keep_edges=True))
    assert ss.n_states == 256
    for f in (All(Globally(Finally(b0))), Exists(Globally(Finally(b0))), All(Finally(b0))):
        full = check_ltl(ss, f)
        got = check_ltl_reduced(cn, f, lambda p, rows, dead: _truth(cn, p, rows, dead))
        assert got is not None
        red, stored = got
        assert red.status == full.status, f
        assert stored < ss.n_states // 4, (stored, ss.n_states)


def test_next_is_refused() -> None:
    cn = _independent(1)
    f = All(Next(Atom(Compare(((0, 1),), ">=", 1))))
    assert not without_next(f)
    with pytest.raises(ValueError):
        check_ltl_reduced(cn, f, lambda p, rows, dead: dead)


def _check(cn: CompiledNet, f: Formula) -> tuple[str, str, int, int]:
    ss = explore(cn, Budget(keep_edges=True))
    got = check_ltl_reduced(cn, f, lambda p, rows, dead: _truth(cn, p, rows, dead))
    assert got is not None
    return check_ltl(ss, f).status, got[0].status, ss.n_states, got[1]


def test_the_cycle_proviso_keeps_an_ignored_transition() -> None:
    """Process 1 cycles invisibly; process 0's one visible step must still be explored
    (the ignoring problem): ``E F b0`` holds."""
    b = NetBuilder("ignoring")
    b.place("a0", 1), b.place("b0"), b.place("a1", 1), b.place("b1")
    b.transition("go1", pre={"a1": 1}, post={"b1": 1})
    b.transition("back1", pre={"b1": 1}, post={"a1": 1})
    b.transition("go0", pre={"a0": 1}, post={"b0": 1})
    cn = compile_net(b.build())
    b0 = Atom(Compare(((1, 1),), ">=", 1))
    full, red, _, _ = _check(cn, Exists(Finally(b0)))
    assert full == red == "holds"


def test_the_visibility_proviso_keeps_both_orders() -> None:
    """Two independent visible steps: ``b1`` may come before ``b0``, so ``A G (b1 -> b0)``
    is violated; a reduction that fired only one order would say it holds."""
    b = NetBuilder("orders")
    b.place("a0", 1), b.place("b0"), b.place("a1", 1), b.place("b1")
    b.transition("go0", pre={"a0": 1}, post={"b0": 1})
    b.transition("go1", pre={"a1": 1}, post={"b1": 1})
    cn = compile_net(b.build())
    b0 = Atom(Compare(((1, 1),), ">=", 1))
    b1 = Atom(Compare(((3, 1),), ">=", 1))
    full, red, _, _ = _check(cn, All(Globally(Or((Not(b1), b0)))))
    assert full == red == "violated"


def test_query_engine_past_the_budget() -> None:
    """13 one-step processes beside a visible cycle: the full graph (16,384 markings) passes
    a budget of 2,000, the LTL-X graph does not; the answer equals the full graph's."""
    from pnl.compiler.analysis.query import QueryOptions, check_queries
    from pnl.formula import parse_query

    b = NetBuilder("ind")
    for i in range(14):
        b.place(f"a{i}", 1)
        b.place(f"b{i}")
        b.transition(f"go{i}", pre={f"a{i}": 1}, post={f"b{i}": 1})
    b.transition("back0", pre={"b0": 1}, post={"a0": 1})
    net = b.build()
    queries = [parse_query(t, net) for t in ("A G F (b0 == 1)", "A F G (b0 == 0)")]
    small = QueryOptions(max_states=2_000, reduction=True)
    reduced = check_queries(net, queries, small)
    full = check_queries(net, queries, QueryOptions(reduction=False))
    assert [r.status for r in full] == ["holds", "violated"]
    assert [r.status for r in reduced] == [r.status for r in full]
    assert all("STUBBORN_SETS" in r.techniques for r in reduced)
    plain = check_queries(net, queries, QueryOptions(max_states=2_000, reduction=False))
    assert {r.status for r in plain} == {"unknown"}
