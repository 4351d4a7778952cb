"""The collision manager's decisions (paper Fig. 5), net by net: the subnet from the
standard library driven by a scripted host that answers the distance tests."""

from __future__ import annotations

from typing import Any

import pytest

import pnl
from pnl.ir import HostCall, Transition
from pnl.runtime.host import Host
from pnl.runtime.simulator import Simulator
from pnl.runtime.trace import MemoryTrace

MANAGER = """
import collision;
net T {
    place DONE;
    instance cm = CollisionManager(STOP = DONE);
}
"""
ORDERS = ("HALT_X1", "HALT_Y1", "ARM_1_HOMEWARD", "HALT_X2", "HALT_Y2", "ARM_2_HOMEWARD")


class Scripted(Host):
    """Answers every test from a table: ``closer(1)`` is looked up as ``closer1``."""

    def __init__(self, answers: dict[str, bool]) -> None:
        self.answers = answers

    def guard(self, call: HostCall, transition: Transition) -> bool:
        key = call.name + "".join(str(a) for a in call.args)
        return self.answers.get(key, False)


def decide(answers: dict[str, bool]) -> tuple[set[str], list[str]]:
    net = pnl.loads(MANAGER, "manager.pnl")
    trace = MemoryTrace()
    sim = Simulator(net, host=Scripted(answers), trace=trace)
    sim.run(until=0)
    orders = {o for o in ORDERS if sim.tokens(f"cm.{o}")}
    fired = [r["transition"] for r in trace.records if r.get("event") == "fire"]
    return orders, fired


CASES: list[tuple[str, dict[str, bool], set[str]]] = [
    ("no collision", {"no_collision": True}, set()),
    ("x-collision, y still moving", {"x_collision": True}, {"HALT_X1", "HALT_X2"}),
    (
        "x-deadlock, arm 1 closer",
        {"x_collision": True, "x_deadlock": True, "closer1": True},
        {"HALT_X1", "HALT_X2", "ARM_2_HOMEWARD"},
    ),
    (
        "x-deadlock, arm 2 closer",
        {"x_collision": True, "x_deadlock": True, "closer2": True},
        {"HALT_X1", "HALT_X2", "ARM_1_HOMEWARD"},
    ),
    (
        "x-deadlock, equally close: arm 1 has priority",
        {"x_collision": True, "x_deadlock": True},
        {"HALT_X1", "HALT_X2", "ARM_2_HOMEWARD"},
    ),
    (
        "y-collision, both approaching: side-steps",
        {"y_approaching1": True, "y_approaching2": True},
        {"ARM_1_HOMEWARD", "HALT_Y1", "ARM_2_HOMEWARD", "HALT_Y2"},
    ),
    ("y-collision, arm 1 approaching", {"y_approaching1": True}, {"HALT_Y1"}),
    ("y-collision, arm 2 approaching", {"y_approaching2": True}, {"HALT_Y2"}),
    ("y-collision, parting", {}, set()),
]


@pytest.mark.parametrize(("answers", "expected"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_decision(answers: dict[str, bool], expected: set[str]) -> None:
    orders, _ = decide(answers)
    assert orders == expected


def test_serial_loop_tests_before_each_turn_and_forgets_old_orders() -> None:
    orders, fired = decide({"x_collision": True})
    turns = [f for f in fired if f.startswith("cm.TURN_OF")]
    assert turns == ["cm.TURN_OF_ARM_1", "cm.TURN_OF_ARM_2"]
    i1, i2 = fired.index("cm.TURN_OF_ARM_1"), fired.index("cm.TURN_OF_ARM_2")
    assert "cm.HALTING_X" in fired[:i1] and "cm.HALTING_X" in fired[i1:i2]
    # the orders of arm 1's test were forgotten before arm 2's test
    assert {"cm.FORGETTING_HALT_X1", "cm.FORGETTING_HALT_X2"} <= set(fired[i1:i2])
    assert orders == {"HALT_X1", "HALT_X2"}


def test_clock_stops_with_the_assembly() -> None:
    net = pnl.loads(MANAGER, "manager.pnl")
    sim = Simulator(net, host=Scripted({"no_collision": True}))
    res = sim.run(until=10)
    assert res.reason == "until"
    stopped = pnl.loads(MANAGER.replace("place DONE;", "place DONE = 1;"), "m.pnl")
    sim2 = Simulator(stopped, host=Scripted({"no_collision": True}))
    res2: Any = sim2.run(until=10)
    assert res2.reason == "quiescent" and sim2.now == 0
