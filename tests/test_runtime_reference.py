"""Property tests: the fast interpreter against a direct transcription of docs/runtime.md.

The reference below is written from the specification with the firing rule
of :mod:`pnl.firing` (full scan of every transition at every choice, no
incremental enabling, no calendar).  Random nets must give identical traces.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from builders import Shape, exponential, fixed, nets, uniform
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pnl.firing import capacities, finish, is_enabled, start
from pnl.ir import IMMEDIATE, HostCall, HostRole, Net, Timing, TimingKind, Transition
from pnl.runtime import CapacityError, Host, MemoryTrace, Prng, Simulator, ZenoError


class RefZeno(Exception):
    pass


def _delay(tm: Timing, rng: Prng) -> int:
    if tm.kind is TimingKind.IMMEDIATE:
        return 0
    if tm.kind is TimingKind.FIXED:
        return tm.delay
    if tm.kind is TimingKind.EXPONENTIAL:
        return tm.delay + int(rng.exponential_ticks(tm.mean))
    return int(rng.uniform_int(tm.low, tm.high))


def reference(net: Net, seed: int, policy: str, until: int, cap: int) -> list[tuple[Any, ...]]:
    """The trace by the firing rule of :mod:`pnl.firing`, the guards answered by
    :func:`guard_answer` and the ``feed`` actions injecting a token when there is room."""
    rng = Prng(seed)
    caps = capacities(net)
    m = net.initial_marking()
    pending = [0] * len(net.places)
    flight: list[tuple[int, int, int]] = []
    now, seq = 0, 0
    out: list[tuple[Any, ...]] = []
    while True:
        flight.sort()
        while flight and flight[0][0] <= now:
            _, s, ti = flight.pop(0)
            t = net.transitions[ti]
            m = finish(t, m)
            for p, w in t.post:
                pending[p] -= w
            out.append(("end", now, s, t.name))
        starts = 0
        while True:
            cands = [
                t
                for t in net.transitions
                if is_enabled(t, m, caps, pending)
                and (t.guard is None or guard_answer(int(t.guard.args[0]), t.index, seq))
            ]
            if not cands:
                break
            top = max(t.priority for t in cands)
            tied = [t for t in cands if t.priority == top]
            t = tied[0] if policy == "order" or len(tied) == 1 else tied[rng.below(len(tied))]
            starts += 1
            if starts > cap:
                raise RefZeno
            m = start(t, m)
            s, seq = seq, seq + 1
            if t.action is not None:
                p = net.place_index(str(t.action.args[0]))
                c = caps[p]
                if c is None or m[p] + pending[p] + 1 <= c:
                    m = m[:p] + (m[p] + 1,) + m[p + 1 :]
                    out.append(("inject", now, net.places[p].name))
            d = _delay(t.timing, rng)
            if d == 0:
                m = finish(t, m)
                out.append(("fire", now, s, t.name))
            else:
                for p, w in t.post:
                    pending[p] += w
                flight.append((now + d, s, t.index))
                out.append(("start", now, s, t.name, now + d))
        if not flight:
            return out
        nxt = min(f for f, _, _ in flight)
        if nxt > until:
            return out
        now = nxt


PLAIN = Shape(
    name=("random",),
    place_names=("P{i}",),
    transition_names="T{i}",
    places=(1, 5),
    transitions=(1, 6),
    initial=(0, 1, 2, 3),
    capacities=(None, None, None, None, 1, 2, 3, 4),
    initial_up_to_capacity=True,
    pre=(0, 3),
    post=(0, 3),
    post_weights=(1, 2),
    inhibit=(0, 3),
    inhibit_weights=(1, 2),
    inhibit_odds=3,
    read=(0, 3),
    read_weights=(1, 2),
    read_odds=3,
    timings=(
        IMMEDIATE,
        fixed(0, 1, 2, 3, 4),
        exponential(range(4), (0.0, 0.5, 1.5, 4.0)),
        uniform(range(4), range(4)),
    ),
    priorities=2,
)
"""Capacities, weights, inhibitor and read arcs, every kind of timing, priorities."""

CONSERVATIVE = replace(
    PLAIN, capacities=(None,), conservative=True, pre=(1, 2), inhibit=(0, 0), read=(0, 0)
)
"""Every transition gives as many tokens (1 or 2) as it takes, no capacity: ``sum(m)`` is a
P-invariant."""

HOSTED = replace(
    PLAIN,
    hosts=(HostRole.INPUT, HostRole.NONE, HostRole.NONE),
    guards=tuple(HostCall("g", (k,)) for k in range(3)),
    guard_odds=2,
    action_odds=2,
)
"""With input places, guards and actions feeding an input place."""


def simulated(net: Net, seed: int, policy: str, until: int, cap: int) -> list[tuple[Any, ...]]:
    trace = MemoryTrace()
    Simulator(net, seed=seed, policy=policy, max_firings_per_instant=cap, trace=trace).run(
        until=until
    )
    out: list[tuple[Any, ...]] = []
    for r in trace.records:
        if r["event"] == "start":
            out.append(("start", r["time"], r["seq"], r["transition"], r["finish"]))
        elif r["event"] in ("fire", "end"):
            out.append((r["event"], r["time"], r["seq"], r["transition"]))
    return out


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    net=nets(PLAIN),
    seed=st.integers(0, 2**64 - 1),
    policy=st.sampled_from(["order", "random"]),
    until=st.integers(0, 25),
)
def test_same_trace_as_the_reference(net: Net, seed: int, policy: str, until: int) -> None:
    cap = 60
    try:
        expected: list[tuple[Any, ...]] | None = reference(net, seed, policy, until, cap)
    except RefZeno:
        expected = None
    if expected is None:
        try:
            simulated(net, seed, policy, until, cap)
        except ZenoError:
            return
        raise AssertionError("the reference hit the zeno cap but the simulator did not")
    assert simulated(net, seed, policy, until, cap) == expected


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(net=nets(PLAIN), seed=st.integers(0, 1000), policy=st.sampled_from(["order", "random"]))
def test_every_start_is_allowed_by_the_firing_rule(net: Net, seed: int, policy: str) -> None:
    trace = MemoryTrace()
    sim = Simulator(net, seed=seed, policy=policy, max_firings_per_instant=60, trace=trace)
    try:
        sim.run(until=20)
    except ZenoError:
        pass
    caps = capacities(net)
    m = list(net.initial_marking())
    pending = [0] * len(net.places)
    for r in trace.records:
        if r["event"] not in ("fire", "start", "end"):
            continue
        t = net.transition(r["transition"])
        if r["event"] == "end":
            for p, w in t.post:
                m[p] += w
                pending[p] -= w
            continue
        assert is_enabled(t, m, caps, pending), r
        for p, w in t.pre:
            m[p] -= w
        for p, w in t.post:
            if r["event"] == "fire":
                m[p] += w
            else:
                pending[p] += w
        assert all(v >= 0 for v in m)
        assert all(c is None or m[p] + pending[p] <= c for p, c in enumerate(caps))
    assert tuple(m) == sim.marking
    assert tuple(pending) == sim.pending


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(net=nets(CONSERVATIVE), seed=st.integers(0, 1000))
def test_p_invariant_kept_counting_tokens_in_flight(net: Net, seed: int) -> None:
    # every transition moves as many tokens as it takes: sum(m) + sum(pending) is invariant
    total = sum(net.initial_marking())
    sim = Simulator(net, seed=seed, policy="random", max_firings_per_instant=40)
    try:
        for _ in range(30):
            if not sim.step():
                break
            assert sum(sim.marking) + sum(sim.pending) == total
    except ZenoError:
        pass


# ------------------------------------------------------------------ with a host


def guard_answer(k: int, t_index: int, firings: int) -> bool:
    return (firings + k + t_index) % 3 != 0


class ScriptHost(Host):
    """Guards answer from (argument, transition, firings so far); actions inject into the
    place named by their argument when its capacity allows."""

    def guard(self, call: HostCall, transition: Transition) -> bool:
        assert self.sim is not None
        return guard_answer(int(call.args[0]), transition.index, self.sim.firings)

    def action(self, call: HostCall, transition: Transition) -> None:
        assert self.sim is not None
        try:
            self.sim.inject(str(call.args[0]))
        except CapacityError:
            pass


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    net=nets(HOSTED),
    seed=st.integers(0, 2**64 - 1),
    policy=st.sampled_from(["order", "random"]),
    until=st.integers(0, 20),
)
def test_guards_and_actions_same_trace_as_the_reference(
    net: Net, seed: int, policy: str, until: int
) -> None:
    cap = 40
    try:
        expected: list[Any] | None = reference(net, seed, policy, until, cap)
    except RefZeno:
        expected = None
    trace = MemoryTrace()
    sim = Simulator(
        net, host=ScriptHost(), seed=seed, policy=policy, max_firings_per_instant=cap, trace=trace
    )
    try:
        sim.run(until=until)
    except ZenoError:
        assert expected is None
        return
    assert expected is not None
    got: list[Any] = []
    for r in trace.records:
        if r["event"] == "start":
            got.append(("start", r["time"], r["seq"], r["transition"], r["finish"]))
        elif r["event"] in ("fire", "end"):
            got.append((r["event"], r["time"], r["seq"], r["transition"]))
        elif r["event"] == "inject":
            got.append(("inject", r["time"], r["place"]))
    assert got == expected
