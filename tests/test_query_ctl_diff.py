"""The CTL engine against a deliberately naive checker written here.

Random small nets (weights, inhibitor and read arcs, capacities) and random CTL formulas
(every operator of :mod:`pnl.temporal` under ``A`` and ``E``).  The reference builds the
reachability graph with :mod:`pnl.firing` into networkx and evaluates each operator by its
textbook fixpoint on sets of nodes, over maximal paths (a path ends in a deadlock):
it shares no code with :mod:`pnl.compiler.analysis.ctl`, which reduces everything to ``EX``, ``EU``
and ``EG``.  Every witness the engine gives must replay on the net.
"""

from __future__ import annotations

from collections.abc import Callable

import networkx as nx
from builders import untimed_nets
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pnl.compiler.analysis.query import QueryOptions, check_queries
from pnl.compiler.analysis.verify import replay
from pnl.firing import fire, is_enabled
from pnl.ir import Compare, Net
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
    Query,
    Release,
    Until,
    WeakUntil,
)

N_PLACES = 3
N_TRANS = 3


def nets() -> st.SearchStrategy[Net]:
    """Three places, three transitions: weights, inhibitor and read arcs, capacities (an
    initial marking may exceed one), transitions without inputs."""
    return untimed_nets(
        capacities=True,
        min_places=N_PLACES,
        max_places=N_PLACES,
        min_transitions=N_TRANS,
        max_transitions=N_TRANS,
        capacity_choices=(None, 1, 2, 3),
        sources=True,
        max_post_arcs=2,
        max_post_weight=2,
        max_inhibit_weight=3,
        max_read_weight=2,
    )


def state_atoms() -> st.SearchStrategy[Formula]:
    cmp = st.builds(
        lambda p, op, k: Atom(Compare(((p, 1),), op, k)),
        st.integers(0, N_PLACES - 1),
        st.sampled_from(["<=", ">=", "==", "<", ">", "!="]),
        st.integers(0, 3),
    )
    fireable = st.builds(
        lambda ts: Fireable(tuple(sorted(ts))),
        st.sets(st.integers(0, N_TRANS - 1), min_size=1, max_size=2),
    )
    return st.one_of(cmp, fireable, st.just(Deadlock()), st.builds(Const, st.booleans()))


def ctl(depth: int) -> st.SearchStrategy[Formula]:
    if depth == 0:
        return state_atoms()
    sub = ctl(depth - 1)
    unary = st.sampled_from([Next, Finally, Globally])
    binary = st.sampled_from([Until, Release, WeakUntil])
    quant = st.sampled_from([All, Exists])
    temporal = st.one_of(
        st.builds(lambda q, op, a: q(op(a)), quant, unary, sub),
        st.builds(lambda q, op, a, b: q(op(a, b)), quant, binary, sub, sub),
    )
    return st.one_of(
        temporal,
        temporal,
        st.builds(Not, sub),
        st.builds(lambda a, b: And((a, b)), sub, sub),
        st.builds(lambda a, b: Or((a, b)), sub, sub),
    )


# ---------------------------------------------------------------- the naive reference


def graph(net: Net, limit: int = 400) -> nx.MultiDiGraph | None:
    caps = [p.capacity for p in net.places]
    m0 = tuple(net.initial_marking())
    g = nx.MultiDiGraph()
    g.add_node(m0)
    todo = [m0]
    while todo:
        m = todo.pop()
        for t in net.transitions:
            if is_enabled(t, m, caps):
                m2 = tuple(fire(t, m))
                if m2 not in g:
                    if g.number_of_nodes() >= limit:
                        return None
                    g.add_node(m2)
                    todo.append(m2)
                g.add_edge(m, m2)
    return g


def naive(net: Net, g: nx.MultiDiGraph) -> Callable[[Formula], set[tuple[int, ...]]]:
    nodes = set(g.nodes)
    caps = [p.capacity for p in net.places]
    dead = {s for s in nodes if g.out_degree(s) == 0}

    def ex(z: set[tuple[int, ...]]) -> set[tuple[int, ...]]:
        return {s for s in nodes if any(d in z for d in g.successors(s))}

    def ax(z: set[tuple[int, ...]]) -> set[tuple[int, ...]]:
        return {s for s in nodes if all(d in z for d in g.successors(s))}

    def lfp(step: Callable[[set[tuple[int, ...]]], set[tuple[int, ...]]]) -> set:  # type: ignore[type-arg]
        z: set[tuple[int, ...]] = set()
        while (nz := step(z)) != z:
            z = nz
        return z

    def gfp(step: Callable[[set[tuple[int, ...]]], set[tuple[int, ...]]]) -> set:  # type: ignore[type-arg]
        z = set(nodes)
        while (nz := step(z)) != z:
            z = nz
        return z

    def sat(f: Formula) -> set[tuple[int, ...]]:
        if isinstance(f, Atom):
            c = f.pred
            assert isinstance(c, Compare)
            ops = {
                "<=": int.__le__,
                ">=": int.__ge__,
                "==": int.__eq__,
                "<": int.__lt__,
                ">": int.__gt__,
                "!=": int.__ne__,
            }
            return {s for s in nodes if ops[c.op](sum(k * s[p] for p, k in c.terms), c.const)}
        if isinstance(f, Fireable):
            return {
                s
                for s in nodes
                if any(is_enabled(net.transitions[t], s, caps) for t in f.transitions)
            }
        if isinstance(f, Deadlock):
            return set(dead)
        if isinstance(f, Const):
            return set(nodes) if f.value else set()
        if isinstance(f, Not):
            return nodes - sat(f.item)
        if isinstance(f, And):
            return sat(f.items[0]) & sat(f.items[1])
        if isinstance(f, Or):
            return sat(f.items[0]) | sat(f.items[1])
        assert isinstance(f, All | Exists)
        e = isinstance(f, Exists)
        path = f.path
        if isinstance(path, Next):
            p = sat(path.item)
            return ex(p) if e else ax(p)
        if isinstance(path, Finally):
            p = sat(path.item)
            if e:
                return lfp(lambda z: p | ex(z))
            return lfp(lambda z: p | (ax(z) - dead))
        if isinstance(path, Globally):
            p = sat(path.item)
            if e:
                return gfp(lambda z: p & (dead | ex(z)))
            return gfp(lambda z: p & ax(z))
        a, b = sat(path.left), sat(path.right)  # type: ignore[union-attr]
        if isinstance(path, Until):
            if e:
                return lfp(lambda z: b | (a & ex(z)))
            return lfp(lambda z: b | (a & (ax(z) - dead)))
        if isinstance(path, Release):  # b until and including a and b; or b forever
            if e:
                return gfp(lambda z: b & (a | dead | ex(z)))
            return gfp(lambda z: b & (a | ax(z)))
        assert isinstance(path, WeakUntil)
        if e:
            return gfp(lambda z: b | (a & (dead | ex(z))))
        return gfp(lambda z: b | (a & ax(z)))

    return sat


@settings(
    max_examples=250,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
@given(nets(), st.lists(ctl(2), min_size=1, max_size=4))
def test_engine_agrees_with_naive_fixpoints(net: Net, formulas: list[Formula]) -> None:
    g = graph(net)
    if g is None:
        return  # too many states for the reference (unbounded or large)
    sat = naive(net, g)
    m0 = tuple(net.initial_marking())
    queries = [Query(f"q{i}", f, "ctl") for i, f in enumerate(formulas)]
    results = check_queries(net, queries, QueryOptions(max_states=10_000))
    for f, r in zip(formulas, results, strict=True):
        expected = m0 in sat(f)
        assert r.status == ("holds" if expected else "violated"), (f, r)
        if r.witness is not None:
            replay(net, r.witness)  # raises if a step is not enabled
