"""The host binding API: guards, actions, inject/take, on_instant, wake-ups, misuse."""

from __future__ import annotations

import pytest

from pnl.build import NetBuilder
from pnl.ir import HostCall, HostRole, Net, Timing, TimingKind, Transition
from pnl.runtime import (
    CapacityError,
    Host,
    HostError,
    MemoryTrace,
    ReentrancyError,
    Simulator,
    ZenoError,
    host_connections,
)


def reader_net() -> Net:
    """The paper's pattern: READ asks the host for a record; the host answers with tokens."""
    b = NetBuilder("reader")
    b.place("READY", initial=1)
    b.place("RECORD", host=HostRole.INPUT)
    b.place("EOF", host=HostRole.INPUT)
    b.place("DONE", host=HostRole.OUTPUT)
    b.transition("READ", pre={"READY": 1}, inhibit={"EOF": 1}, action=HostCall("read_record", (1,)))
    b.transition(
        "WORK",
        pre={"RECORD": 1},
        post={"READY": 1, "DONE": 1},
        timing=Timing(TimingKind.FIXED, delay=2),
        guard=HostCall("can_work"),
    )
    return b.build()


class FileHost(Host):
    def __init__(self, records: int) -> None:
        self.left = records
        self.calls: list[str] = []
        self.allow = True
        self.drained = 0

    def guard(self, call: HostCall, transition: Transition) -> bool:
        if call.name == "can_work":
            return self.allow
        return super().guard(call, transition)

    def action(self, call: HostCall, transition: Transition) -> None:
        assert self.sim is not None
        self.calls.append(f"{call}@{self.sim.now}")
        if call.name != "read_record":
            super().action(call, transition)
        if self.left:
            self.left -= 1
            self.sim.inject("RECORD")
        else:
            self.sim.inject("EOF")

    def on_instant(self, now: int) -> None:
        assert self.sim is not None
        self.drained += self.sim.take("DONE")


def test_host_drives_the_reader() -> None:
    host = FileHost(3)
    trace = MemoryTrace()
    sim = Simulator(reader_net(), host=host, trace=trace)
    assert host.sim is sim  # attach() was called
    result = sim.run()
    assert result.reason == "quiescent"
    assert host.calls == [
        "read_record(1)@0",
        "read_record(1)@2",
        "read_record(1)@4",
        "read_record(1)@6",
    ]
    assert host.drained == 3
    assert sim.now == 6
    assert sim.marking == (0, 0, 1, 0)  # READY consumed by the last READ, EOF set
    kinds = [(r["event"], r.get("place") or r.get("transition")) for r in trace.records[1:4]]
    # the injection made inside READ's action comes before READ's own record
    assert kinds == [("inject", "RECORD"), ("fire", "READ"), ("start", "WORK")]


def test_a_false_guard_blocks_and_a_later_run_resumes() -> None:
    host = FileHost(1)
    host.allow = False
    sim = Simulator(reader_net(), host=host)
    assert sim.run().reason == "quiescent"
    assert sim.tokens("RECORD") == 1 and sim.now == 0
    host.allow = True
    sim.inject("RECORD")  # between runs: the instant at `now` is looked at again
    sim.run()
    assert host.drained == 2


def test_inject_and_take_only_on_host_places() -> None:
    sim = Simulator(reader_net(), host=FileHost(0))
    with pytest.raises(HostError, match="only 'host in' places"):
        sim.inject("READY")
    with pytest.raises(HostError, match="only 'host out' places"):
        sim.take("RECORD")
    with pytest.raises(HostError, match="no place named 'NOPE'"):
        sim.inject("NOPE")
    with pytest.raises(HostError, match="no place with index 99"):
        sim.tokens(99)
    with pytest.raises(HostError, match="n must be >= 1"):
        sim.inject("RECORD", 0)
    assert sim.take("DONE") == 0
    sim.inject(1, 2)  # by index
    assert sim.tokens("RECORD") == 2


def test_inject_respects_capacity_counting_tokens_in_flight() -> None:
    b = NetBuilder("capin")
    b.place("IN", host=HostRole.INPUT, capacity=2)
    b.place("A", initial=1)
    b.transition("REFILL", pre={"A": 1}, post={"IN": 1}, timing=Timing(TimingKind.FIXED, delay=3))
    sim = Simulator(b.build())
    sim.step()  # REFILL in flight: one token promised to IN
    sim.inject("IN")
    with pytest.raises(
        CapacityError, match="exceed its capacity 2 \\(it holds 1, 1 more in flight\\)"
    ):
        sim.inject("IN")
    assert sim.tokens("IN") == 1
    sim.run()
    assert sim.tokens("IN") == 2


def test_take_up_to_n() -> None:
    b = NetBuilder("out")
    b.place("A", initial=3)
    b.place("OUT", host=HostRole.OUTPUT)
    b.transition("T", pre={"A": 1}, post={"OUT": 1})
    sim = Simulator(b.build())
    sim.run()
    assert sim.take("OUT", 2) == 2
    assert sim.take("OUT", 5) == 1
    assert sim.take("OUT") == 0


def test_missing_host_is_a_clear_error() -> None:
    with pytest.raises(HostError, match="transition READ has the host action read_record"):
        Simulator(reader_net())


def test_default_host_names_the_unknown_guard_and_action() -> None:
    b = NetBuilder("g")
    b.place("A", initial=1)
    b.transition("T", pre={"A": 1}, guard=HostCall("ready", (2,)))
    with pytest.raises(
        HostError, match="does not implement the guard ready\\(2\\) of transition T"
    ):
        Simulator(b.build(), host=Host()).run()
    b = NetBuilder("a")
    b.place("A", initial=1)
    b.transition("T", pre={"A": 1}, action=HostCall("go", ("x",)))
    with pytest.raises(HostError, match="does not implement the action go\\('x'\\)"):
        Simulator(b.build(), host=Host()).run()


def test_guard_must_not_change_the_marking() -> None:
    class Impure(FileHost):
        def guard(self, call: HostCall, transition: Transition) -> bool:
            assert self.sim is not None
            self.sim.inject("EOF")
            return True

    with pytest.raises(HostError, match="inside a guard"):
        Simulator(reader_net(), host=Impure(1)).run()


def test_hooks_may_not_reenter() -> None:
    class Reentrant(FileHost):
        def on_instant(self, now: int) -> None:
            assert self.sim is not None
            self.sim.run()

    with pytest.raises(ReentrancyError):
        Simulator(reader_net(), host=Reentrant(1)).run()

    class Stepper(FileHost):
        def action(self, call: HostCall, transition: Transition) -> None:
            assert self.sim is not None
            self.sim.step()

    with pytest.raises(ReentrancyError):
        Simulator(reader_net(), host=Stepper(1)).run()


def test_on_instant_injection_reruns_the_selection_loop() -> None:
    b = NetBuilder("feed")
    b.place("IN", host=HostRole.INPUT)
    b.place("OUT")
    b.transition("EAT", pre={"IN": 1}, post={"OUT": 1})

    class Feeder(Host):
        def __init__(self) -> None:
            self.fed = 0

        def on_instant(self, now: int) -> None:
            assert self.sim is not None
            if self.fed < 3:
                self.fed += 1
                self.sim.inject("IN")

    sim = Simulator(b.build(), host=Feeder())
    assert sim.run().reason == "quiescent"
    assert sim.marking == (0, 3) and sim.now == 0


def test_a_host_that_never_stops_is_caught() -> None:
    b = NetBuilder("flood")
    b.place("IN", host=HostRole.INPUT)

    class Flood(Host):
        def on_instant(self, now: int) -> None:
            assert self.sim is not None
            self.sim.inject("IN")

    with pytest.raises(ZenoError, match="host keeps changing the marking"):
        Simulator(b.build(), host=Flood(), max_firings_per_instant=20).run()


def test_wake_at_gives_the_host_a_later_instant() -> None:
    b = NetBuilder("sensor")
    b.place("PULSE", host=HostRole.INPUT)
    b.place("SEEN")
    b.transition("SEE", pre={"PULSE": 1}, post={"SEEN": 1})

    class Sensor(Host):
        def __init__(self) -> None:
            self.times: list[int] = []

        def attach(self, sim: Simulator) -> None:
            super().attach(sim)
            sim.wake_at(5)

        def on_instant(self, now: int) -> None:
            assert self.sim is not None
            self.times.append(now)
            if now == 5 and self.times.count(5) == 1:
                self.sim.inject("PULSE")
                self.sim.wake_at(9)

    host = Sensor()
    sim = Simulator(b.build(), host=host)
    result = sim.run(until=100)
    assert result.reason == "quiescent" and sim.now == 9
    assert host.times == [0, 5, 5, 9]
    assert sim.marking == (0, 1)
    with pytest.raises(HostError, match="later than now"):
        sim.wake_at(9)


def test_wake_times_beside_finish_times() -> None:
    """A wake at a finish time, a repeated wake, and a firing that later finishes at a wake
    time: each time is one instant, and in-flight queries show firings only."""
    b = NetBuilder("clock")
    b.place("A", initial=1)
    b.place("B")
    b.place("P", host=HostRole.INPUT)
    b.place("C")
    b.transition("T", pre={"A": 1}, post={"B": 1}, timing=Timing(TimingKind.FIXED, delay=4))
    b.transition("U", pre={"P": 1}, post={"C": 1}, timing=Timing(TimingKind.FIXED, delay=3))

    class Alarm(Host):
        def __init__(self) -> None:
            self.times: list[int] = []

        def attach(self, sim: Simulator) -> None:
            super().attach(sim)
            for time in (4, 2, 2, 7):
                sim.wake_at(time)

        def on_instant(self, now: int) -> None:
            assert self.sim is not None
            if now not in self.times and now == 7:
                self.sim.wake_at(10)  # before U is started to finish at 10
                self.sim.inject("P")
            self.times.append(now)

    host = Alarm()
    sim = Simulator(b.build(), host=host)
    assert sim.run(until=3).reason == "until"
    assert (sim.now, host.times) == (3, [0, 2])
    assert sim.in_flight() == [(4, 0, "T")] and sim.pending == (0, 1, 0, 0)
    assert sim.run(until=8).reason == "until"
    assert host.times == [0, 2, 4, 7, 7] and sim.marking == (0, 1, 0, 0)
    assert sim.in_flight() == [(10, 1, "U")]
    result = sim.run()
    assert (result.reason, sim.now, host.times[-1], sim.marking) == (
        "quiescent",
        10,
        10,
        (0, 1, 0, 1),
    )
    assert sim.stats().completions == (1, 1)


def test_host_connections_in_source_order() -> None:
    found = [text for _, text in host_connections(reader_net())]
    assert found == [
        "place RECORD is 'host in'",
        "place EOF is 'host in'",
        "place DONE is 'host out'",
        "transition READ has action read_record(1)",
        "transition WORK has guard can_work",
    ]
