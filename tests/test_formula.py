"""Temporal formulas as text: the grammar, `--query` text, `.pnl` ctl/ltl properties, the old
property forms as formulas, errors with their locations, and the text round trip."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pnl
from pnl.build import NetBuilder
from pnl.cli import main
from pnl.diagnostics import PnlError
from pnl.formula import formula_from_text, parse_query
from pnl.ir import Compare, Net, PropertyKind
from pnl.temporal import (
    FALSE,
    TRUE,
    All,
    And,
    Atom,
    Deadlock,
    Exists,
    Finally,
    Fireable,
    Formula,
    Globally,
    Next,
    Not,
    Or,
    Release,
    Until,
    WeakUntil,
    formula_text,
)

# Places and transitions named like operators, on purpose.
PLACES = ["p", "q", "A", "E", "F", "G", "X", "U", "R", "W", "AG", "EF", "deadlock", "fireable"]
TRANSITIONS = ["T", "U", "A", "F", "deadlock"]


def _net() -> Net:
    b = NetBuilder("N")
    for k, name in enumerate(PLACES):
        b.place(name, 1 if k == 0 else 0)
    for name in TRANSITIONS:
        b.transition(name, {"p": 1}, {"q": 1})
    return b.build()


NET = _net()
P, Q = Atom(Compare(((0, 1),), ">", 0)), Atom(Compare(((1, 1),), ">", 0))


def f(text: str) -> Formula:
    return formula_from_text(text, NET)


def place(name: str, op: str = ">", k: int = 0) -> Atom:
    return Atom(Compare(((PLACES.index(name), 1),), op, k))


def errors(text: str, **kw: str) -> list[str]:
    with pytest.raises(PnlError) as e:
        parse_query(text, NET, **kw)  # type: ignore[arg-type]
    return e.value.render().splitlines()


# ---------------------------------------------------------------- operators


def test_every_operator() -> None:
    assert f("X p > 0") == Next(P)
    assert f("F p > 0") == Finally(P)
    assert f("G p > 0") == Globally(P)
    assert f("A G p > 0") == All(Globally(P))
    assert f("E X p > 0") == Exists(Next(P))
    assert f("[p > 0 U q > 0]") == Until(P, Q)
    assert f("A [p > 0 U q > 0]") == All(Until(P, Q))
    assert f("E [p > 0 U q > 0]") == Exists(Until(P, Q))
    assert f("[p > 0 R q > 0]") == Release(P, Q)
    assert f("[p > 0 W q > 0]") == WeakUntil(P, Q)
    assert f("not p > 0") == Not(P)
    assert f("p > 0 and q > 0 and true") == And((P, Q, TRUE))
    assert f("p > 0 or false") == Or((P, FALSE))
    assert f("p > 0 -> q > 0") == Or((Not(P), Q))
    assert f("p > 0 <-> q > 0") == Or((And((P, Q)), And((Not(P), Not(Q)))))
    assert f("deadlock") == Deadlock()
    assert f("fireable(U, T, U)") == Fireable((0, 1))
    assert f("mutex(p, q)") == Atom(Compare(((0, 1), (1, 1)), "<=", 1))
    assert f("p + 2*q <= 1 + q") == Atom(Compare(((0, 1), (1, 1)), "<=", 1))


def test_two_letter_forms_are_sugar() -> None:
    for two in ("AX", "AF", "AG", "EX", "EF", "EG"):
        assert f(f"{two} p > 0") == f(f"{two[0]} {two[1]} p > 0")
    assert f("AG EF p > 0") == All(Globally(Exists(Finally(P))))


def test_precedence() -> None:
    assert f("not p > 0 and q > 0") == And((Not(P), Q))
    assert f("p > 0 or q > 0 and p > 0") == Or((P, And((Q, P))))
    assert f("F p > 0 and q > 0") == And((Finally(P), Q))  # unary operators bind tightest
    assert f("F (p > 0 and q > 0)") == Finally(And((P, Q)))
    # -> is the loosest and right-associative
    assert f("p > 0 -> q > 0 -> p > 0") == Or((Not(P), Or((Not(Q), P))))
    assert f("p > 0 or q > 0 -> p > 0") == Or((Not(Or((P, Q))), P))
    assert f("(p > 0 and q > 0) and p > 0") == And((And((P, Q)), P))
    assert f("(p + q) * 2 >= 1") == Atom(Compare(((0, 2), (1, 2)), ">=", 1))


def test_places_named_like_operators() -> None:
    # An operator word followed by what cannot follow an operator is a place name.
    assert f("F > 0") == place("F")
    assert f("A G F > 0") == All(Globally(place("F")))
    assert f("E F F == 1") == Exists(Finally(place("F", "==", 1)))
    assert f("[A > 0 U W > 0]") == Until(place("A"), place("W"))
    assert f("X(F >= 1)") == Next(place("F", ">=", 1))
    assert f("EF AG + EF <= 1") == Exists(
        Finally(Atom(Compare(((PLACES.index("AG"), 1), (PLACES.index("EF"), 1)), "<=", 1)))
    )
    assert f("deadlock > 0 or deadlock") == Or((place("deadlock"), Deadlock()))
    assert f("deadlock -> fireable > 0") == Or((Not(Deadlock()), place("fireable")))
    assert f("fireable(F, A)") == Fireable((2, 3))
    assert f("G - F < 0") == Atom(Compare(((4, -1), (5, 1)), "<", 0))


def test_place_named_f_in_a_model() -> None:
    net = pnl.loads(
        """net N {
            place F = 1, G, A;
            transition U: F -> G;
            property a: ctl AG (F + G == 1);
            property b: ltl G (F > 0 -> F G > 0);
            property c: ctl E [F == 1 U fireable(U)];
            property d: invariant F + G <= 1;
        }"""
    )
    a, b, c, d = net.properties
    assert a.formula == All(Globally(Atom(Compare(((0, 1), (1, 1)), "==", 1))))
    fp, gp = Atom(Compare(((0, 1),), ">", 0)), Atom(Compare(((1, 1),), ">", 0))
    assert b.formula == All(Globally(Or((Not(fp), Finally(gp)))))
    assert c.formula == Exists(Until(Atom(Compare(((0, 1),), "==", 1)), Fireable((0,))))
    assert d.kind is PropertyKind.INVARIANT


# ---------------------------------------------------------------- queries


def test_query_logic() -> None:
    q = parse_query("AG EF p > 0", NET)
    assert (q.logic, q.formula, q.id) == ("ctl", All(Globally(Exists(Finally(P)))), "AG EF p > 0")
    q = parse_query("G (p > 0 -> F q > 0)", NET, query_id="resp")
    assert (q.logic, q.id) == ("ltl", "resp")
    assert q.formula == All(Globally(Or((Not(P), Finally(Q)))))
    assert parse_query("A G F p > 0", NET).formula == All(Globally(Finally(P)))
    assert parse_query("AG p > 0", NET).logic == "ctl"
    assert parse_query("AG p > 0", NET, logic="ltl").logic == "ltl"
    assert parse_query("p > 0", NET).logic == "ctl"
    assert parse_query("p > 0", NET, logic="ltl").formula == All(P)
    assert q.origin is not None and str(q.origin) == "--query:1:1"


def test_query_errors_are_located() -> None:
    assert parse_query("AG (p > 0 and F q > 0)", NET).logic == "ltl"  # not CTL, but LTL
    lines = errors("AG (p > 0 and F q > 0)", logic="ctl")
    assert lines[0].startswith("--query:1:15: error: temporal operator 'F' without a path")
    assert lines[1] == "    AG (p > 0 and F q > 0)"
    assert lines[2] == "                  ^"
    lines = errors("A G E F p > 0", logic="ltl")
    assert lines[0].startswith("--query:1:5: error: path quantifier 'E' inside an LTL formula")
    assert errors("E (F p > 0 or G q > 0)")[0].startswith(
        "--query:1:1: error: 'E' must be followed by a temporal operator"
    )
    assert errors("A E F p > 0")[0].startswith("--query:1:1: error:")
    lines = errors("AG (p > 0 and")
    assert lines[0].startswith("--query:1:14: error: syntax error: unexpected end of file")
    lines = errors("EF (nope > 0 or fireable(T9, U) or p*q > 1)", source_name="q")
    heads = [ln for ln in lines if ": error: " in ln]
    assert heads[0] == "q:1:5: error: unknown place 'nope' in net N"
    assert heads[1].startswith("q:1:26: error: unknown transition 'T9' in net N")
    assert "must be linear" in heads[2]
    with pytest.raises(ValueError):
        parse_query("p > 0", NET, logic="reachability")


# ---------------------------------------------------------------- .pnl properties

MODEL = """
subnet Worker() {
    port shared idle;
    place busy;
    transition WORK: idle -> busy;
    transition DONE: busy -> idle;
    property back: ctl AG (busy > 0 -> AF idle > 0);
    property live: ltl G F fireable(WORK, DONE);
}
net Top {
    place idle = 2, done;
    instance w1 = Worker(idle = idle);
    instance w2 = Worker(idle = idle);
    transition FIN: idle -> done;
    property home: ctl AG EF idle == 2;
    property resp: ltl A G (w1.busy > 0 -> F fireable(w1.DONE, FIN));
    property free: deadlock_free;
    property safe: invariant mutex(w1.busy, w2.busy);
    property fin: reachable done == 1;
    property small: bound w1.busy + w2.busy <= 2;
    final finished: done == 1;
    final finished2: done == 2;
}
"""


def test_pnl_ctl_and_ltl_properties() -> None:
    net = pnl.loads(MODEL, "m.pnl")
    props = {p.name: p for p in net.properties}
    tn = [t.name for t in net.transitions]
    text = {n: formula_text(p.formula, net.place_names, tn) for n, p in props.items() if p.formula}
    assert props["w1.back"].kind is PropertyKind.CTL and props["w1.back"].predicate is None
    assert text["w1.back"] == "A G (not w1.busy > 0 or A F idle > 0)"
    assert props["w2.live"].kind is PropertyKind.LTL
    assert text["w2.live"] == "A G F fireable(w2.WORK, w2.DONE)"
    assert text["home"] == "A G E F idle == 2"
    assert text["resp"] == "A G (not w1.busy > 0 or F fireable(w1.DONE, FIN))"
    assert props["resp"].origin.line == 16


def test_old_forms_get_their_formulas() -> None:
    net = pnl.loads(MODEL, "m.pnl")
    props = {p.name: p for p in net.properties}
    tn = [t.name for t in net.transitions]
    text = {n: formula_text(p.formula, net.place_names, tn) for n, p in props.items() if p.formula}
    assert props["safe"].kind is PropertyKind.INVARIANT and props["safe"].predicate is not None
    assert props["safe"].formula == All(Globally(Atom(props["safe"].predicate)))
    assert text["safe"] == "A G w1.busy + w2.busy <= 1"
    assert text["fin"] == "E F done == 1"
    assert props["small"].kind is PropertyKind.BOUND
    assert text["small"] == "A G w1.busy + w2.busy <= 2"
    assert props["free"].kind is PropertyKind.DEADLOCK_FREE and props["free"].predicate is None
    assert text["free"] == "A G (not deadlock or done == 1 or done == 2)"
    plain = pnl.loads("net N { place a = 1; property d: deadlock_free; }")
    assert plain.properties[0].formula == All(Globally(Not(Deadlock())))


def test_dump_shows_formulas() -> None:
    from pnl.dump import dump

    text = dump(pnl.loads(MODEL, "m.pnl"))
    assert "  home: ctl A G E F idle == 2 @m.pnl:15:14" in text


def _check_errors(text: str) -> list[str]:
    with pytest.raises(PnlError) as e:
        pnl.loads(text, "m.pnl")
    return [ln for ln in e.value.render().splitlines() if ": error: " in ln]


def test_pnl_name_errors_all_at_once() -> None:
    heads = _check_errors(
        """net N {
    place a = 1;
    transition T: a -> a;
    property x: ctl AG (b > 0 or fireable(T, V, a));
    property y: ltl F fireable(w.T);
}"""
    )
    assert heads == [
        "m.pnl:4:25: error: undefined place 'b'",
        "m.pnl:4:46: error: undefined transition 'V'",
        "m.pnl:4:49: error: 'a' is a place, not a transition",
        "m.pnl:5:32: error: undefined transition 'w'",
    ]


def test_pnl_names_inside_instances() -> None:
    heads = _check_errors(
        """subnet S() { place s; transition T: s -> s; }
net N {
    instance i = S();
    property x: ctl EF fireable(i.T2) or EF i.s2 > 0;
}"""
    )
    assert heads == [
        "m.pnl:4:33: error: in 'i.T2': instance 'i' of S has no transition 'T2'",
        "m.pnl:4:45: error: in 'i.s2': instance 'i' of S has no place 's2'",
    ]


def test_pnl_misplaced_operators() -> None:
    heads = _check_errors(
        """net N {
    place a = 1;
    property x: ctl AG F a > 0;
    property y: ltl G E F a > 0;
    property z: ctl A (a > 0);
}"""
    )
    assert heads[0].startswith("m.pnl:3:24: error: temporal operator 'F' without a path")
    assert heads[1].startswith("m.pnl:4:23: error: path quantifier 'E' inside an LTL formula")
    assert heads[2].startswith("m.pnl:5:21: error: 'A' must be followed by a temporal operator")


def test_cli_check_exit_code(tmp_path: object, capsys: pytest.CaptureFixture[str]) -> None:
    from pathlib import Path

    bad = Path(str(tmp_path)) / "bad.pnl"
    bad.write_text("net N { place a; property x: ctl AG EF b > 0; }\n", encoding="utf-8")
    assert main(["check", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "bad.pnl:1:40: error: undefined place 'b'" in err and "^" in err


# ---------------------------------------------------------------- round trip

_cmp = st.builds(
    lambda terms, op, k: Atom(Compare(tuple(sorted(terms.items())), op, k)),
    st.dictionaries(st.integers(0, len(PLACES) - 1), st.integers(-3, 3).filter(bool), max_size=3),
    st.sampled_from(["==", "!=", "<", "<=", ">", ">="]),
    st.integers(-5, 5),
)
_leaf = st.one_of(
    _cmp,
    st.just(Deadlock()),
    st.just(TRUE),
    st.just(FALSE),
    st.sets(st.integers(0, len(TRANSITIONS) - 1), min_size=1, max_size=3).map(
        lambda s: Fireable(tuple(sorted(s)))
    ),
)


def _grow(inner: st.SearchStrategy[Formula]) -> st.SearchStrategy[Formula]:
    pair = st.tuples(inner, inner)
    many = st.lists(inner, min_size=2, max_size=3).map(tuple)
    return st.one_of(
        inner.map(Not),
        many.map(And),
        many.map(Or),
        inner.map(Next),
        inner.map(Finally),
        inner.map(Globally),
        inner.map(All),
        inner.map(Exists),
        pair.map(lambda p: Until(*p)),
        pair.map(lambda p: Release(*p)),
        pair.map(lambda p: WeakUntil(*p)),
    )


FORMULAS = st.recursive(_leaf, _grow, max_leaves=12)


@settings(max_examples=300, deadline=None)
@given(FORMULAS)
def test_formula_text_parses_back(g: Formula) -> None:
    text = formula_text(g, PLACES, TRANSITIONS)
    assert f(text) == g, text


def test_fast_lexer_agrees_with_lark_on_formulas() -> None:
    from pnl.parser import parse
    from pnl.span import Source

    text = MODEL + "net More { place a; property e: ctl E [a > 0 W not deadlock] <-> true; }"
    fast = parse(Source("m.pnl", text))
    assert parse(Source("m.pnl", text), reference=True) == fast


def test_flat_pnl_writer_keeps_formulas() -> None:
    from pnl.compiler.formats.pnl_writer import write_pnl

    net = pnl.loads(MODEL, "m.pnl")
    again = pnl.loads(write_pnl(net), "flat.pnl")
    assert [p.formula for p in again.properties] == [p.formula for p in net.properties]
    assert [p.kind for p in again.properties] == [p.kind for p in net.properties]


def test_quoted_names() -> None:
    b = NetBuilder("N")
    b.place("P-wait_0", 1)
    b.place("not", 0)
    b.transition("t6.3", {"P-wait_0": 1}, {"not": 1})
    net = b.build()
    q = parse_query('AG ("P-wait_0" + 2*"not" <= 1 or fireable("t6.3"))', net)
    expected = Or((Atom(Compare(((0, 1), (1, 2)), "<=", 1)), Fireable((0,))))
    assert q.formula == All(Globally(expected))
    assert formula_text(q.formula, net.place_names, ["t6.3"]) == (
        'A G ("P-wait_0" + 2*"not" <= 1 or fireable("t6.3"))'
    )
    with pytest.raises(PnlError, match="unknown transition 't6.4'"):
        parse_query('EF fireable("t6.4")', net)


@pytest.mark.parametrize(
    "model, exam",
    [
        ("Eratosthenes-PT-010", "ReachabilityFireability"),  # transitions named t6.3
        ("LamportFastMutEx-PT-2", "LTLCardinality"),  # places named P-wait_0_1
        ("Kanban-PT-00005", "CTLCardinality"),
    ],
)
def test_mcc_formulas_as_text_parse_back(corpus: object, model: str, exam: str) -> None:
    from pathlib import Path

    from pnl.compiler.formats.mcc_xml import read_properties
    from pnl.compiler.formats.pnml_read import read_pnml_ids

    d = Path(str(corpus)) / "mcc" / model
    net, ids = read_pnml_ids(str(d / "model.pnml"))
    tn = [t.name for t in net.transitions]
    for q in read_properties(d / f"{exam}.xml", net, ids):
        assert q.formula is not None
        assert formula_from_text(formula_text(q.formula, net.place_names, tn), net) == q.formula


def test_property_query() -> None:
    from pnl.formula import property_query

    net = pnl.loads(MODEL, "m.pnl")
    qs = {p.name: property_query(p) for p in net.properties}
    assert qs["home"].logic == "ctl" and qs["resp"].logic == "ltl"
    assert {qs[n].logic for n in ("free", "safe", "fin", "small")} == {"reachability"}
    assert (
        qs["home"].formula == net.properties[[p.name for p in net.properties].index("home")].formula
    )
    assert qs["fin"].origin is not None and qs["fin"].origin.line == 19


def test_compiled_ir_keeps_formulas() -> None:
    from pnl.irjson import net_to_json
    from pnl.irjson_read import loads_net_json

    other = "net M { place a; transition T: a -> a; property m: ctl E [a > 0 R deadlock]; }"
    for text in (MODEL, other.replace("R deadlock]", "W not fireable(T)] or false")):
        net = pnl.loads(text)
        assert all(p.formula is not None for p in net.properties)
        assert loads_net_json(net_to_json(net)) == net


def _quantifier_free(g: Formula) -> bool:
    from pnl.temporal import walk

    return not any(isinstance(x, All | Exists) for x in walk(g))


@settings(max_examples=300, deadline=None)
@given(FORMULAS)
def test_query_logic_agrees_with_the_tree_checks(g: Formula) -> None:
    from pnl.temporal import is_ctl, is_ltl

    text = formula_text(g, PLACES, TRANSITIONS)
    if is_ctl(g):
        q = parse_query(text, NET)
        assert (q.logic, q.formula) == ("ctl", g)
    elif is_ltl(g) or _quantifier_free(g):
        q = parse_query(text, NET)
        assert q.logic == "ltl" and q.formula == (g if isinstance(g, All) else All(g))
        assert is_ltl(q.formula)
    else:
        with pytest.raises(PnlError):
            parse_query(text, NET)
    for logic, check in (("ctl", is_ctl), ("ltl", is_ltl)):
        try:
            q = parse_query(text, NET, logic=logic)
        except PnlError:
            assert not check(g if logic == "ctl" or isinstance(g, All) else All(g))
        else:
            assert check(q.formula)
