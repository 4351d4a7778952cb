"""The timed interpreter: hand-computed runs, limits, statistics, reproducibility."""

from __future__ import annotations

import json
from collections import Counter

import pytest
from builders import philosophers

from pnl.build import NetBuilder
from pnl.ir import Net, Timing, TimingKind
from pnl.runtime import (
    JsonlTrace,
    MemoryTrace,
    SimulationError,
    Simulator,
    ZenoError,
    dumps,
)


def fixed(k: int) -> Timing:
    return Timing(TimingKind.FIXED, delay=k)


def events(trace: MemoryTrace) -> list[tuple[object, ...]]:
    """(event, time, transition) of the firing records, for compact expectations."""
    return [
        (r["event"], r["time"], r["transition"])
        for r in trace.records
        if r["event"] in ("fire", "start", "end")
    ]


def chain() -> Net:
    b = NetBuilder("chain")
    b.place("A", initial=1)
    b.place("B")
    b.place("C")
    b.transition("T1", pre={"A": 1}, post={"B": 1}, timing=fixed(3))
    b.transition("T2", pre={"B": 1}, post={"C": 1}, timing=fixed(2))
    return b.build()


def test_fixed_delays_hand_computed() -> None:
    trace = MemoryTrace()
    sim = Simulator(chain(), trace=trace)
    result = sim.run()
    assert (result.reason, result.now, result.firings) == ("quiescent", 5, 2)
    assert sim.marking == (0, 0, 1)
    assert events(trace) == [
        ("start", 0, "T1"),
        ("end", 3, "T1"),
        ("start", 3, "T2"),
        ("end", 5, "T2"),
    ]
    assert trace.records[0] == {"event": "begin", "net": "chain", "seed": 0, "policy": "order"}
    assert trace.records[-1] == {"time": 5, "event": "stop", "reason": "quiescent", "firings": 2}


def test_trace_lines_are_the_documented_bytes(tmp_path) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "out" / "t.jsonl"
    with JsonlTrace(path) as trace:
        Simulator(chain(), seed=7, trace=trace).run()
        assert not path.exists()  # streamed to a temporary file until the end
    assert path.read_text().splitlines() == [
        '{"event":"begin","net":"chain","seed":7,"policy":"order"}',
        '{"time":0,"event":"start","seq":0,"transition":"T1","finish":3,"consumed":{"A":1}}',
        '{"time":3,"event":"end","seq":0,"transition":"T1","produced":{"B":1}}',
        '{"time":3,"event":"start","seq":1,"transition":"T2","finish":5,"consumed":{"B":1}}',
        '{"time":5,"event":"end","seq":1,"transition":"T2","produced":{"C":1}}',
        '{"time":5,"event":"stop","reason":"quiescent","firings":2}',
    ]
    assert [f.name for f in path.parent.iterdir()] == ["t.jsonl"]


def test_aborted_trace_leaves_no_file(tmp_path) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "t.jsonl"
    with pytest.raises(RuntimeError), JsonlTrace(path) as trace:
        trace.write({"event": "begin"})
        raise RuntimeError("boom")
    assert list(tmp_path.iterdir()) == []


def test_priority_then_declared_order() -> None:
    b = NetBuilder("prio")
    b.place("A", initial=1)
    for name in ("LOW", "HIGH1", "HIGH2"):
        b.place("to_" + name)
    b.transition("LOW", pre={"A": 1}, post={"to_LOW": 1}, priority=0)
    b.transition("HIGH1", pre={"A": 1}, post={"to_HIGH1": 1}, priority=2)
    b.transition("HIGH2", pre={"A": 1}, post={"to_HIGH2": 1}, priority=2)
    sim = Simulator(b.build())
    sim.run()
    assert sim.marking == (0, 0, 1, 0)
    # policy random: only the two tied highest-priority transitions are ever chosen
    chosen: Counter[int] = Counter()
    for seed in range(200):
        s = Simulator(b.build(), seed=seed, policy="random")
        s.run()
        chosen[s.marking.index(1)] += 1
        assert s.rng.draws == 1  # one draw for the 2-way tie, none for timing
    assert set(chosen) == {2, 3}
    assert 70 < chosen[2] < 130


def test_inhibitor_sees_consumption_at_start() -> None:
    # U takes H when it starts (t=0), so T is no longer inhibited in the same instant
    b = NetBuilder("inh")
    b.place("A", initial=1)
    b.place("H", initial=1)
    b.place("B")
    b.place("D")
    b.transition("T", pre={"A": 1}, post={"B": 1}, inhibit={"H": 1})
    b.transition("U", pre={"H": 1}, post={"D": 1}, timing=fixed(2))
    trace = MemoryTrace()
    sim = Simulator(b.build(), trace=trace)
    sim.run()
    assert events(trace) == [("start", 0, "U"), ("fire", 0, "T"), ("end", 2, "U")]
    assert sim.marking == (0, 0, 1, 1)


def test_inhibitor_blocks_until_place_empties() -> None:
    b = NetBuilder("inh2")
    b.place("A", initial=1)
    b.place("H", initial=2)
    b.place("B")
    b.transition("T", pre={"A": 1}, post={"B": 1}, inhibit={"H": 2})
    b.transition("DRAIN", pre={"H": 1}, timing=fixed(4))
    trace = MemoryTrace()
    Simulator(b.build(), trace=trace).run()
    # DRAIN starts twice at 0 (H: 2 -> 0); T is enabled once H < 2, i.e. after the first start
    assert events(trace) == [
        ("start", 0, "DRAIN"),
        ("fire", 0, "T"),
        ("start", 0, "DRAIN"),
        ("end", 4, "DRAIN"),
        ("end", 4, "DRAIN"),
    ]


def test_read_arc_does_not_consume() -> None:
    b = NetBuilder("read")
    b.place("R", initial=1)
    b.place("A", initial=3)
    b.place("B")
    b.transition("T", pre={"A": 1}, post={"B": 1}, read={"R": 1}, timing=fixed(1))
    sim = Simulator(b.build())
    sim.run()
    assert sim.marking == (1, 0, 3)
    assert sim.now == 1  # all three started at 0 and ran in parallel


def test_several_firings_in_flight_complete_in_seq_order() -> None:
    b = NetBuilder("par")
    b.place("A", initial=3)
    b.place("B")
    b.transition("T", pre={"A": 1}, post={"B": 1}, timing=fixed(4))
    trace = MemoryTrace()
    sim = Simulator(b.build(), trace=trace)
    assert sim.step()
    assert sim.in_flight() == [(4, 0, "T"), (4, 1, "T"), (4, 2, "T")]
    assert sim.pending == (0, 3)
    sim.run()
    ends = [r["seq"] for r in trace.records if r["event"] == "end"]
    assert ends == [0, 1, 2]
    assert sim.marking == (0, 3)


def test_capacity_counts_tokens_in_flight() -> None:
    b = NetBuilder("cap")
    b.place("A", initial=2)
    b.place("P", capacity=1)
    b.place("D")
    b.transition("PUT", pre={"A": 1}, post={"P": 1}, timing=fixed(5))
    b.transition("GET", pre={"P": 1}, post={"D": 1})
    trace = MemoryTrace()
    sim = Simulator(b.build(), trace=trace)
    sim.run()
    assert events(trace) == [
        ("start", 0, "PUT"),  # the second PUT would overflow P once it lands: blocked
        ("end", 5, "PUT"),
        ("fire", 5, "GET"),
        ("start", 5, "PUT"),
        ("end", 10, "PUT"),
        ("fire", 10, "GET"),
    ]
    assert sim.marking == (0, 0, 2)


def test_capacity_self_loop_counts_consumption() -> None:
    b = NetBuilder("cap2")
    b.place("P", initial=1, capacity=1)
    b.place("N", initial=3)
    b.transition("CYCLE", pre={"P": 1, "N": 1}, post={"P": 1}, timing=fixed(1))
    sim = Simulator(b.build())
    sim.run()
    assert (sim.now, sim.marking) == (3, (1, 0))


def test_zeno_loop_is_an_error_not_a_hang() -> None:
    b = NetBuilder("zeno")
    b.place("A", initial=1)
    b.transition("LOOP", pre={"A": 1}, post={"A": 1})
    sim = Simulator(b.build(), max_firings_per_instant=50)
    with pytest.raises(ZenoError, match="more than 50 firings at time 0"):
        sim.run()
    assert sim.firings == 50


def test_until_and_resume() -> None:
    b = NetBuilder("clock")
    b.place("A", initial=1)
    b.transition("TICK", pre={"A": 1}, post={"A": 1}, timing=fixed(3))
    sim = Simulator(b.build())
    r = sim.run(until=10)
    assert (r.reason, r.now, r.firings) == ("until", 10, 4)  # starts at 0, 3, 6, 9
    assert sim.in_flight() == [(12, 3, "TICK")]
    r = sim.run(until=12)
    assert (r.reason, r.now, r.firings, r.total_firings) == ("until", 12, 1, 5)
    r = sim.run(until=12)
    assert (r.reason, r.now, r.firings) == ("until", 12, 0)


def test_max_firings_stops_mid_instant_and_resumes() -> None:
    b = NetBuilder("burst")
    b.place("A", initial=5)
    b.place("B")
    b.transition("T", pre={"A": 1}, post={"B": 1})
    sim = Simulator(b.build())
    r = sim.run(max_firings=2)
    assert (r.reason, r.firings, sim.marking) == ("max_firings", 2, (3, 2))
    assert sim.run(max_firings=0).reason == "max_firings"
    r = sim.run()
    assert (r.reason, r.firings, sim.marking, sim.now) == ("quiescent", 3, (0, 5), 0)


def test_stats_time_averages_and_throughput() -> None:
    b = NetBuilder("avg")
    b.place("A", initial=1)
    b.place("B")
    b.place("C", initial=1)
    b.place("D")
    b.transition("T1", pre={"A": 1}, post={"B": 1}, timing=fixed(4))
    b.transition("T2", pre={"C": 1}, post={"D": 1}, timing=fixed(10))
    sim = Simulator(b.build())
    sim.run(until=20)
    s = sim.stats()
    assert s.elapsed == 10  # quiescent at 10: the clock stays at the last instant
    # A and C are empty from 0 (consumed at start); B holds 1 token during [4, 10)
    assert s.mean_tokens == (0.0, 0.6, 0.0, 0.0)
    assert s.firings == (1, 1) and s.completions == (1, 1)
    assert s.throughput() == 0.2
    d = s.as_dict()
    assert d["places"]["B"] == {"mean_tokens": 0.6, "final": 1}
    assert "T2" in s.render()
    json.dumps(d)


def test_stats_token_waiting_for_a_partner() -> None:
    b = NetBuilder("avg2")
    b.place("A1", initial=1)
    b.place("A2", initial=1)
    b.place("B")
    b.place("C")
    b.transition("T1", pre={"A1": 1}, post={"B": 1}, timing=fixed(2))
    b.transition("T2", pre={"A2": 1}, post={"B": 1}, timing=fixed(6))
    b.transition("U", pre={"B": 2}, post={"C": 1}, timing=fixed(1))
    sim = Simulator(b.build())
    assert sim.step()
    assert sim.stats().mean_tokens == (0.0, 0.0, 0.0, 0.0)  # elapsed 0: the current marking
    sim.run()
    # B holds 1 token during [2, 6); U takes both at 6 and delivers C at 7
    s = sim.stats()
    assert s.elapsed == 7
    assert s.mean_tokens == (0.0, 0.0, 4 / 7, 0.0)
    assert s.final_marking == (0, 0, 0, 1)


@pytest.mark.parametrize("policy", ["order", "random"])
def test_seeded_runs_are_reproducible(policy: str) -> None:
    def trace_of(seed: int) -> list[str]:
        t = MemoryTrace()
        Simulator(philosophers(5, name="phil5"), seed=seed, policy=policy, trace=t).run(until=200)
        return [dumps(r) for r in t.records[1:]]

    assert trace_of(42) == trace_of(42)
    assert trace_of(42) != trace_of(43)


def test_draws_happen_only_for_random_timing_and_ties() -> None:
    sim = Simulator(chain(), policy="random")
    sim.run()
    assert sim.rng.draws == 0  # fixed timing, never more than one candidate
    net = philosophers(3, name="phil3")
    sim = Simulator(net)
    sim.run(max_firings=30)
    timed = sum(sim.stats().firings[t.index] for t in net.transitions if not t.timing.is_immediate)
    assert sim.rng.draws == timed


def test_forks_are_conserved_in_philosophers() -> None:
    net = philosophers(4, name="phil4")
    sim = Simulator(net, seed=1, policy="random")
    while sim.step() and sim.now < 300:
        m = [a + b for a, b in zip(sim.marking, sim.pending, strict=True)]
        for i in range(4):
            # P-invariant: fork_i + eat_i + eat_{i-1} == 1 counting tokens in flight
            fork = net.place_index(f"fork{i}")
            e1, e2 = net.place_index(f"eat{i}"), net.place_index(f"eat{(i - 1) % 4}")
            assert m[fork] + m[e1] + m[e2] == 1


def test_bad_arguments() -> None:
    with pytest.raises(SimulationError, match="unknown policy"):
        Simulator(chain(), policy="fifo")
    with pytest.raises(SimulationError, match="max_firings_per_instant"):
        Simulator(chain(), max_firings_per_instant=0)
    with pytest.raises(SimulationError, match="out of range"):
        Simulator(chain(), seed=-1)
    sim = Simulator(chain())
    with pytest.raises(SimulationError, match="until"):
        sim.run(until=-1)
    with pytest.raises(SimulationError, match="max_firings"):
        sim.run(max_firings=-3)
    b = NetBuilder("bad")
    b.place("A", initial=1)
    b.transition("T", pre={"A": 1}, timing=Timing(TimingKind.UNIFORM, low=3, high=1))
    with pytest.raises(SimulationError, match="transition T: uniform"):
        Simulator(b.build())
    b = NetBuilder("bad2")
    b.place("A", initial=1)
    b.transition("T", pre={"A": 1}, timing=Timing(TimingKind.EXPONENTIAL, mean=float("inf")))
    with pytest.raises(SimulationError, match="finite"):
        Simulator(b.build())
    b = NetBuilder("bad3")
    b.place("A", initial=1)
    b.transition("T", pre={"A": 1}, timing=Timing(TimingKind.EXPONENTIAL, mean=1e300))
    with pytest.raises(SimulationError, match="<= 1e15"):
        Simulator(b.build())


def test_finish_time_overflow_is_an_error() -> None:
    b = NetBuilder("long")
    b.place("A", initial=2)
    b.transition("T", pre={"A": 1}, post={"A": 1}, timing=fixed(1 << 61))
    sim = Simulator(b.build())
    with pytest.raises(SimulationError, match="overflows the clock"):
        sim.run()
