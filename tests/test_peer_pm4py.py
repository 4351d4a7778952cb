"""Differential test against a peer: pm4py's reachability graph (test-only dependency).

Random small inhibitor-free nets (weights up to 3, some with deadlocks, some unbounded).  For
the bounded ones the number of reachable markings, of edges and the deadlock verdict must
agree with pm4py; for the unbounded ones (pm4py must not be run on them) pnlc's pumping
witness must replay under the reference firing rule and strictly increase its places.
"""

from __future__ import annotations

import functools
import random

import pytest

from pnl.build import NetBuilder
from pnl.compiler.analysis.verify import Options, Report, replay, verify
from pnl.ir import Net

pm4py = pytest.importorskip("pm4py")


def random_net(seed: int) -> Net:
    rng = random.Random(seed)
    n_p, n_t = rng.randint(2, 6), rng.randint(1, 6)
    b = NetBuilder(f"r{seed}")
    for p in range(n_p):
        b.place(f"p{p}", rng.choice([0, 0, 1, 1, 2]))
    for t in range(n_t):
        pre = {f"p{p}": rng.randint(1, 3) for p in rng.sample(range(n_p), rng.randint(0, 2))}
        post = {f"p{p}": rng.randint(1, 3) for p in rng.sample(range(n_p), rng.randint(0, 2))}
        if not pre:
            pre = {f"p{rng.randrange(n_p)}": 1}
        b.transition(f"t{t}", pre=pre, post=post)
    return b.build()


def pm4py_graph(net: Net) -> tuple[int, int, bool]:
    from pm4py.objects.petri_net.obj import Marking, PetriNet
    from pm4py.objects.petri_net.utils import petri_utils
    from pm4py.objects.petri_net.utils.reachability_graph import construct_reachability_graph

    pn = PetriNet(net.name)
    places = [PetriNet.Place(p.name) for p in net.places]
    for p in places:
        pn.places.add(p)
    for t in net.transitions:
        tr = PetriNet.Transition(t.name, t.name)
        pn.transitions.add(tr)
        for p, w in t.pre:
            petri_utils.add_arc_from_to(places[p], tr, pn, weight=w)
        for p, w in t.post:
            petri_utils.add_arc_from_to(tr, places[p], pn, weight=w)
    m0 = Marking({places[p.index]: p.initial for p in net.places if p.initial})
    ts = construct_reachability_graph(pn, m0)
    dead = any(not s.outgoing for s in ts.states)
    return len(ts.states), len(ts.transitions), dead


SEEDS = list(range(60))


@functools.cache
def _report(seed: int) -> Report:
    return verify(random_net(seed), Options(max_states=3000, coverability_nodes=3000))


@pytest.mark.slow
@pytest.mark.parametrize("seed", SEEDS)
def test_random_net_agrees_with_pm4py(seed: int) -> None:
    net = random_net(seed)
    r = _report(seed)
    if r.bounded.status == "violated":
        pump = r.bounded.extra["pump"]
        a = replay(net, pump["prefix"])[-1]
        b = replay(net, pump["prefix"] + pump["cycle"])[-1]
        c = replay(net, pump["prefix"] + pump["cycle"] * 2)[-1]
        assert all(x <= y <= z for x, y, z in zip(a, b, c, strict=True))
        assert any(x < y < z for x, y, z in zip(a, b, c, strict=True))
        return
    assert r.space.complete, r.space.reason
    states, edges, dead = pm4py_graph(net)
    assert r.states == states
    assert r.edges == edges
    assert (r.deadlock_free.status == "violated") == dead


def test_the_sample_has_every_kind() -> None:
    kinds = set()
    for seed in SEEDS:
        r = _report(seed)
        kinds.add((r.bounded.status, r.deadlock_free.status))
    statuses_b = {k[0] for k in kinds}
    statuses_d = {k[1] for k in kinds}
    assert {"holds", "violated"} <= statuses_b
    assert {"holds", "violated"} <= statuses_d
