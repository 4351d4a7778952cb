"""Inductive invariants (pnl.compiler.analysis.inductive) bound places soundly: on random
nets with weights, inhibitor and read arcs and capacities every bound they give is at least
the place's maximum over the complete reachability set of pnl.firing, a place the net pumps
gets none, and the robot models' places that the state equation leaves open are bounded."""

from __future__ import annotations

import math

from builders import reference_space, untimed_nets
from hypothesis import given, settings
from hypothesis import strategies as st

from pnl import load
from pnl.build import NetBuilder
from pnl.compiler.analysis.inductive import inductive_bounds
from pnl.compiler.analysis.statespace import compile_net
from pnl.ir import Net


def _rebuilt(net: Net, inhibitors: bool = True) -> NetBuilder:
    """A builder holding ``net``'s places and transitions (without its inhibitor arcs if
    asked), to add to."""
    b = NetBuilder(net.name)
    names = net.place_names
    for p in net.places:
        b.place(p.name, p.initial, capacity=p.capacity)
    for t in net.transitions:
        b.transition(
            t.name,
            pre={names[q]: w for q, w in t.pre},
            post={names[q]: w for q, w in t.post},
            inhibit={names[q]: w for q, w in t.inhibit} if inhibitors else {},
            read={names[q]: w for q, w in t.read},
        )
    return b


def _check(net: Net) -> int:
    got = reference_space(net, limit=20_000)
    if got is None:
        return 0
    markings = got[0]
    bounds = inductive_bounds(compile_net(net), range(len(net.places)), time_limit=10.0)
    for p, b in bounds.items():
        top = max(m[p] for m in markings)
        assert top <= b, (net.place_names[p], top, b)
    return len(bounds)


@settings(max_examples=300, deadline=None)
@given(untimed_nets(capacities=True, max_places=5, max_transitions=5))
def test_bounds_cover_every_reachable_marking(net: Net) -> None:
    _check(net)


@settings(max_examples=150, deadline=None)
@given(
    untimed_nets(capacities=False, max_places=5, max_transitions=5, max_inhibit_weight=2),
    st.integers(0, 4),
)
def test_bounds_resting_on_inhibitors_cover_every_reachable_marking(net: Net, k: int) -> None:
    """Without capacities every finite bound beyond the P-semiflows rests on an inhibitor
    arc; a self-inhibited source of weight ``k`` adds one that the invariants must see."""
    b = _rebuilt(net)
    b.transition("refill", post={"p0": 1}, inhibit={"p0": k + 1})
    _check(b.build())


def test_a_pumped_place_gets_no_bound() -> None:
    """``job`` grows by the cycle take/done (``done`` waits for ``flag``, not for ``job``):
    no invariant bounds it; ``flag`` (self-inhibited by ``set``) is bounded by 1."""
    b = NetBuilder("pump")
    b.place("idle", 1), b.place("busy"), b.place("job"), b.place("flag")
    b.transition("take", pre={"idle": 1}, post={"busy": 1, "job": 1})
    b.transition("done", pre={"busy": 1}, post={"idle": 1}, inhibit={"flag": 1})
    b.transition("set", post={"flag": 1}, inhibit={"flag": 1})
    b.transition("clear", pre={"flag": 1})
    net = b.build()
    got = inductive_bounds(compile_net(net), range(len(net.places)))
    names = {net.place_names[p]: v for p, v in got.items()}
    assert "job" not in names and names["flag"] == 1


def test_the_inhibited_producer_bounds_its_place() -> None:
    """The arm's cycle: ``READY_TO_PICK`` is bounded only through ``PLACING``'s inhibitor."""
    b = NetBuilder("arm")
    b.place("CYCLE", 1), b.place("READY_TO_PICK"), b.place("MOVE"), b.place("MOTION_READY")
    b.transition("READING", pre={"CYCLE": 1}, post={"READY_TO_PICK": 1, "MOVE": 1})
    b.transition("MOVING", pre={"MOVE": 1}, post={"MOTION_READY": 1})
    b.transition("PICKING", pre={"READY_TO_PICK": 1, "MOTION_READY": 1}, post={"MOVE": 1})
    b.transition(
        "PLACING", pre={"MOTION_READY": 1}, post={"CYCLE": 1}, inhibit={"READY_TO_PICK": 1}
    )
    net = b.build()
    cn = compile_net(net)
    assert inductive_bounds(cn, [1]) == {1: 1}
    # without the inhibitor arc the place is pumped: no bound
    b2 = _rebuilt(net, inhibitors=False)
    assert inductive_bounds(compile_net(b2.build()), [1]) == {}


def test_robot1_bounds_equal_the_full_space() -> None:
    """On Robot 1's untimed abstraction the invariants' bounds of the places the state
    equation leaves open equal their maxima over the complete state space."""
    from pnl.compiler.analysis.statespace import Budget, explore
    from pnl.compiler.analysis.verify import Options
    from pnl.compiler.analysis.verify_context import prepare
    from pnl.compiler.analysis.verify_proved_bounds import proved_bounds

    ctx = prepare(load("models/dual_arm/robot1.pnl"), Options())
    pb = proved_bounds(ctx)
    assert pb.inductive and pb.all_known(ctx.places_to_bound)
    ss = explore(ctx.compiled, Budget(max_states=1_000_000))
    assert ss.complete
    colmax = ss.column_max()
    for p, b in pb.inductive.items():
        assert b == colmax[p], ctx.abstraction.net.place_names[p]


def test_two_cells_bounded_without_exploring() -> None:
    """The two-cell line: every place it tracks bounded by the proofs alone (the arms'
    READY_TO_PICK and GOING_HOME by inductive invariants)."""
    from pnl.compiler.analysis.verify import Options
    from pnl.compiler.analysis.verify_context import prepare
    from pnl.compiler.analysis.verify_proved_bounds import proved_bounds

    ctx = prepare(load("models/dual_arm/two_cells.pnl"), Options(invariant_timeout=20.0))
    pb = proved_bounds(ctx)
    assert pb.all_known(ctx.places_to_bound)
    names = ctx.abstraction.net.place_names
    got = {names[p] for p in pb.inductive}
    assert {"a.arm1.READY_TO_PICK", "b.arm2.GOING_HOME"} <= got
    assert all(math.isfinite(b) for b in pb.known.values())
