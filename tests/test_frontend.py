"""The front end: language constructs elaborate into the expected flat Net IR."""

from __future__ import annotations

from pathlib import Path

import pytest

import pnl
from pnl.firing import enabled_transitions, fire, is_enabled, replay
from pnl.ir import HostCall, HostRole, PropertyKind, TimingKind, evaluate


def test_places_transitions_and_arcs() -> None:
    net = pnl.loads(
        """net N {
            place A = 2, B capacity 3, C;
            transition T: 2*A -> B, C, C inhibit C read B;
        }""",
        "m.pnl",
    )
    assert [p.name for p in net.places] == ["A", "B", "C"]
    assert net.place("B").capacity == 3
    t = net.transition("T")
    assert t.pre == ((0, 2),)
    assert t.post == ((1, 1), (2, 2))  # repeated arcs are merged
    assert t.inhibit == ((2, 1),)
    assert t.read == ((1, 1),)
    assert t.origin.line == 3


def test_timing_priorities_and_host_connections() -> None:
    net = pnl.loads(
        """net N {
            place IN host in, OUT host out, X;
            transition A: IN -> X delay 4;
            transition B: X -> OUT delay 2 + exp(0.5) priority 3 guard far(1, "x") action go;
            transition C: X -> X delay uniform(1, 5);
            transition D: X -> X delay exp(2);
            transition E: X -> X;
        }"""
    )
    kinds = [t.timing.kind for t in net.transitions]
    assert kinds == [
        TimingKind.FIXED,
        TimingKind.EXPONENTIAL,
        TimingKind.UNIFORM,
        TimingKind.EXPONENTIAL,
        TimingKind.IMMEDIATE,
    ]
    b = net.transition("B")
    assert (b.timing.delay, b.timing.mean, b.priority) == (2, 0.5, 3)
    assert b.guard == HostCall("far", (1, "x")) and b.action == HostCall("go")
    assert net.transition("C").timing.low == 1 and net.transition("C").timing.high == 5
    assert net.place("IN").host is HostRole.INPUT and net.place("OUT").host is HostRole.OUTPUT


def test_hierarchy_parameters_ports_sharing_and_substitution() -> None:
    net = pnl.loads(
        """
        subnet Collision() { place HALT_1, HALT_2; }
        subnet Motion(arm, steps = 2 * arm) {
            port in start; port out done; port shared halt;
            place X_MOTION = steps;
            transition STEP: start -> done inhibit halt action step(arm);
        }
        net Robot {
            place R1 = 1, M1, R2 = 1, M2;
            instance arm1 = Motion(arm = 1, start = R1, done = M1, halt = cm.HALT_1);
            transition MOVING: R2 -> M2 = Motion(arm = 2, halt = cm.HALT_2);
            instance cm = Collision();
        }""",
        "robot.pnl",
    )
    names = [p.name for p in net.places]
    assert names == [
        "R1",
        "M1",
        "R2",
        "M2",
        "cm.HALT_1",
        "cm.HALT_2",
        "arm1.X_MOTION",
        "MOVING.X_MOTION",
    ]
    assert net.place("arm1.X_MOTION").initial == 2 and net.place("MOVING.X_MOTION").initial == 4
    s1, s2 = net.transition("arm1.STEP"), net.transition("MOVING.STEP")
    assert s1.pre == ((net.place_index("R1"), 1),) and s1.post == ((net.place_index("M1"), 1),)
    assert s1.inhibit == ((net.place_index("cm.HALT_1"), 1),)
    assert s2.inhibit == ((net.place_index("cm.HALT_2"), 1),)
    assert s2.action == HostCall("step", (2,))
    assert [i.path for i in net.instances] == [("cm",), ("arm1",), ("MOVING",)]
    assert net.place("arm1.X_MOTION").path == ("arm1",)


def test_nested_instances_and_qualified_refs() -> None:
    net = pnl.loads(
        """
        subnet Inner() { place P = 1; transition T: P -> P; }
        subnet Outer() { instance in1 = Inner(); place Q; transition U: in1.P -> Q; }
        net N { instance o = Outer(); place Z; transition V: o.in1.P -> Z; }
        """
    )
    assert net.place("o.in1.P").initial == 1
    assert net.transition("o.in1.T").path == ("o", "in1")
    assert net.transition("V").pre == ((net.place_index("o.in1.P"), 1),)


def test_arc_statements_equal_transition_arcs() -> None:
    a = pnl.loads("net N { place A = 1, B, C; transition T: 2*A -> B inhibit C read B; }")
    b = pnl.loads(
        "net N { place A = 1, B, C; transition T; arc 2*A -> T; arc T -> B; arc C -o T; "
        "arc B -- T; }"
    )
    ta, tb = a.transition("T"), b.transition("T")
    assert (ta.pre, ta.post, ta.inhibit, ta.read) == (tb.pre, tb.post, tb.inhibit, tb.read)


def test_properties_and_finals() -> None:
    net = pnl.loads(
        """net N {
            place A = 1, B, C;
            transition T: A -> B;
            property ok: deadlock_free;
            property b: bound A + 2*B <= 2;
            property m: invariant mutex(A, B);
            property r: reachable B == 1 and not C > 0;
            property lower: bound 3 >= A;
            final done: B == 1;
        }"""
    )
    kinds = [p.kind for p in net.properties]
    assert kinds == [
        PropertyKind.DEADLOCK_FREE,
        PropertyKind.BOUND,
        PropertyKind.INVARIANT,
        PropertyKind.REACHABLE,
        PropertyKind.BOUND,
    ]
    m0 = net.initial_marking()
    m1 = fire(net.transition("T"), m0)
    b, m, r, lower = (p.predicate for p in net.properties[1:])
    assert b is not None and m is not None and r is not None and lower is not None
    assert evaluate(b, m0) and evaluate(b, m1)
    assert evaluate(m, m0) and not evaluate(r, m0) and evaluate(r, m1)
    assert evaluate(lower, (3, 0, 0)) and not evaluate(lower, (4, 0, 0))
    assert evaluate(net.finals[0].predicate, m1)


def test_the_ast_carries_kinds_as_enum_members() -> None:
    from pnl import ast
    from pnl.parser import parse
    from pnl.span import Source

    text = """subnet S { port in a; port out b; port shared c; transition T: a -> b; }
    net N {
        place A = 1 host in, B host out, C;
        transition T; transition U: A -> B delay 2; transition V: A -> B delay 1 + exp(2);
        transition W: A -> B delay uniform(1, 3);
        arc A -> T; arc B -o T; arc C -- T;
        property d: deadlock_free; property b: bound A <= 1; property i: invariant A <= 1;
        property r: reachable B > 0; property c: ctl AG A <= 1; property l: ltl G A <= 1;
    }"""
    sub, net = parse(Source("k.pnl", text)).nets
    ms = net.members
    kinds = [m.kind for m in sub.members if isinstance(m, ast.PortDecl)]
    assert kinds == [ast.PortKind.IN, ast.PortKind.OUT, ast.PortKind.SHARED]
    hosts = [m.host for m in ms if isinstance(m, ast.PlaceDecl)]
    assert hosts == [HostRole.INPUT, HostRole.OUTPUT, HostRole.NONE]
    delays = [
        o.delay.kind
        for m in ms
        if isinstance(m, ast.TransDecl)
        for o in m.options
        if isinstance(o, ast.DelayOption)
    ]
    assert delays == [TimingKind.FIXED, TimingKind.EXPONENTIAL, TimingKind.UNIFORM]
    arcs = [m.kind for m in ms if isinstance(m, ast.ArcDecl)]
    assert arcs == [ast.ArcKind.NORMAL, ast.ArcKind.INHIBIT, ast.ArcKind.READ]
    props = [m.kind for m in ms if isinstance(m, ast.PropDecl)]
    words = ["deadlock_free", "bound", "invariant", "reachable", "ctl", "ltl"]
    assert props == [PropertyKind(w) for w in words]  # the word of the source is the value


def test_firing_rule_inhibitor_read_capacity() -> None:
    net = pnl.loads(
        """net N {
            place A = 1, B = 0 capacity 1, H, R = 1;
            transition T: A -> B read R inhibit 2*H;
            transition FILL: -> H;
        }"""
    )
    t = net.transition("T")
    caps = tuple(p.capacity for p in net.places)
    assert is_enabled(t, (1, 0, 1, 1), caps)  # one token in H is below the weight 2
    assert not is_enabled(t, (1, 0, 2, 1), caps)
    assert not is_enabled(t, (1, 0, 0, 0), caps)  # read arc
    assert not is_enabled(t, (1, 1, 0, 1), caps)  # capacity
    assert enabled_transitions(net, net.initial_marking()) == [0, 1]
    assert replay(net, ["T", "FILL"])[-1] == (0, 1, 1, 1)
    with pytest.raises(ValueError, match="step 2: T is not enabled"):
        replay(net, ["T", "T"])


def test_imports_of_stdlib_and_files(tmp_path: Path) -> None:
    (tmp_path / "parts.pnl").write_text("subnet Blink() { place on = 1; transition T: on -> on; }")
    model = tmp_path / "model.pnl"
    model.write_text(
        """import mutex; import buffer; import "parts.pnl";
        net N {
            place WANT = 2, IN, DONE, PUT = 3, GOT;
            instance lock = Mutex(request = WANT, granted = IN, release = DONE);
            instance buf = BoundedBuffer(size = 2, put = PUT, get = GOT);
            instance b = Blink();
            transition WORK: IN -> DONE delay 1;
        }"""
    )
    net = pnl.load(str(model))
    assert net.place("lock.free").initial == 1
    assert net.place("buf.slots").initial == 2 and net.place("buf.items").capacity == 2
    assert "b.T" in [t.name for t in net.transitions]
    assert {p.name for p in net.properties} == {"lock.one_holder", "buf.conserved"}


def test_declared_order_is_elaboration_order() -> None:
    net = pnl.loads(
        """subnet S() { place P; transition X: P -> P; }
        net N { place A; transition FIRST: A -> A; instance s = S(); transition LAST: A -> A; }"""
    )
    assert [t.name for t in net.transitions] == ["FIRST", "s.X", "LAST"]
    assert [t.index for t in net.transitions] == [0, 1, 2]
