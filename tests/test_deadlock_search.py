"""Both reductions together (``pnl.compiler.analysis.deadlock_search``): a reachable deadlock is
found iff the plain search on ``pnl.firing`` finds one, and its witness, lifted back from
the structurally reduced net, replays on the original net to a dead marking."""

from __future__ import annotations

from builders import reference_space, untimed_nets
from hypothesis import HealthCheck, given, settings

from pnl.compiler.analysis.deadlock_search import find_deadlock
from pnl.compiler.analysis.statespace import Budget, compile_net
from pnl.compiler.analysis.verify import replay
from pnl.firing import capacities, is_enabled
from pnl.ir import Net


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(untimed_nets(capacities=True, max_places=5, max_transitions=6))
def test_deadlocks_found_iff_reachable(net: Net) -> None:
    space = reference_space(net, 5_000)
    if space is None:
        return  # too large (or unbounded) for the reference
    markings, _, n_dead = space
    found = find_deadlock(net, compile_net(net), Budget(max_states=20_000), structural=True)
    assert found.complete
    assert found.found == (n_dead > 0)
    if found.found:
        assert found.steps is not None
        end = replay(net, [net.transitions[t].name for t in found.steps])[-1]
        caps = capacities(net)
        assert end in markings
        assert not any(is_enabled(t, end, caps) for t in net.transitions)
