"""The untimed abstraction against the timed interpreter, on random timed nets.

Random nets with capacities, weights, inhibitor and read arcs, priorities and timed
transitions (fixed and exponential delays, some of them zero) are explored by the verifier and
run by the interpreter over many seeds.  Every marking a run passes through — the model's
places, with the firings in flight counted in ``T:busy`` — must be a reachable marking of the
abstraction, no marking may exceed a reported bound, and no run that dies may sit under a
``deadlock free: holds``.  (The wrong ``holds`` of a net dead at time 0 because a timed
transition's output capacity was not checked is the case that motivated this test.)
"""

from __future__ import annotations

from typing import Any

import pytest
from builders import random_timed_net

from pnl.build import NetBuilder
from pnl.compiler.analysis.abstraction import abstract
from pnl.compiler.analysis.verify import HOLDS, VIOLATED, Options, replay, verify
from pnl.ir import Compare, HostRole, Net, Property, PropertyKind, Timing, TimingKind
from pnl.runtime.errors import ZenoError
from pnl.runtime.simulator import Simulator
from pnl.span import NO_SPAN

SEEDS = range(160)
RUNS = 6
FIRINGS = 120


class _Recorder:
    """A trace sink that rebuilds, after each event, the marking the abstraction sees."""

    def __init__(self, net: Net, columns: dict[str, int], width: int) -> None:
        self.net = net
        self.columns = columns
        self.m = list(net.initial_marking())
        self.busy = {t.name: 0 for t in net.transitions}
        self.width = width
        self.seen: list[tuple[int, ...]] = [self.vector()]

    def vector(self) -> tuple[int, ...]:
        row = [-1] * self.width
        for p, v in enumerate(self.m):
            row[p] = v
        for t, v in self.busy.items():
            if f"{t}:busy" in self.columns:
                row[self.columns[f"{t}:busy"]] = v
        return tuple(row)

    def write(self, record: dict[str, Any]) -> None:
        ev = record.get("event")
        if ev not in ("start", "end", "fire"):
            return
        ix = {p.name: p.index for p in self.net.places}
        for name, w in record.get("consumed", {}).items():
            self.m[ix[name]] -= w
        for name, w in record.get("produced", {}).items():
            self.m[ix[name]] += w
        if ev == "start":
            self.busy[record["transition"]] += 1
        elif ev == "end":
            self.busy[record["transition"]] -= 1
        self.seen.append(self.vector())

    def close(self) -> None:
        pass


def _projected(report: Any, keep: list[int]) -> dict[tuple[int, ...], int]:
    rows = report.space.markings
    return {tuple(int(v) for v in row[keep]): i for i, row in enumerate(rows)}


@pytest.mark.slow
@pytest.mark.parametrize("chunk", range(4))
def test_every_interpreter_marking_is_in_the_abstraction(chunk: int) -> None:
    checked = 0
    for seed in SEEDS[chunk::4]:
        net = random_timed_net(seed)
        report = verify(net, Options(max_states=20_000, liveness=False))
        if not report.space.complete:
            continue
        a = report.abstraction
        columns = {p.name: p.index for p in a.net.places}
        keep = list(range(len(net.places))) + [
            columns[f"{t.name}:busy"] for t in net.transitions if f"{t.name}:busy" in columns
        ]
        reachable = _projected(report, keep)
        for run in range(RUNS):
            rec = _Recorder(net, columns, len(a.net.places))
            sim = Simulator(net, seed=run, policy="random", trace=rec)
            try:
                result = sim.run(max_firings=FIRINGS)
            except ZenoError:
                result = None
            for row in rec.seen:
                projected = tuple(row[k] for k in keep)
                assert projected in reachable, (seed, run, row, net)
                for p, v in enumerate(row[: len(net.places)]):
                    bound = report.upper_bounds[net.places[p].name]
                    assert bound is None or v <= bound, (seed, run, net.places[p].name)
            if result is not None and result.reason == "quiescent":
                # the run died: its last marking is dead in the abstraction as well, which
                # is what the deadlock-freedom argument rests on
                last = reachable[tuple(rec.seen[-1][k] for k in keep)]
                dead = {int(i) for i in report.space.dead} | {int(i) for i in report.space.stuck}
                assert last in dead, (seed, run, rec.seen[-1], net)
                assert report.deadlock_free.status != HOLDS, (seed, run, net)
            checked += 1
    assert checked > 60  # most random nets are small enough to explore


def test_a_net_dead_at_time_zero_is_not_deadlock_free() -> None:
    """The output capacity of a timed transition is checked when it starts."""
    b = NetBuilder("dead")
    b.place("b", 1)
    b.place("x", 1, capacity=1)
    b.transition(
        "F", {"b": 1}, {"b": 1, "x": 1}, inhibit={"x": 2}, timing=Timing(TimingKind.FIXED, 1)
    )
    b.transition("G", {"x": 2}, {"x": 1})
    net = b.build()
    report = verify(net)
    assert report.deadlock_free.status == VIOLATED  # dead in the initial marking itself
    assert report.deadlock_free.witness == []
    sim = Simulator(net)
    assert sim.run().reason == "quiescent" and sim.now == 0


def test_pending_tokens_count_against_the_capacity() -> None:
    """Four starts of a feeder cannot put four tokens into a capacity-3 place."""
    b = NetBuilder("feed")
    b.place("src", 4)
    b.place("out", 0, capacity=3)
    b.transition("FEED", {"src": 1}, {"out": 1}, timing=Timing(TimingKind.FIXED, 2))
    net = b.build()
    report = verify(net)
    assert report.upper_bounds["out"] == 3
    a = abstract(net)
    assert [net.places[p].name for p, _ in a.rooms] == ["out"]
    with pytest.raises(ValueError, match="step 4: FEED:start is not enabled"):
        replay(net, ["FEED:start"] * 4)
    assert replay(net, ["FEED:start", "FEED:finish"] * 3)[-1][1] == 3


def _counter_net(observe: bool) -> Net:
    """A cycle of three places that also counts its rounds into a host output place."""
    b = NetBuilder("counter")
    b.place("A", 1)
    b.place("B")
    b.place("C")
    b.place("DONE", host=HostRole.OUTPUT)
    b.transition("AB", {"A": 1}, {"B": 1}, timing=Timing(TimingKind.FIXED, 2))
    b.transition("BC", {"B": 1}, {"C": 1})
    b.transition("CA", {"C": 1}, {"A": 1, "DONE": 1})
    if observe:
        b.properties.append(
            Property("few", PropertyKind.INVARIANT, Compare(((3, 1),), "<=", 5), NO_SPAN)
        )
    return b.build()


def test_an_output_counter_is_not_tracked() -> None:
    report = verify(_counter_net(observe=False))
    assert report.abstraction.untracked == frozenset({3})
    assert report.space.complete and report.states == 4
    assert "host:drain:DONE" not in [t.name for t in report.abstraction.net.transitions]
    assert report.bounded.status == HOLDS and report.deadlock_free.status == HOLDS
    assert report.upper_bounds["DONE"] is None  # host-controlled


def test_an_output_counter_a_property_reads_is_tracked() -> None:
    report = verify(_counter_net(observe=True), Options(max_states=2_000))
    assert report.abstraction.untracked == frozenset()
    assert report.properties[0][2].status != HOLDS  # the host may never drain: > 5 possible


@pytest.mark.parametrize("n", [1, 4, 12])
def test_counters_do_not_multiply_the_markings(n: int) -> None:
    """n output counters on one cycle: the same markings as without them."""
    b = NetBuilder("counters")
    b.place("A", 1)
    b.place("B")
    for k in range(n):
        b.place(f"OUT{k}", host=HostRole.OUTPUT)
    b.transition("AB", {"A": 1}, {"B": 1, **{f"OUT{k}": 1 for k in range(n)}})
    b.transition("BA", {"B": 1}, {"A": 1}, timing=Timing(TimingKind.FIXED, 1))
    report = verify(b.build())
    assert report.states == 3 and report.bounded.status == HOLDS
