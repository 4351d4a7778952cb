"""Differential test against a peer: pm4py's reachability graph (test-only dependency).

Random small inhibitor-free nets (weights up to 3, some with deadlocks, some unbounded).  For
the bounded ones the number of reachable markings, of edges and the deadlock verdict must
agree with pm4py; for the unbounded ones (pm4py must not be run on them) pnlc's pumping
witness must replay under the reference firing rule and strictly increase its places.
"""

from __future__ import annotations

import functools

import pytest
from builders import pm4py_net, seeded_net, untimed

from pnl.compiler.analysis.verify import Options, Report, replay, verify
from pnl.ir import Net

pm4py = pytest.importorskip("pm4py")


SHAPE = untimed(
    max_places=6,
    max_transitions=6,
    inhibitors=False,
    reads=False,
    sources=True,
    source_fallback=True,
    max_post_arcs=2,
    initial=(0, 0, 1, 1, 2),
    pre_weights=(1, 2, 3),
)
"""Two to six places, one to six transitions, every one with an input: weights up to 3, no
inhibitor or read arc, no capacity."""


def random_net(seed: int) -> Net:
    return seeded_net(seed, SHAPE, f"r{seed}")


def pm4py_graph(net: Net) -> tuple[int, int, bool]:
    from pm4py.objects.petri_net.utils.reachability_graph import construct_reachability_graph

    ts = construct_reachability_graph(*pm4py_net(net))
    dead = any(not s.outgoing for s in ts.states)
    return len(ts.states), len(ts.transitions), dead


SEEDS = list(range(120))  # two of them deadlock-free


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
