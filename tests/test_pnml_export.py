"""``pnlc export`` says the same net to every tool: a deliberately plain PNML reader written
here (core PNML and ``type="inhibitor"`` only; ``<toolspecific>`` ignored; every other arc an
ordinary arc) and a plain breadth-first search must find the markings (on pnl's places), the
edges and the dead markings of ``pnlc verify --untimed`` (and, with ``--timed-abstraction``,
of ``pnlc verify``); the MCC property file asks the questions pnl answers."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from collections import Counter
from collections.abc import Callable
from pathlib import Path

import pytest
from builders import Shape, fixed, nets
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import pnl
from pnl.build import NetBuilder
from pnl.cli import main
from pnl.compiler.analysis.verify import Options, Report, verify
from pnl.compiler.formats.mcc_write import write_mcc_properties
from pnl.compiler.formats.pnml_encode import PlainNet, encode
from pnl.compiler.formats.pnml_read import loads_pnml
from pnl.compiler.formats.pnml_write import DIALECTS, write_pnml
from pnl.frontend import is_library
from pnl.ir import IMMEDIATE, HostRole, Net, Predicate, Timing, TimingKind

ROOT = Path(__file__).resolve().parent.parent
Marking = tuple[int, ...]


# ---------------------------------------------------------------- the plain reader and search


def _loc(tag: str) -> str:
    return tag.rsplit("}", 1)[-1]


def _sub(el: ET.Element, name: str) -> ET.Element | None:
    return next((c for c in el if _loc(c.tag) == name), None)


def _text(el: ET.Element | None, default: str) -> str:
    t = None if el is None else _sub(el, "text")
    return default if t is None or t.text is None else t.text.strip()


class Plain:
    """A P/T net with inhibitor arcs as a tool that knows nothing of pnl reads it."""

    def __init__(self, text: str) -> None:
        net = next(c for c in ET.fromstring(text) if _loc(c.tag) == "net")
        page = _sub(net, "page")
        assert page is not None
        self.places: list[str] = []
        self.m0: list[int] = []
        self.names: list[str] = []
        pix: dict[str, int] = {}
        tix: dict[str, int] = {}
        arcs: list[ET.Element] = []
        for el in page:
            tag = _loc(el.tag)
            if tag == "place":
                pix[el.attrib["id"]] = len(self.places)
                self.places.append(_text(_sub(el, "name"), el.attrib["id"]))
                self.m0.append(int(_text(_sub(el, "initialMarking"), "0")))
            elif tag == "transition":
                tix[el.attrib["id"]] = len(self.names)
                self.names.append(_text(_sub(el, "name"), el.attrib["id"]))
            elif tag == "arc":
                arcs.append(el)
        self.pre: list[dict[int, int]] = [{} for _ in self.names]
        self.post: list[dict[int, int]] = [{} for _ in self.names]
        self.inh: list[dict[int, int]] = [{} for _ in self.names]
        for a in arcs:
            w = int(_text(_sub(a, "inscription"), "1"))
            s, d = a.attrib["source"], a.attrib["target"]
            if a.get("type") == "inhibitor":
                self.inh[tix[d]][pix[s]] = w
            elif s in pix:
                self.pre[tix[d]][pix[s]] = self.pre[tix[d]].get(pix[s], 0) + w
            else:
                self.post[tix[s]][pix[d]] = self.post[tix[s]].get(pix[d], 0) + w

    def explore(
        self, limit: int
    ) -> tuple[set[Marking], list[tuple[Marking, str, Marking]], set[Marking]]:
        start = tuple(self.m0)
        seen = {start}
        todo = [start]
        edges: list[tuple[Marking, str, Marking]] = []
        dead: set[Marking] = set()
        while todo:
            m = todo.pop()
            fired = False
            for t, name in enumerate(self.names):
                if any(m[p] < w for p, w in self.pre[t].items()):
                    continue
                if any(m[p] >= w for p, w in self.inh[t].items()):
                    continue
                n = list(m)
                for p, w in self.pre[t].items():
                    n[p] -= w
                for p, w in self.post[t].items():
                    n[p] += w
                mm = tuple(n)
                fired = True
                edges.append((m, name, mm))
                if mm not in seen:
                    seen.add(mm)
                    todo.append(mm)
                    assert len(seen) <= limit, "the plain net is larger than pnl's"
            if not fired:
                dead.add(m)
        return seen, edges, dead


def _pnl_space(
    r: Report,
) -> tuple[set[Marking], Counter[tuple[Marking, str, Marking]], set[Marking]]:
    ss = r.space
    assert ss.complete and ss.edges is not None
    dense = ss.markings
    ms = [tuple(int(v) for v in row) for row in dense]
    names = [t.name for t in r.abstraction.net.transitions]
    src, dst, tr = ss.edges
    edges = Counter(
        (ms[int(s)], names[int(t)], ms[int(d)]) for s, d, t in zip(src, dst, tr, strict=True)
    )
    return set(ms), edges, {ms[int(i)] for i in ss.dead}


def _agree(
    net: Net, timed: bool, max_states: int = 20_000
) -> tuple[Plain, Report, dict[Marking, Marking]]:
    """Export, read plainly, explore; assert the spaces are pnl's.  Returns the plain net, pnl's
    report and the projection of the plain markings onto pnl's places."""
    opts = Options(
        untimed=not timed,
        max_states=max_states,
        invariant_timeout=0.2,
        coverability_nodes=500,
        track_all_places=True,  # the export keeps output counters: it is the whole net
    )
    r = verify(net, opts)
    assume(r.space.complete)
    text, _ = write_pnml(net, timed_abstraction=timed)
    plain = Plain(text)
    anames = r.abstraction.net.place_names
    cols = [plain.places.index(n) for n in anames]
    states, edges, dead = plain.explore(max(1, r.space.n_states))

    def proj(m: Marking) -> Marking:
        return tuple(m[c] for c in cols)

    p_states, p_edges, p_dead = _pnl_space(r)
    projected = {m: proj(m) for m in states}
    assert len(set(projected.values())) == len(states)  # the extra places are determined
    assert set(projected.values()) == p_states
    assert Counter((proj(a), t, proj(b)) for a, t, b in edges) == p_edges
    assert {proj(m) for m in dead} == p_dead
    return plain, r, projected


# ---------------------------------------------------------------- shipped models

MODELS = sorted(
    str(p.relative_to(ROOT))
    for p in (ROOT / "models").rglob("*.pnl")
    if not is_library(p)  # a library of subnets has no root net
)
# State spaces of pnlc verify --untimed / pnlc verify (see `pnlc verify --format json`): the
# large ones are checked by bench/bench_pnml_export.py, not here (robot3: 2.8M timed states).
LARGE_UNTIMED = {
    "models/dual_arm/robot3.pnl",  # 116,688
    "models/dual_arm/robot4.pnl",  # 222,768
    "models/dual_arm/naive/robot3_no_parking.pnl",  # 34,680
    "models/dual_arm/two_cells.pnl",  # two Robot 3 cells: about their product
}
LARGE_TIMED = LARGE_UNTIMED | {
    "models/dual_arm/robot2.pnl",  # 9,988
    "models/dual_arm/robot2_zones.pnl",  # 31,892
}


def test_the_shipped_models_are_all_listed() -> None:
    assert "models/dual_arm/robot3.pnl" in MODELS and len(MODELS) >= 9


@pytest.mark.parametrize("path", MODELS)
@pytest.mark.parametrize("timed", [False, True], ids=["untimed", "timed-abstraction"])
def test_shipped_model_reads_the_same_plainly(path: str, timed: bool) -> None:
    if path in (LARGE_TIMED if timed else LARGE_UNTIMED):
        pytest.skip("state space too large for a test (bench/bench_pnml_export.py)")
    net = pnl.load(str(ROOT / path))
    plain, r, projected = _agree(net, timed, 10_000)
    if not timed:
        _check_mcc(net, plain, r, projected)


# ---------------------------------------------------------------- the MCC questions


def _mcc_eval(
    el: ET.Element, pix: dict[str, int], m: Marking, dead: bool
) -> bool | int:  # a state formula (or an integer expression) in one marking
    tag = _loc(el.tag)
    kids = list(el)
    if tag == "deadlock":
        return dead
    if tag == "negation":
        return not _mcc_eval(kids[0], pix, m, dead)
    if tag == "conjunction":
        return all(_mcc_eval(k, pix, m, dead) for k in kids)
    if tag == "disjunction":
        return any(_mcc_eval(k, pix, m, dead) for k in kids)
    if tag == "integer-le":
        a, b = (_mcc_eval(k, pix, m, dead) for k in kids)
        return int(a) <= int(b)
    if tag == "integer-constant":
        return int(el.text or "0")
    if tag == "tokens-count":
        return sum(m[pix[(k.text or "").strip()]] for k in kids)
    raise AssertionError(f"unexpected MCC element {tag}")


def _check_mcc(net: Net, plain: Plain, r: Report, projected: dict[Marking, Marking]) -> None:
    xml, ids, skipped = write_mcc_properties(net)
    assert not skipped
    root = ET.fromstring(xml)
    pix = {f"p{i}": i for i in range(len(plain.places))}
    states, _, dead = plain.explore(len(projected))
    verdicts = {name: v.status for name, _, v in r.properties}
    got = []
    for prop in root:
        pid = next(c for c in prop if _loc(c.tag) == "id").text or ""
        formula = next(c for c in prop if _loc(c.tag) == "formula")
        quant = formula[0]
        body = quant[0][0]
        values = [bool(_mcc_eval(body, pix, m, m in dead)) for m in states]
        truth = all(values) if _loc(quant.tag) == "all-paths" else any(values)
        assert _loc(quant[0].tag) == ("globally" if _loc(quant.tag) == "all-paths" else "finally")
        got.append(pid)
        if pid in verdicts:
            assert (verdicts[pid] == "holds") == truth, pid
        else:  # the added deadlock question: true iff pnl finds no dead non-final marking
            assert pid == "deadlock_free"
            assert (r.deadlock_free.status != "violated") == truth
    assert got == ids
    assert {p.name for p in net.properties} <= set(ids)


def test_mcc_file_from_the_cli(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out, props = tmp_path / "m.pnml", tmp_path / "m.xml"
    model = str(ROOT / "models" / "pcb_assembly.pnl")
    assert (
        main(["export", model, "-o", str(out), "--properties", str(props), "--format", "json"]) == 0
    )
    report = json.loads(capsys.readouterr().out)
    # the model declares its deadlock question (no_deadlock): no extra one is added
    assert report["properties"]["ids"] == [p.name for p in pnl.load(model).properties]
    assert not any(x["kind"] == "property" for x in report["not_seen"])
    kinds = {(x["element"], x["kind"]) for x in report["not_seen"]}
    assert ("transition PICKING", "timing") in kinds and ("place END_OF_FILE", "host") in kinds
    root = ET.fromstring(props.read_text())
    assert _loc(root.tag) == "property-set"


def test_unsupported_comparison_is_reported_not_guessed(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    src = tmp_path / "m.pnl"
    src.write_text(
        "net M { place A = 1, B; transition T: A -> B; property p: invariant A - B <= 1; }\n"
    )
    assert (
        main(
            [
                "export",
                str(src),
                "-o",
                str(tmp_path / "m.pnml"),
                "--properties",
                str(tmp_path / "m.xml"),
            ]
        )
        == 0
    )
    err = capsys.readouterr().err
    assert "not written" in err and "property p" in err
    assert "<id>p</id>" not in (tmp_path / "m.xml").read_text()


def test_unwritable_output_is_an_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("")
    out = str(blocker / "x.pnml")  # a folder that is a file
    assert main(["export", str(ROOT / "models" / "philosophers.pnl"), "-o", out, "-q"]) == 2
    assert "cannot write" in capsys.readouterr().err


def test_json_needs_an_output_file(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["export", str(ROOT / "models" / "philosophers.pnl"), "--format", "json"]) == 2


# ---------------------------------------------------------------- random nets


NETS = nets(
    Shape(
        place_names=("P{i}",),
        places=(1, 4),
        transitions=(1, 4),
        capacities=(None, 3),
        above_initial=(0, 1),
        hosts=(HostRole.NONE, HostRole.NONE, HostRole.INPUT, HostRole.OUTPUT),
        pre=(0, 2),
        pre_weights=(1, 2, 3),
        post=(0, 2),
        inhibit=(0, 2),
        inhibit_weights=(1, 2, 3),
        read=(0, 2),
        read_weights=(1, 2, 3),
        timings=(IMMEDIATE, fixed(2)),
    )
)
"""Little nets with host places, capacities (some full from the start), weighted input,
output, inhibitor and read arcs, immediate and fixed-delay transitions."""


@settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(NETS, st.booleans())
def test_random_net_reads_the_same_plainly(net: Net, timed: bool) -> None:
    _agree(net, timed, 400)


@settings(max_examples=60, deadline=None)
@given(NETS, st.sampled_from(sorted(DIALECTS)), st.booleans())
def test_every_dialect_reads_back(net: Net, dialect: str, timed: bool) -> None:
    text, _ = write_pnml(net, dialect, timed)
    back = loads_pnml(text)
    if not timed:  # the default export restores the model
        assert [(p.name, p.initial, p.capacity, p.host) for p in back.places] == [
            (p.name, p.initial, p.capacity, p.host) for p in net.places
        ]
        assert [(t.pre, t.post, t.inhibit, t.read, t.timing) for t in back.transitions] == [
            (t.pre, t.post, t.inhibit, t.read, t.timing) for t in net.transitions
        ]
    else:  # the timed abstraction comes back as the abstraction (its capacities restored)
        from pnl.compiler.analysis.abstraction import abstract

        abs_net = abstract(net).net
        assert [(p.name, p.capacity) for p in back.places] == [
            (p.name, p.capacity) for p in abs_net.places
        ]
        moves = [t for t in abs_net.transitions if not t.name.startswith("host:")]
        assert [(t.name, t.pre, t.post, t.inhibit, t.read) for t in back.transitions] == [
            (t.name, t.pre, t.post, t.inhibit, t.read) for t in moves
        ]


# ---------------------------------------------------------------- the encodings, case by case

Check = Callable[[int], bool]


@pytest.mark.parametrize(
    "c, w, r, inhibitor_arc",
    [
        (0, 2, 0, False),
        (1, 2, 0, False),
        (2, 1, 0, False),
        (2, 2, 0, False),
        (1, 0, 2, False),
        (0, 1, 3, False),
        (2, 3, 1, True),
    ],
)
def test_capacity_and_read_encoding_matches_the_firing_rule(
    c: int, w: int, r: int, inhibitor_arc: bool
) -> None:
    """Every marking 0..3 of a capacity-3 place: the plain net enables and moves exactly as
    :func:`pnl.firing.is_enabled` / :func:`pnl.firing.fire` do (net effect <= 0 included)."""
    from pnl.firing import capacities, fire, is_enabled

    for m0 in range(4):
        b = NetBuilder("n")
        b.place("P", m0, capacity=3)
        b.transition(
            "T",
            pre={"P": c} if c else None,
            post={"P": w} if w else None,
            read={"P": r} if r else None,
            inhibit={"P": 3} if inhibitor_arc else None,
        )
        net = b.build()
        e = encode(net)
        plain = Plain(write_pnml(net)[0])
        assert len(e.complement) == 1
        m = (m0, 3 - m0)
        t = net.transitions[0]
        enabled = is_enabled(t, (m0,), capacities(net))
        p_en = all(m[p] >= v for p, v in plain.pre[0].items()) and all(
            m[p] < v for p, v in plain.inh[0].items()
        )
        assert p_en == enabled, (m0, c, w, r)
        if enabled:
            n = list(m)
            for p, v in plain.pre[0].items():
                n[p] -= v
            for p, v in plain.post[0].items():
                n[p] += v
            assert n[0] == fire(t, (m0,))[0] and n[1] == 3 - n[0]


def test_overflowing_delivery_falls_back_to_inhibitor_arcs() -> None:
    """A transition delivered without a capacity check (``uncapped``) can push a place past its
    capacity; then the checks are inhibitor arcs, which stay exact beyond the capacity."""
    b = NetBuilder("n")
    b.place("P", 0, capacity=1)
    b.place("Q", 1)
    b.transition("fill", pre={"Q": 1}, post={"P": 2, "Q": 1})
    b.transition("use", pre={"P": 1}, post={"P": 1})  # needs m(P) - 1 + 1 <= 1
    e = encode(b.build(), uncapped={0})
    assert not e.complement and e.fallback == {0}
    check = [a for a in e.arcs if a.role == "capacity"]
    assert [(a.transition, a.kind, a.weight) for a in check] == [(1, "inhibitor", 2)]


def _plain_of(e: PlainNet) -> Plain:
    """The plain net of an encoding, without going through XML."""
    pl = Plain.__new__(Plain)
    pl.places = [p.name for p in e.places]
    pl.m0 = [p.initial for p in e.places]
    pl.names = [t.name for t in e.net.transitions]
    pl.pre = [{} for _ in pl.names]
    pl.post = [{} for _ in pl.names]
    pl.inh = [{} for _ in pl.names]
    for a in e.arcs:
        {"input": pl.pre, "output": pl.post, "inhibitor": pl.inh}[a.kind][a.transition][a.place] = (
            a.weight
        )
    return pl


@settings(max_examples=150, deadline=None)
@given(NETS, st.data())
def test_encoding_is_exact_with_unchecked_transitions(net: Net, data: st.DataObject) -> None:
    """Any set of transitions delivered without the capacity check (the verifier's
    ``uncapped``): the plain net moves exactly as :mod:`pnl.firing` with those checks skipped,
    whether a place gets a complement or the inhibitor fallback."""
    from pnl.firing import capacities, fire, is_enabled

    uncapped = data.draw(st.sets(st.sampled_from(range(len(net.transitions)))))
    e = encode(net, uncapped)
    caps = capacities(net)
    start = net.initial_marking()
    seen, todo = {start}, [start]
    ref: Counter[tuple[Marking, str, Marking]] = Counter()
    while todo and len(seen) < 300:
        m = todo.pop()
        for t in net.transitions:
            if is_enabled(t, m, None if t.index in uncapped else caps):
                n = fire(t, m)
                ref[(m, t.name, n)] += 1
                if n not in seen:
                    seen.add(n)
                    todo.append(n)
    assume(not todo)
    states, edges, _ = _plain_of(e).explore(len(seen))
    k = len(net.places)
    assert {m[:k] for m in states} == seen
    assert Counter((a[:k], t, b[:k]) for a, t, b in edges) == ref


# ---------------------------------------------------------------- pm4py reads the export

pm4py_models = [m for m in MODELS if "dual_arm" not in m]


@pytest.mark.parametrize("path", pm4py_models)
def test_pm4py_reads_the_export(path: str, tmp_path: Path) -> None:
    pm4py = pytest.importorskip("pm4py")
    from pm4py.objects.petri_net.utils.reachability_graph import construct_reachability_graph

    net = pnl.load(str(ROOT / path))
    text, _ = write_pnml(net, "pm4py")
    if "inhibitor" in text:
        pytest.skip("the pm4py peer test covers the inhibitor-free exports")
    f = tmp_path / "x.pnml"
    f.write_text(text)
    pn, m0, _ = pm4py.read_pnml(str(f))
    ts = construct_reachability_graph(pn, m0)
    r = verify(net, Options(untimed=True, track_all_places=True))
    assert r.space.complete and len(ts.states) == r.states
    assert len(ts.transitions) == r.edges


def test_pm4py_is_asked_something() -> None:
    assert any(
        "inhibitor" not in write_pnml(pnl.load(str(ROOT / m)), "pm4py")[0] for m in pm4py_models
    )


# ---------------------------------------------------------------- the MCC file read back

mcc_xml = pytest.importorskip("pnl.compiler.formats.mcc_xml")


def _holds(f: object, m: Marking, dead: bool) -> bool:
    """A state formula of :mod:`pnl.temporal` in one marking."""
    from pnl import temporal as T
    from pnl.ir import evaluate

    if isinstance(f, T.Atom):
        return evaluate(f.pred, m)
    if isinstance(f, T.Deadlock):
        return dead
    if isinstance(f, T.Const):
        return f.value
    if isinstance(f, T.Not):
        return not _holds(f.item, m, dead)
    if isinstance(f, T.And):
        return all(_holds(i, m, dead) for i in f.items)
    assert isinstance(f, T.Or), f
    return any(_holds(i, m, dead) for i in f.items)


@pytest.mark.parametrize("path", [m for m in MODELS if m not in LARGE_UNTIMED])
def test_mcc_reader_reads_the_questions_back(path: str, tmp_path: Path) -> None:
    """The MCC reader (``pnl.compiler.formats.mcc_xml``) reads the exported questions, against the
    exported net, and they have pnl's answers on pnl's state space."""
    from pnl import temporal as T
    from pnl.compiler.formats.pnml_read import read_pnml_ids

    net = pnl.load(str(ROOT / path))
    (tmp_path / "x.pnml").write_text(write_pnml(net)[0])
    xml, ids, _ = write_mcc_properties(net)
    (tmp_path / "x.xml").write_text(xml)
    back, pnml_ids = read_pnml_ids(str(tmp_path / "x.pnml"))
    queries = mcc_xml.read_properties(tmp_path / "x.xml", back, pnml_ids)
    assert [q.id for q in queries] == ids
    r = verify(net, Options(untimed=True, track_all_places=True))
    states, _, dead = _pnl_space(r)
    verdicts = {name: v.status for name, _, v in r.properties}
    for q in queries:
        f = q.formula
        if isinstance(f, T.All):
            assert isinstance(f.path, T.Globally)
            truth = all(_holds(f.path.item, m, m in dead) for m in states)
        else:
            assert isinstance(f, T.Exists) and isinstance(f.path, T.Finally)
            truth = any(_holds(f.path.item, m, m in dead) for m in states)
        if q.id in verdicts:
            assert (verdicts[q.id] == "holds") == truth, q.id
        else:
            assert (r.deadlock_free.status != "violated") == truth


@st.composite
def predicates(draw: st.DrawFn, n: int) -> Predicate:
    from pnl.ir import And, BoolConst, Compare, Not, Or

    if draw(st.integers(0, 3)) == 0:
        kind = draw(st.sampled_from(["and", "or", "not", "const"]))
        if kind == "const":
            return BoolConst(draw(st.booleans()))
        if kind == "not":
            return Not(draw(predicates(n)))
        items = tuple(draw(st.lists(predicates(n), min_size=0, max_size=3)))
        return And(items) if kind == "and" else Or(items)
    coefs = draw(
        st.dictionaries(st.integers(0, n - 1), st.sampled_from([-2, -1, 1, 3]), max_size=3)
    )
    return Compare(
        tuple(sorted(coefs.items())),
        draw(st.sampled_from(["==", "!=", "<", "<=", ">", ">="])),
        draw(st.integers(-3, 4)),
    )


@settings(max_examples=100, deadline=None)
@given(st.data())
def test_mcc_atoms_mean_the_predicate(data: st.DataObject) -> None:
    """Every comparison and connective is written so that the MCC reader gets back a formula
    true in exactly the markings where the model's predicate is (or is reported unwritten)."""
    from pnl.ir import Property, PropertyKind, evaluate
    from pnl.span import NO_SPAN

    b = NetBuilder("n")
    for i in range(3):
        b.place(f"P{i}")
    pred = data.draw(predicates(3))
    kind = data.draw(st.sampled_from([PropertyKind.INVARIANT, PropertyKind.REACHABLE]))
    b.properties.append(Property("q", kind, pred, NO_SPAN))
    net = b.build()
    xml, ids, skipped = write_mcc_properties(net)
    if skipped:
        assert ids == ["deadlock_free"] and "both sides" in skipped[0]
        return
    q = mcc_xml.loads_properties(xml, net, {f"p{i}": f"P{i}" for i in range(3)})[0]
    body = q.formula.path.item  # A G body or E F body
    for m in data.draw(st.lists(st.tuples(*[st.integers(0, 5)] * 3), min_size=1, max_size=20)):
        assert _holds(body, m, False) == evaluate(pred, m)


def test_mcc_temporal_operators_without_r_and_w() -> None:
    """CTL/LTL properties: R and W are rewritten (MCC has neither) and read back as such."""
    from pnl import temporal as T
    from pnl.ir import Compare, Property, PropertyKind
    from pnl.span import NO_SPAN

    b = NetBuilder("n")
    b.place("A", 1)
    b.place("B")
    b.transition("T", pre={"A": 1}, post={"B": 1}, timing=Timing(TimingKind.FIXED, delay=2))
    a, bb = T.Atom(Compare(((0, 1),), ">=", 1)), T.Atom(Compare(((1, 1),), ">=", 1))
    forms: dict[str, tuple[PropertyKind, T.Formula]] = {
        "r": (PropertyKind.CTL, T.All(T.Release(a, bb))),
        "w": (PropertyKind.CTL, T.Exists(T.WeakUntil(a, bb))),
        "fire": (PropertyKind.LTL, T.All(T.Globally(T.Fireable((0,))))),
    }
    for name, (kind, f) in forms.items():
        b.properties.append(Property(name, kind, None, NO_SPAN, f))
    net = b.build()
    for timed in (False, True):
        xml, ids, skipped = write_mcc_properties(net, timed)
        assert not skipped and ids == ["r", "w", "fire", "deadlock_free"]
        text, _ = write_pnml(net, timed_abstraction=timed)
        plain = Plain(text)
        fire_id = "t0"
        assert f"<transition>{fire_id}</transition>" in xml
        assert plain.names[0] == ("T:start" if timed else "T")
        assert "release" not in xml and "weak" not in xml
        ids_back = {"p0": "A", "p1": "B", "t0": "T"}  # t0 is T, or T:start which fires T
        q = {x.id: x.formula for x in mcc_xml.loads_properties(xml, net, ids_back)}
        assert q["r"] == T.Not(T.Exists(T.Until(T.Not(a), T.Not(bb))))
        assert q["w"] == T.Or((T.Exists(T.Until(a, bb)), T.Exists(T.Globally(a))))
        assert q["fire"] == T.All(T.Globally(T.Fireable((0,))))


@pytest.mark.parametrize("path", MODELS)
def test_no_arc_needs_more_than_the_core_and_inhibitors(path: str) -> None:
    """Every model, robot3 included: no ``type="read"`` arc (a tool reading it as an ordinary
    arc would explore another net), only ordinary and inhibitor arcs."""
    net = pnl.load(str(ROOT / path))
    for timed in (False, True):
        root = ET.fromstring(write_pnml(net, timed_abstraction=timed)[0])
        types = {a.get("type") for a in root.iter() if _loc(a.tag) == "arc"}
        assert types <= {"normal", "inhibitor"}
    if any(t.read for t in net.transitions):
        assert 'type="read"' not in write_pnml(net)[0]


def test_pm4py_dialect_reports_weighted_inhibitors(tmp_path: Path) -> None:
    b = NetBuilder("n")
    b.place("A", 1)
    b.place("B")
    b.transition("T", pre={"A": 1}, post={"B": 1}, inhibit={"B": 2})
    b.transition("U", pre={"B": 1}, inhibit={"A": 1})
    net = b.build()
    _, losses = write_pnml(net, "pm4py")
    assert [(x.element, x.kind, x.value) for x in losses] == [
        ("arc B -o T", "inhibitor weight", "2")
    ]
    assert write_pnml(net, "tapaal")[1] == []
    # and every dialect reads back as the same net
    for d in DIALECTS:
        back = loads_pnml(write_pnml(net, d)[0])
        assert [t.inhibit for t in back.transitions] == [((1, 2),), ((0, 1),)]


def _tapaal_rows() -> list[dict[str, str]]:
    import csv

    from conftest import CORPUS

    path = CORPUS / "tapaal" / "ANSWERS.tsv"
    if not path.is_file():
        return []
    with path.open() as fh:
        rows = [r for r in csv.DictReader(fh, delimiter="\t") if r["folder"] == "verified"]
    return [r for r in rows if int(r["states"]) <= 5_000]


@pytest.mark.parametrize("row", _tapaal_rows(), ids=lambda r: r["net"])
def test_published_nets_survive_the_export(row: dict[str, str]) -> None:
    """TAPAAL's test nets (inhibitor arcs, weights), read by pnl and exported again: the plain
    reader finds the published numbers of markings, edges and dead markings."""
    from conftest import CORPUS

    from pnl.compiler.formats.pnml_read import load_pnml

    net = load_pnml(str(CORPUS / "tapaal" / row["folder"] / row["net"] / "model.pnml"))
    states, edges, dead = Plain(write_pnml(net)[0]).explore(int(row["states"]))
    assert (len(states), len(edges), len(dead)) == (
        int(row["states"]),
        int(row["rg_edges"]),
        int(row["deadlock_markings"]),
    )
