"""PNML in and out: dialects, safety of the XML parser, errors, round trips."""

from __future__ import annotations

import pytest
from builders import Shape, fixed, nets, uniform
from hypothesis import given, settings

import pnl
from pnl.cli import main
from pnl.compiler.formats.pnl_writer import KEYWORDS, mangle_all, write_pnl
from pnl.compiler.formats.pnml_read import loads_pnml
from pnl.compiler.formats.pnml_write import write_pnml
from pnl.diagnostics import PnlError
from pnl.ir import IMMEDIATE, HostRole, Net

HEAD = (
    '<pnml xmlns="http://www.pnml.org/version-2009/grammar/pnml"><net id="n" type="x"><page id="g">'
)
TAIL = "</page></net></pnml>"
NODES = (
    '<place id="p"><name><text>P</text></name><initialMarking><text>3</text></initialMarking>'
    '</place><place id="q"/><transition id="t"/>'
)


def _inhibit_weight(arc: str) -> tuple[tuple[int, int], ...]:
    net = loads_pnml(HEAD + NODES + arc + TAIL)
    return net.transitions[0].inhibit


def test_tapaal_inhibitor() -> None:
    arc = (
        '<arc id="a" source="p" target="t" type="inhibitor"><inscription><text>2</text>'
        "</inscription></arc>"
    )
    assert _inhibit_weight(arc) == ((0, 2),)


def test_pipe_inhibitor() -> None:
    arc = (
        '<arc id="a" source="p" target="t"><inscription><value>Default,2</value>'
        '</inscription><type value="inhibitor"/></arc>'
    )
    assert _inhibit_weight(arc) == ((0, 2),)


def test_prom_pm4py_inhibitor() -> None:
    arc = (
        '<arc id="a" source="p" target="t"><name><text>1</text></name>'
        "<arctype><text>inhibitor</text></arctype></arc>"
    )
    assert _inhibit_weight(arc) == ((0, 1),)


def test_snakes_inhibitor() -> None:
    arc = (
        '<arc id="a" source="p" target="t"><inscription><text>1</text></inscription>'
        "<type>inhibitor</type></arc>"
    )
    assert _inhibit_weight(arc) == ((0, 1),)


def test_nested_pages_and_reference_nodes() -> None:
    text = (
        HEAD + '<place id="p"><initialMarking><text>1</text></initialMarking></place>'
        '<page id="sub"><referencePlace id="rp" ref="p"/><transition id="t"/>'
        '<arc id="a" source="rp" target="t"/></page>' + TAIL
    )
    net = loads_pnml(text)
    assert net.transitions[0].pre == ((0, 1),)


def test_billion_laughs_is_refused() -> None:
    bomb = (
        '<?xml version="1.0"?><!DOCTYPE lolz [<!ENTITY lol "lol">'
        '<!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">]>'
        "<pnml><net id='n'><page id='g'><place id='&lol2;'/></page></net></pnml>"
    )
    with pytest.raises(PnlError, match="unsafe XML"):
        loads_pnml(bomb)


def test_external_entity_is_refused() -> None:
    xxe = (
        '<?xml version="1.0"?><!DOCTYPE x [<!ENTITY e SYSTEM "file:///etc/passwd">]>'
        "<pnml><net id='n'><page id='g'><place id='&e;'/></page></net></pnml>"
    )
    with pytest.raises(PnlError, match="unsafe XML"):
        loads_pnml(xxe)


@pytest.mark.parametrize(
    "text, message",
    [
        ("<pnml><net", "malformed XML"),
        ("<foo/>", "not PNML"),
        ("<pnml></pnml>", "no <net>"),
        (
            HEAD + '<place id="p"><initialMarking><text>x</text></initialMarking></place>' + TAIL,
            "non-negative integer",
        ),
        (HEAD + NODES + '<arc id="a" source="p" target="q"/>' + TAIL, "join a place"),
        (HEAD + NODES + '<arc id="a" source="t" target="zz"/>' + TAIL, "join a place"),
        (HEAD + NODES + '<arc id="a" source="p" target="t" type="reset"/>' + TAIL, "reset"),
        (HEAD + '<place id="p"/><place id="p"/>' + TAIL, "duplicate node id"),
        (
            HEAD
            + '<place id="p"><toolspecific tool="pnl" version="1" capacity="0"/></place>'
            + TAIL,
            "at least 1",
        ),
    ],
)
def test_bad_pnml_is_a_clear_error(text: str, message: str) -> None:
    with pytest.raises(PnlError, match=message):
        loads_pnml(text, "bad.pnml")


def test_cli_bad_pnml_exits_2(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    bad = tmp_path / "bad.pnml"
    bad.write_text("<pnml><net")
    assert main(["verify", str(bad)]) == 2
    assert main(["import", str(bad)]) == 2
    assert "bad.pnml:1:" in capsys.readouterr().err


def test_mangling_is_deterministic_and_valid() -> None:
    names = ["a b", "a_b", "net", "1x", "ok", "a-b"]
    out = mangle_all(names)
    assert out == ["a_b", "a_b_2", "net_", "_1x", "ok", "a_b_3"]
    assert not set(out) & KEYWORDS


def _untimed(net: Net) -> tuple[object, ...]:
    return (
        tuple((p.initial, p.capacity) for p in net.places),
        tuple((t.pre, t.post, t.inhibit, t.read) for t in net.transitions),
    )


NETS = nets(
    Shape(
        name=("N", "my net"),
        place_names=tuple(f"{n}{{i}}" for n in ["A", "b c", "net", "x.y", "ok", "9z", "é"]),
        transition_names="t {i}",
        places=(1, 5),
        transitions=(0, 4),
        initial=(0, 1, 2, 3),
        capacities=(None, 5),
        above_initial=(1,),
        hosts=tuple(HostRole),
        pre=(0, 3),
        pre_weights=(1, 2, 3, 4),
        post_weights=(1, 2, 3, 4),
        inhibit=(0, 3),
        inhibit_weights=(1, 2, 3, 4),
        read=(0, 3),
        read_weights=(1, 2, 3, 4),
        timings=(IMMEDIATE, fixed(2), uniform((1,), (3,))),
        priorities=2,
    )
)
"""Nets with names PNML and ``.pnl`` must mangle, every host role, capacities, weights,
inhibitor and read arcs, three timings, priorities."""


@settings(max_examples=60, deadline=None)
@given(NETS)
def test_round_trip_pnl_pnml_pnl(net: Net) -> None:
    text, _ = write_pnml(net)
    back = loads_pnml(text)
    assert _untimed(back) == _untimed(net)
    assert [t.timing for t in back.transitions] == [t.timing for t in net.transitions]
    assert [p.host for p in back.places] == [p.host for p in net.places]
    # and through the .pnl writer and the real front end
    again = pnl.loads(write_pnl(back), "rt.pnl")
    assert _untimed(again) == _untimed(net)
    assert [t.priority for t in again.transitions] == [t.priority for t in net.transitions]


def test_export_lists_what_pnml_cannot_say(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    src = tmp_path / "m.pnl"
    src.write_text(
        "net M { place A = 1 capacity 2, B host out; transition T: A -> B delay 3 "
        "guard ok(1) action go; property p: invariant A <= 1; }\n"
    )
    out = tmp_path / "m.pnml"
    assert main(["export", str(src), "-o", str(out)]) == 0
    err = capsys.readouterr().err
    for what in (
        "place B: host output",
        "transition T: timing delay 3",
        "transition T: guard ok(1)",
        "transition T: action go",
        "property p: property invariant",
    ):
        assert what in err
    assert "capacity" not in err  # encoded as a complement place, not lost
    assert main(["import", str(out), "-o", str(tmp_path / "back.pnl")]) == 0
    back = pnl.load(str(tmp_path / "back.pnl"))
    assert back.place("A").capacity == 2 and back.transition("T").timing.delay == 3
