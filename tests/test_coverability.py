"""Coverability (``pnl.compiler.analysis.coverability``) against the firing rule of ``pnl.firing``.

* Without inhibitor arcs and capacities it is Karp-Miller, exact: on a net whose plain
  breadth-first search ends, it reports no unbounded place and the bound of every place is
  the maximum over the reachable markings; where it reports unbounded places, the search
  never ends.
* With inhibitor arcs and capacities it only proves: every pump it gives is replayed with
  ``pnl.firing``: its prefix fires, then its cycle fires again and again, every time
  raising the places it names and lowering none.
"""

from __future__ import annotations

from builders import reference_space, untimed_nets
from hypothesis import HealthCheck, given, settings

from pnl.compiler.analysis.coverability import coverability
from pnl.firing import capacities, fire, is_enabled
from pnl.ir import Marking, Net

LIMIT = 3_000


def _fire_all(net: Net, m: Marking, steps: list[int]) -> Marking:
    caps = capacities(net)
    for i in steps:
        t = net.transitions[i]
        assert is_enabled(t, m, caps), f"{t.name} is not enabled at {m}"
        m = fire(t, m)
    return m


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(untimed_nets(inhibitors=False, max_places=4, max_transitions=4))
def test_karp_miller_is_exact_without_inhibitors(net: Net) -> None:
    r = coverability(net, max_nodes=20_000, timeout=30)
    assert r.complete
    space = reference_space(net, LIMIT)
    if r.unbounded:
        assert space is None  # unbounded places: the plain search cannot end
    elif space is not None:
        markings, _, _ = space
        for p in range(len(net.places)):
            assert r.bounds[p] == max(m[p] for m in markings), net.places[p].name


@settings(max_examples=500, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(untimed_nets(capacities=True, max_places=3, max_transitions=4))
def test_every_pump_replays_on_the_firing_rule(net: Net) -> None:
    r = coverability(net, max_nodes=300, timeout=30)
    if r.pump is None:
        if r.complete:  # no pump and a complete search: bounded, and the bounds hold
            space = reference_space(net, 300)
            if space is not None:
                for m in space[0]:
                    assert all(m[p] <= r.bounds[p] for p in r.bounds)
        return
    m = _fire_all(net, net.initial_marking(), r.pump.prefix)
    for _ in range(6):  # inhibitor weights reach 4: a raised inhibitor place shows by then
        m2 = _fire_all(net, m, r.pump.cycle)
        assert all(b >= a for a, b in zip(m, m2, strict=True))
        assert all(m2[p] > m[p] for p in r.pump.places)
        m = m2
