"""The explorer on nets without P-invariant bounds: fields that widen, thin BFS layers.

The thin step (:mod:`pnl.compiler.analysis.thin`) must give the vector step's state space state for
state; both must agree with a plain breadth-first search on :mod:`pnl.firing` (the first
markings in BFS order under a state budget, the whole space of bounded nets that no
P-invariant bounds), and find the same dead markings.
"""

from __future__ import annotations

import numpy as np
import pytest
from builders import reference_space
from builders import untimed_nets as nets
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pnl.build import NetBuilder
from pnl.compiler.analysis.statespace import (
    Budget,
    StateSpace,
    VectorExplorer,
    compile_net,
    explore,
)
from pnl.compiler.analysis.verify import Options, replay, verify
from pnl.firing import capacities, fire, is_enabled
from pnl.ir import Net

Marking = tuple[int, ...]


def bfs_layers(net: Net, max_states: int) -> tuple[dict[Marking, int], set[Marking]]:
    """Plain BFS on pnl.firing, whole layers until ``max_states`` markings are passed:
    (distance of every marking found, dead markings among those expanded)."""
    caps = capacities(net)
    m0 = net.initial_marking()
    dist = {m0: 0}
    layer = [m0]
    dead: set[Marking] = set()
    while layer and len(dist) <= max_states:
        nxt: list[Marking] = []
        for m in layer:
            enabled = [t for t in net.transitions if is_enabled(t, m, caps)]
            if not enabled:
                dead.add(m)
            for t in enabled:
                m2 = fire(t, m)
                if m2 not in dist:
                    dist[m2] = dist[m] + 1
                    nxt.append(m2)
        layer = nxt
    return dist, dead


def same_space(a: StateSpace, b: StateSpace) -> None:
    """State for state, link for link, edge for edge."""
    assert a.n_states == b.n_states and a.n_edges == b.n_edges
    assert a.complete == b.complete and a.reason == b.reason
    assert a.explored == b.explored and a.depth == b.depth
    assert np.array_equal(a.markings, b.markings)
    assert np.array_equal(a.parent, b.parent) and np.array_equal(a.via, b.via)
    assert np.array_equal(a.dead, b.dead) and np.array_equal(a.stuck, b.stuck)
    assert (a.edges is None) == (b.edges is None)
    if a.edges is not None and b.edges is not None:
        for x, y in zip(a.edges, b.edges, strict=True):
            assert np.array_equal(x, y)


def check_against_bfs(net: Net, ss: StateSpace, max_states: int) -> None:
    dist, dead = bfs_layers(net, max_states)
    found = {ss.marking(i): i for i in range(ss.n_states)}
    assert len(found) == ss.n_states == min(max_states, len(dist))
    depth = max(len(ss.path(i)) for i in range(ss.n_states))
    for m, i in found.items():  # every stored marking at its BFS distance...
        assert dist[m] == len(ss.path(i))
        assert replay(net, [ss.net.labels[t] for t in ss.path(i)])[-1] == m
    # ... and the first markings in BFS order: every layer before the last one is whole
    assert {m for m, d in dist.items() if d < depth} <= set(found)
    explored = {ss.marking(i) for i in range(ss.explored)}
    assert {ss.marking(int(i)) for i in ss.dead} == dead & explored


# (chunk, thin_rows, loop_max_transitions, thin_after): small chunks interleave the two
# steps; with loop_max_transitions=0 the candidates come marking-major; thin_after > 0
# switches to the thin step mid-exploration
SETTINGS = [(16384, 48, 40, 0), (3, 2, 40, 0), (16384, 48, 0, 0), (5, 3, 0, 0), (3, 2, 40, 7)]
PAIRS = [
    (
        VectorExplorer(c, thin_rows=0, loop_max_transitions=lp),
        VectorExplorer(c, 0x5EED, lp, r, thin_after=after),
    )
    for c, r, lp, after in SETTINGS
]


def explore_all(net: Net, budget: Budget) -> list[StateSpace]:
    """The space from every explorer; each thin one state for state as its vector twin."""
    cn = compile_net(net)  # no bounds: every field starts at 2 bits and widens
    out = []
    for vector, thin in PAIRS:
        a, b = vector.explore(cn, budget), thin.explore(cn, budget)
        same_space(a, b)
        out += [a, b]
    return out


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(nets(), st.integers(1, 400), st.booleans())
def test_budgeted_spaces_are_the_first_markings_in_bfs_order(
    net: Net, max_states: int, keep: bool
) -> None:
    for ss in explore_all(net, Budget(max_states=max_states, keep_edges=keep)):
        check_against_bfs(net, ss, max_states)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(nets(capacities=True, max_places=5))
def test_bounded_nets_without_invariant_bounds_are_explored_whole(net: Net) -> None:
    got = reference_space(net, 3000)
    if got is None:
        return  # unbounded or too big for a quick test: the budgeted test covers it
    ref, edges, dead = got
    for ss in explore_all(net, Budget()):
        assert ss.complete
        assert {ss.marking(i) for i in range(ss.n_states)} == ref
        assert ss.n_edges == edges and ss.dead.size == dead


def grow_net(step: int, stop: int | None = None) -> Net:
    """A thin unbounded net: B grows by ``step`` per firing of ``grow`` (up to ``stop``),
    C and D swap a token beside it while A is marked; ``halt`` takes A when B is large: a
    deadlock."""
    b = NetBuilder("grow")
    b.place("A", 1)
    b.place("B")
    b.place("C", 1)
    b.place("D")
    inh = {"B": stop} if stop is not None else {}
    b.transition("grow", pre={"A": 1}, post={"A": 1, "B": step}, inhibit=inh)
    b.transition("swap", pre={"C": 1}, post={"D": 1}, read={"A": 1})
    b.transition("back", pre={"D": 1}, post={"C": 1}, read={"A": 1})
    b.transition("halt", pre={"A": 1, "B": 40 * step})
    return b.build()


@pytest.mark.parametrize("step", [1, 3, 1000, 2**40])
def test_a_field_widens_mid_exploration_on_the_thin_step(step: int) -> None:
    net = grow_net(step)
    cn = compile_net(net)
    budget = Budget(max_states=300)
    ss = VectorExplorer(thin_after=0).explore(cn, budget)
    same_space(VectorExplorer(thin_rows=0).explore(cn, budget), ss)
    check_against_bfs(net, ss, 300)
    top = int(ss.column(1).max())
    assert top >= 40 * step  # B started with a 2-bit field
    assert ss.layout is not None and ss.layout.mask[1] >= top
    assert ss.dead.size > 0  # halt reached B = 40 * step and stopped everything


def test_bounded_thin_net_is_complete_and_exact() -> None:
    net = grow_net(7, stop=7 * 500)
    got = reference_space(net)
    assert got is not None
    ref, edges, dead = got
    ss = explore(compile_net(net))
    assert ss.complete and {ss.marking(i) for i in range(ss.n_states)} == ref
    assert ss.n_edges == edges and ss.dead.size == dead
    assert ss.edges is not None and ss.edges[0].size == edges


def test_markings_of_many_words_on_the_thin_step() -> None:
    """Fields of 40 growing places take several words: hashed keys, checked on every hit."""
    b = NetBuilder("wide")
    b.place("A", 1)
    for i in range(40):
        b.place(f"B{i}")
    b.transition("grow", pre={"A": 1}, post={"A": 1, **{f"B{i}": 1 + i for i in range(40)}})
    b.transition("halt", pre={"A": 1, "B0": 30})
    b.transition("loop", pre={"B1": 2}, post={"B1": 1})
    net = b.build()
    cn = compile_net(net)
    ss = VectorExplorer(thin_after=0).explore(cn, Budget(max_states=600))
    assert ss.layout is not None and ss.layout.words > 1
    same_space(VectorExplorer(thin_rows=0).explore(cn, Budget(max_states=600)), ss)
    check_against_bfs(net, ss, 600)


def test_verdicts_on_a_thin_unbounded_net() -> None:
    """A deadlock deep in a thin unbounded net is found, with a witness that replays."""
    net = grow_net(1)
    r = verify(net, Options(max_states=5000))
    assert r.bounded.status == "violated"
    assert r.deadlock_free.status == "violated"
    trace = replay(net, r.deadlock_free.witness)
    assert not any(is_enabled(t, trace[-1], capacities(net)) for t in net.transitions)


def test_the_dict_level_moves_to_the_sorted_levels_when_full(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """A small ``FRESH_MAX`` forces the moves between the index levels on every path (and a
    small ``LINKS_MAX`` the hand-over of the BFS links)."""
    from pnl.compiler.analysis import statespace, thin

    monkeypatch.setattr(statespace._Index, "FRESH_MAX", 8)
    monkeypatch.setattr(thin.ThinStep, "LINKS_MAX", 5)
    net = grow_net(3)
    cn = compile_net(net)
    for chunk, rows in ((16384, 48), (3, 2)):
        budget = Budget(max_states=500)
        a = VectorExplorer(chunk, thin_rows=0).explore(cn, budget)
        b = VectorExplorer(chunk, thin_rows=rows, thin_after=0).explore(cn, budget)
        same_space(a, b)
        check_against_bfs(net, b, 500)


def test_edges_beyond_their_budget_are_dropped_on_the_thin_step() -> None:
    net = grow_net(1, stop=400)
    cn = compile_net(net)
    for keep in (10, 100_000):
        budget = Budget(max_stored_edges=keep)
        a = VectorExplorer(thin_rows=0).explore(cn, budget)
        b = VectorExplorer(thin_after=0).explore(cn, budget)
        same_space(a, b)
        assert b.complete and (b.edges is None) == (keep == 10)


@pytest.mark.parametrize("thin_rows", [0, 48])
def test_a_field_beyond_62_bits_is_refused_not_wrapped(thin_rows: int) -> None:
    b = NetBuilder("huge")
    b.place("A", 1)
    b.place("B")
    b.transition("grow", pre={"A": 1}, post={"A": 1, "B": 2**60})
    cn = compile_net(b.build())
    with pytest.raises(OverflowError, match="tokens in place 1"):
        VectorExplorer(thin_rows=thin_rows, thin_after=0).explore(cn, Budget(max_states=100))


def test_nets_without_transitions_or_with_one_place() -> None:
    b = NetBuilder("still")
    b.place("A", 3)
    ss = VectorExplorer(thin_after=0).explore(compile_net(b.build()), Budget())
    assert ss.complete and ss.n_states == 1 and ss.dead.tolist() == [0]
    b = NetBuilder("one")
    b.place("A", 1)
    b.transition("T", pre={"A": 1}, post={"A": 2})
    net = b.build()
    ss = VectorExplorer(thin_after=0).explore(compile_net(net), Budget(max_states=50))
    assert [ss.marking(i) for i in range(ss.n_states)] == [(k,) for k in range(1, 51)]


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(nets(), st.integers(0, 3), st.integers(1, 3))
def test_the_stop_condition_stops_at_a_nearest_marking_on_both_steps(
    net: Net, place: int, k: int
) -> None:
    p = place % len(net.places)
    dist, _ = bfs_layers(net, 400)
    sat = [d for m, d in dist.items() if m[p] >= k]

    def stop(rows: np.ndarray, first: int) -> np.ndarray:
        return np.asarray(rows[:, p] >= k)

    for ss in explore_all(net, Budget(max_states=400, stop=stop)):
        if ss.hit is None:  # nothing within the budget satisfies the condition
            assert not sat or len(dist) > 400 and not ss.complete
            continue
        assert ss.marking(ss.hit)[p] >= k
        assert len(ss.path(ss.hit)) == min(sat)
        assert not ss.complete and ss.reason and "stop condition" in ss.reason
