"""The LTL to Büchi translation (:mod:`pnl.compiler.analysis.buchi`): sizes, and languages against a
direct evaluation of the formula on random lasso words."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from ltl_words import formulas, lasso_truth, prop

from pnl.compiler.analysis.buchi import Buchi, TooLarge, propositions, translate
from pnl.compiler.analysis.ltl import Graph, check_graph
from pnl.temporal import (
    TRUE,
    All,
    And,
    Atom,
    Const,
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
)

P, Q = prop(0), prop(1)


@pytest.mark.parametrize(
    ("formula", "states", "sets"),
    [
        (Globally(P), 1, 0),  # one state reading p forever
        (Const(True), 1, 0),
        (Const(False), 0, 0),
        (Finally(P), 3, 1),  # wait (not yet p), p now, then anything
        (Until(P, Q), 3, 1),
        (Next(P), 3, 0),  # anything, then p, then anything
        (Globally(Finally(P)), 2, 1),  # p now / not p now, infinitely often p
        (Finally(Globally(P)), 2, 1),  # wait, then p forever
        (Release(P, Q), 3, 0),  # q until p and q, or q forever
        (WeakUntil(P, Q), 3, 0),
        (Globally(Or((Not(P), Finally(Q)))), 3, 1),
    ],
)
def test_known_sizes(formula: Formula, states: int, sets: int) -> None:
    a = translate(formula)
    assert (a.n_states, len(a.accepting)) == (states, sets)


def test_propositions_share_negations() -> None:
    f = Until(Not(P), And((P, Q)))
    assert propositions(f) == (P, And((P, Q)))
    assert len(translate(f).props) == 2
    assert len(translate(Not(Globally(Not(P)))).props) == 1


def test_too_large() -> None:
    f: Formula = P
    for i in range(2, 12):
        f = Until(f, Finally(And((prop(i), Next(f)))))
    with pytest.raises(TooLarge):
        translate(f, max_states=50)


def test_quantifier_rejected() -> None:
    with pytest.raises(ValueError):
        translate(Globally(All(Finally(P))))


def _value(f: Formula, valuation: tuple[bool, ...]) -> bool:
    """A state formula over ``prop(i)`` atoms, evaluated on a valuation."""
    if isinstance(f, Atom):
        return valuation[f.pred.terms[0][0]]  # type: ignore[union-attr]
    if isinstance(f, Const):
        return f.value
    if isinstance(f, Not):
        return not _value(f.item, valuation)
    if isinstance(f, And):
        return all(_value(g, valuation) for g in f.items)
    assert isinstance(f, Or)
    return any(_value(g, valuation) for g in f.items)


def accepts(a: Buchi, word: list[tuple[bool, ...]], loop: int) -> bool:
    """Does ``a`` accept the lasso word?  A product in networkx, accepting SCC search."""
    n = len(word)
    truth = [[_value(p, v) for p in a.props] for v in word]
    g = nx.DiGraph()
    start = [(0, q) for q in a.initial if a.reads(q, truth[0])]
    for i in range(n):
        j = i + 1 if i + 1 < n else loop
        for q in range(a.n_states):
            if a.reads(q, truth[i]):
                g.add_node((i, q))
                for r in a.succ[q]:
                    if a.reads(r, truth[j]):
                        g.add_edge((i, q), (j, r))
    live = set()
    for s in start:
        live |= {s} | nx.descendants(g, s)
    for comp in nx.strongly_connected_components(g.subgraph(live)):
        c = next(iter(comp))
        if len(comp) == 1 and not g.has_edge(c, c):
            continue
        qs = {q for _, q in comp}
        if all(qs & acc for acc in a.accepting):
            return True
    return False


PROPS = st.sampled_from([prop(0), prop(1), prop(2)])
WORDS = st.tuples(
    st.lists(st.tuples(st.booleans(), st.booleans(), st.booleans()), min_size=1, max_size=6),
    st.integers(0, 5),
)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(formulas(PROPS), WORDS)
def test_language_matches_lasso_evaluation(
    f: Formula, lw: tuple[list[tuple[bool, ...]], int]
) -> None:
    word, loop = lw
    loop = loop % len(word)
    n = len(word)

    def state(g: Formula, i: int) -> bool:
        return _value(g, word[i])

    expected = lasso_truth(f, n, loop, state)[0]
    assert accepts(translate(f), word, loop) == expected
    assert accepts(translate(Not(f)), word, loop) == (not expected)
    # the whole checker on the word as a one-path graph: A f holds iff the word satisfies f
    src = np.arange(n, dtype=np.int32)
    dst = np.array([*range(1, n), loop], dtype=np.int32)
    graph = Graph(n, src, dst, src.copy(), np.zeros(0, dtype=np.int64))
    truth = {g: np.array([state(g, i) for i in range(n)]) for g in propositions(f)}
    universal = check_graph(graph, All(f), truth)
    existential = check_graph(graph, Exists(f), truth)
    assert universal.status == ("holds" if expected else "violated")
    assert existential.status == ("holds" if expected else "violated")
    if not expected:
        lasso = universal.lasso
        assert lasso is not None
        # the witness is the word itself: the same positions, in order
        run = [*lasso.prefix_states, *lasso.cycle_states]
        assert run[0] == 0 and all(dst[a] == b for a, b in zip(run, run[1:], strict=False))


def test_true_holds_everywhere() -> None:
    graph = Graph(
        1, np.zeros(0, np.int32), np.zeros(0, np.int32), np.zeros(0, np.int32), np.array([0])
    )
    assert check_graph(graph, All(TRUE)).status == "holds"
    r = check_graph(graph, All(Not(TRUE)))
    assert r.status == "violated" and r.lasso is not None
    assert (r.lasso.prefix_states, r.lasso.cycle_states, r.lasso.cycle_transitions) == (
        (),
        (0,),
        (-1,),
    )


def test_the_numbering_does_not_depend_on_the_hash_seed() -> None:
    """The automaton (so an LTL witness) is the same in every process, whatever
    ``PYTHONHASHSEED`` randomises set order with."""
    import os
    import subprocess
    import sys

    code = (
        "from pnl.compiler.analysis.buchi import translate\n"
        "from pnl.ir import Compare\n"
        "from pnl.temporal import And, Atom, Finally, Globally, Next, Not, Or, Until\n"
        "a, b, c = (Atom(Compare(((i, 1),), '>=', 1)) for i in range(3))\n"
        "f = Globally(Or((Not(a), Finally(And((b, Next(Until(c, a))))))))\n"
        "print(repr(translate(f)))\n"
    )
    outs = set()
    for seed in ("1", "2", "3"):
        env = {**os.environ, "PYTHONHASHSEED": seed}
        run = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
        assert run.returncode == 0, run.stderr
        outs.add(run.stdout)
    assert len(outs) == 1
