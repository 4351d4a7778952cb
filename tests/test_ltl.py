"""The LTL checker (:mod:`pnl.compiler.analysis.ltl`) on random small nets (weights, inhibitor arcs,
deadlocks) with random formulas: cross-checks between formulations, a brute-force search
for counterexample lassos over a networkx graph, and every witness replayed."""

from __future__ import annotations

from collections.abc import Sequence

import networkx as nx
import numpy as np
import pytest
from builders import Shape, nets
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from ltl_words import atoms, formulas, lasso_truth

from pnl.build import NetBuilder
from pnl.compiler.analysis.ltl import (
    STUTTER,
    Lasso,
    Limits,
    check_ltl,
    propositions,
    state_truth,
)
from pnl.compiler.analysis.statespace import Budget, StateSpace, compile_net, explore
from pnl.ir import Compare, Net, evaluate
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
    Until,
)

NETS = nets(
    Shape(
        name=("rnd",),
        place_names=("P{i}",),
        transition_names="T{i}",
        places=(1, 3),
        transitions=(1, 4),
        pre=(0, 3),
        post_weights=(1, 2),
        inhibit=(0, 3),
        inhibit_weights=(1, 2),
        inhibit_odds=2,
        read=(0, 0),
    )
)
"""Up to three places, four transitions: weights, inhibitor arcs, sources (so unbounded
places too)."""


def space(net: Net) -> StateSpace:
    ss = explore(compile_net(net), Budget(max_states=40, keep_edges=True))
    assume(ss.complete)
    return ss


def scalar_truth(ss: StateSpace, g: Formula, state: int) -> bool:
    """A state formula in one state, by the scalar reference rule (independent of the
    vectorised evaluation the checker uses)."""
    m = ss.marking(state)
    cn = ss.net
    if isinstance(g, Atom):
        return evaluate(g.pred, m)
    if isinstance(g, Fireable):
        return any(cn.enabled(t, m) for t in g.transitions)
    if isinstance(g, Deadlock):
        return not any(cn.enabled(t, m) for t in range(cn.n_transitions))
    if isinstance(g, Const):
        return g.value
    if isinstance(g, Not):
        return not scalar_truth(ss, g.item, state)
    if isinstance(g, And):
        return all(scalar_truth(ss, h, state) for h in g.items)
    assert isinstance(g, Or)
    return any(scalar_truth(ss, h, state) for h in g.items)


def holds_on_lasso(ss: StateSpace, f: Formula, run: Sequence[int], loop: int) -> bool:
    return lasso_truth(f, len(run), loop, lambda g, i: scalar_truth(ss, g, run[i]))[0]


def graph(ss: StateSpace) -> nx.MultiDiGraph:
    """The reachability graph with the contest's stutter loop on each deadlock."""
    g = nx.MultiDiGraph()
    g.add_nodes_from(range(ss.n_states))
    assert ss.edges is not None
    for s, d, t in zip(*ss.edges, strict=True):
        g.add_edge(int(s), int(d), transition=int(t))
    for d in ss.dead.tolist():
        g.add_edge(int(d), int(d), transition=STUTTER)
    return g


def check_witness(ss: StateSpace, f: Formula, lasso: Lasso, satisfies: bool) -> None:
    """The lasso is a run of the net (stutters only on deadlocks) and decides ``f``."""
    g = graph(ss)
    run = [*lasso.prefix_states, *lasso.cycle_states]
    steps = [*lasso.prefix_transitions, *lasso.cycle_transitions]
    assert run and run[0] == 0 and len(steps) == len(run)
    targets = run[1:] + [lasso.cycle_states[0]]
    for a, t, b in zip(run, steps, targets, strict=True):
        if t == STUTTER:
            assert a == b and a in ss.dead.tolist()
        else:
            assert ss.net.enabled(t, ss.marking(a))
            m = np.array(ss.marking(a)) + ss.net.delta[t]
            assert tuple(int(v) for v in m) == ss.marking(b)
        assert g.has_edge(a, b)
    assert holds_on_lasso(ss, f, run, len(lasso.prefix_states)) == satisfies


def lassos(g: nx.MultiDiGraph, max_len: int) -> list[tuple[list[int], int]]:
    """Every lasso from state 0 with at most ``max_len`` positions: (positions, loop start)."""
    out: list[tuple[list[int], int]] = []

    def extend(run: list[int]) -> None:
        last = run[-1]
        for j, s in enumerate(run):
            if g.has_edge(last, s):
                out.append((list(run), j))
        if len(run) < max_len:
            for nxt in set(g.successors(last)):
                extend([*run, nxt])

    extend([0])
    return out


SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck))


@SETTINGS
@given(st.data())
def test_random_nets_and_formulas(data: st.DataObject) -> None:
    net = data.draw(NETS)
    ss = space(net)
    f = data.draw(formulas(atoms(len(net.places), len(net.transitions)), max_leaves=6))
    r = check_ltl(ss, All(f))
    assert r.status in ("holds", "violated")
    # the same question, asked three other ways
    assert check_ltl(ss, All(Not(Not(f)))).status == r.status
    ex = check_ltl(ss, Exists(Not(f)))
    assert ex.status == ("violated" if r.status == "holds" else "holds")
    truth = {p: state_truth(ss, p) for p in propositions(f)}
    assert check_ltl(ss, f, truth).status == r.status
    # witnesses are runs of the net that decide the formula
    if r.status == "violated":
        assert r.lasso is not None
        check_witness(ss, f, r.lasso, satisfies=False)
    else:  # every run satisfies f, and there is a run: E f holds, with one as witness
        some = check_ltl(ss, Exists(f))
        assert some.status == "holds" and some.lasso is not None
        check_witness(ss, f, some.lasso, satisfies=True)
    # brute force: no short lasso of the graph contradicts the answer
    if ss.n_states <= 8:
        g = graph(ss)
        for run, loop in lassos(g, 5):
            if not holds_on_lasso(ss, f, run, loop):
                assert r.status == "violated", (run, loop)
                break


@SETTINGS
@given(st.data())
def test_globally_is_every_reachable_marking(data: st.DataObject) -> None:
    net = data.draw(NETS)
    ss = space(net)
    p = data.draw(atoms(len(net.places), len(net.transitions)))
    every = all(scalar_truth(ss, p, s) for s in range(ss.n_states))
    assert check_ltl(ss, All(Globally(p))).status == ("holds" if every else "violated")
    some = any(scalar_truth(ss, p, s) for s in range(ss.n_states))
    assert check_ltl(ss, Exists(Finally(p))).status == ("holds" if some else "violated")


@SETTINGS
@given(st.data())
def test_finally_and_infinitely_often_by_graph_search(data: st.DataObject) -> None:
    """``A F p`` fails iff a cycle of not-p states is reachable through not-p states from the
    initial one; ``A G F p`` fails iff a cycle of not-p states is reachable at all."""
    net = data.draw(NETS)
    ss = space(net)
    p = data.draw(atoms(len(net.places), len(net.transitions)))
    g = graph(ss)
    bad = [s for s in range(ss.n_states) if not scalar_truth(ss, p, s)]
    sub = g.subgraph(bad)
    cyclic = {s for c in nx.strongly_connected_components(sub) for s in c if len(c) > 1}
    cyclic |= {s for s in bad if sub.has_edge(s, s)}
    reach_f = nx.descendants(sub, 0) | {0} if 0 in bad else set()
    f_fails = bool(reach_f & cyclic)
    assert check_ltl(ss, All(Finally(p))).status == ("violated" if f_fails else "holds")
    gf_fails = bool((nx.descendants(g, 0) | {0}) & cyclic)
    assert check_ltl(ss, All(Globally(Finally(p)))).status == ("violated" if gf_fails else "holds")


def _chain() -> StateSpace:
    b = NetBuilder("chain")
    b.place("A", 1)
    b.place("B")
    b.place("C")
    b.transition("T1", pre={"A": 1}, post={"B": 1})
    b.transition("T2", pre={"B": 1}, post={"C": 1})
    return explore(compile_net(b.build()), Budget(keep_edges=True))


def test_deadlock_repeats_forever() -> None:
    """The contest's semantics: the dead marking C stutters, so X at the end is the same
    marking, and a deadlocked run satisfies G F of what holds in the deadlock."""
    ss = _chain()
    at_c = Atom(Compare(((2, 1),), ">", 0))
    assert check_ltl(ss, All(Next(Next(Next(at_c))))).status == "holds"
    assert check_ltl(ss, All(Finally(Globally(at_c)))).status == "holds"
    assert check_ltl(ss, All(Globally(Finally(Deadlock())))).status == "holds"
    r = check_ltl(ss, All(Globally(Not(Deadlock()))))
    assert r.status == "violated" and r.lasso is not None
    assert r.lasso == Lasso((0, 1), (0, 1), (2,), (STUTTER,))
    assert [ss.net.labels[t] for t in r.lasso.steps()] == ["T1", "T2"]


def test_until_witness() -> None:
    ss = _chain()
    at_a = Atom(Compare(((0, 1),), ">", 0))
    at_c = Atom(Compare(((2, 1),), ">", 0))
    assert check_ltl(ss, All(Until(Not(at_c), at_c))).status == "holds"
    r = check_ltl(ss, All(Until(at_a, at_c)))
    assert r.status == "violated" and r.lasso is not None
    check_witness(ss, Until(at_a, at_c), r.lasso, satisfies=False)


def test_unknown_when_partial_or_over_budget() -> None:
    b = NetBuilder("grow")
    b.place("A", 1)
    b.transition("T", pre={"A": 1}, post={"A": 2})
    ss = explore(compile_net(b.build()), Budget(max_states=5, keep_edges=True))
    r = check_ltl(ss, All(Finally(Deadlock())))
    assert r.status == "unknown" and r.reason is not None and "partial" in r.reason
    ss = _chain()
    r = check_ltl(ss, All(Finally(Deadlock())), limits=Limits(max_product_states=1))
    assert r.status == "unknown" and r.reason is not None and "budget" in r.reason
    no_edges = explore(ss.net, Budget(keep_edges=False))
    assert check_ltl(no_edges, All(Finally(Deadlock()))).status == "unknown"


def test_quantifier_inside_is_rejected() -> None:
    with pytest.raises(ValueError):
        check_ltl(_chain(), All(Finally(Exists(Globally(Deadlock())))))
