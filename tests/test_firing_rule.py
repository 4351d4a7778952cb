"""The derived firing rule (``pnl.firing.rules``) against its definition (``is_enabled``,
``fire``), and the engines that consume it: the explorer's compiled net, the runtime's
kernels and coverability agree with ``pnl.firing`` marking by marking."""

from __future__ import annotations

from builders import reference_space, untimed_nets
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pnl.compiler.analysis.coverability import coverability
from pnl.compiler.analysis.statespace import compile_net
from pnl.firing import capacities, fire, is_enabled, rule, rules, zero_time
from pnl.ir import IMMEDIATE, Net, Timing, TimingKind
from pnl.runtime.kernels import Kernels

SETTINGS = settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _markings(net: Net) -> st.SearchStrategy[tuple[int, ...]]:
    return st.tuples(*(st.integers(0, 5) for _ in net.places))


@SETTINGS
@given(st.data())
def test_the_rule_is_the_definition(data: st.DataObject) -> None:
    net = data.draw(untimed_nets(capacities=True, max_places=4))
    caps = capacities(net)
    m = data.draw(_markings(net))
    pending = data.draw(_markings(net))
    for t, r, free in zip(net.transitions, rules(net), rules(net, range(99)), strict=True):
        assert r.enabled(m) == is_enabled(t, m, caps)
        assert r.enabled(m, pending) == is_enabled(t, m, caps, pending)
        assert free.enabled(m) == is_enabled(t, m) and not free.room
        after = list(m)
        for p, d in r.change:
            after[p] += d
        assert tuple(after) == fire(t, m)
        assert all(d != 0 for _, d in r.change)


def test_zero_time() -> None:
    assert zero_time(IMMEDIATE) and zero_time(Timing(TimingKind.FIXED, delay=0))
    assert not zero_time(Timing(TimingKind.FIXED, delay=1))
    assert not zero_time(Timing(TimingKind.EXPONENTIAL, delay=0, mean=1.0))
    assert not zero_time(Timing(TimingKind.UNIFORM, low=0, high=2))


@SETTINGS
@given(st.data())
def test_the_explorer_compiles_the_rule(data: st.DataObject) -> None:
    net = data.draw(untimed_nets(capacities=True, max_places=4))
    cn = compile_net(net)
    caps = capacities(net)
    m = data.draw(_markings(net))
    for t in net.transitions:
        i = t.index
        enabled = (
            all(m[p] >= w for p, w in zip(cn.need_idx[i], cn.need_val[i], strict=True))
            and all(m[p] < w for p, w in zip(cn.inh_idx[i], cn.inh_val[i], strict=True))
            and all(m[p] <= w for p, w in zip(cn.cap_idx[i], cn.cap_val[i], strict=True))
        )
        assert enabled == is_enabled(t, m, caps)
        assert tuple(int(v) for v in cn.delta[i]) == tuple(
            a - b for a, b in zip(fire(t, m), m, strict=True)
        )


@SETTINGS
@given(st.data())
def test_the_kernels_follow_the_rule(data: st.DataObject) -> None:
    net = data.draw(untimed_nets(capacities=True, max_places=4))
    caps = capacities(net)
    k = Kernels(net)
    m = net.initial_marking()
    for _ in range(data.draw(st.integers(0, 8))):
        assert k.en == [is_enabled(t, m, caps) for t in net.transitions]
        assert k.cands == [t.index for t in net.transitions if k.en[t.index]]
        if not k.cands:
            break
        ti = data.draw(st.sampled_from(k.cands))
        k.fire[ti]()
        m = fire(net.transitions[ti], m)
        assert tuple(k.m) == m


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(untimed_nets(capacities=True, max_places=3, max_transitions=4))
def test_coverability_without_a_pump_is_the_reachability_set(net: Net) -> None:
    r = coverability(net, max_nodes=400, timeout=30)
    space = reference_space(net, 400)
    if not r.complete or r.unbounded:
        return
    assert space is not None  # bounded: the plain search ends
    markings, _, _ = space
    assert r.nodes == len(markings)  # no omega: the nodes are the reachable markings
    for p in range(len(net.places)):
        assert r.bounds[p] == max(m[p] for m in markings)


def test_uncapped_transitions_skip_only_the_capacity_check() -> None:
    from pnl.build import NetBuilder

    b = NetBuilder("n")
    b.place("A", 1)
    b.place("B", 1, capacity=1)
    b.transition("T", pre={"A": 1}, post={"B": 1}, inhibit={"B": 3})
    net = b.build()
    capped, free = rules(net)[0], rules(net, {0})[0]
    assert capped.room == ((1, 0),) and not capped.enabled((1, 1))
    assert free.room == () and free.enabled((1, 1)) and free.inhibit == ((1, 3),)
    assert rule(net.transitions[0], capacities(net)) == capped
