"""The query engine (:mod:`pnl.compiler.analysis.query`) and ``pnlc verify --query/--queries``."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import pnl
from pnl.build import NetBuilder
from pnl.cli import main
from pnl.compiler.analysis.abstraction import abstract
from pnl.compiler.analysis.atoms import AtomContext
from pnl.compiler.analysis.query import QueryOptions, check_queries, starts_of
from pnl.compiler.analysis.reach import ReachGoal, search
from pnl.compiler.analysis.statespace import compile_net
from pnl.compiler.analysis.verify import replay, verify
from pnl.compiler.formats.mcc_oracle import oracle_path, read_oracle
from pnl.formula import parse_query
from pnl.ir import Compare, Net, Timing, TimingKind
from pnl.temporal import Atom, Exists, Finally, Query


def chain(n: int) -> Net:
    """``c`` counts up to ``n`` (one transition), ``flag`` set on the side."""
    b = NetBuilder("chain")
    b.place("c", 0, n)
    b.place("go", 1)
    b.place("flag", 0)
    b.transition("INC", {}, {"c": 1})
    b.transition("SET", {"go": 1}, {"flag": 1})
    return b.build()


def q(net: Net, text: str, qid: str | None = None) -> Query:
    return parse_query(text, net, query_id=qid)


def test_reachability_witness_is_shortest_and_replays() -> None:
    net = chain(50)
    (r,) = check_queries(net, [q(net, "EF (c == 3 and flag == 1)")])
    assert r.status == "holds" and len(r.witness or []) == 4
    assert list(replay(net, r.witness or [])[-1]) == [3, 0, 1]
    plain = QueryOptions(structural=False)  # the structural reductions may pre-fire SET
    (r,) = check_queries(net, [q(net, "AG c <= 49")], plain)
    assert r.status == "violated" and r.witness == ["INC"] * 50
    (r,) = check_queries(net, [q(net, "AG c <= 49")])
    assert r.status == "violated" and replay(net, r.witness or [])[-1][0] == 50
    (r,) = check_queries(net, [q(net, "AG c <= 50")])
    assert r.status == "holds" and r.witness is None


def test_on_the_fly_stops_at_the_first_level_that_decides() -> None:
    b = NetBuilder("grid")
    for p in ("x", "y", "z"):
        b.place(p, 0, 60)
        b.transition(f"INC_{p}", {}, {p: 1})
    net = b.build()  # 61**3 = 226,981 markings
    cn = compile_net(net)
    goal = ReachGoal(
        Atom(Compare(((0, 1), (1, 1)), ">=", 4)), AtomContext(cn, starts_of(abstract(net)))
    )
    ss = search(cn, [goal])
    assert goal.first is not None and len(ss.path(goal.first)) == 4
    assert not ss.complete and ss.n_states < 20_000


def test_upper_bounds_structural_and_exact() -> None:
    b = NetBuilder("ub")
    for p, m in (("a", 1), ("b", 0), ("c", 1), ("d", 0)):
        b.place(p, m)
    b.transition("T1", {"a": 1}, {"b": 1}, {"d": 1})  # inhibited by d
    b.transition("T2", {"c": 1}, {"d": 1}, {"b": 1})  # inhibited by b
    net = b.build()
    i = {n: k for k, n in enumerate(net.place_names)}
    res = check_queries(
        net,
        [
            Query("ac", None, "bound", (i["a"], i["c"])),  # 2, the initial marking: structural
            Query("bd", None, "bound", (i["b"], i["d"])),  # structural 2, exact 1
        ],
    )
    assert [(r.status, r.value) for r in res] == [("holds", 2), ("holds", 1)]
    assert "STRUCTURAL_BOUNDS" in res[0].techniques
    assert res[1].mcc_line() == "FORMULA bd 1 TECHNIQUES EXPLICIT"


def test_budget_gives_unknown_and_cannot_compute() -> None:
    net = chain(1000)
    res = check_queries(
        net,
        [q(net, "EF (c == 1000 and flag == 0)", "r"), q(net, "AG EF c == 0", "c")],
        QueryOptions(max_states=100),
    )
    assert [r.status for r in res] == ["unknown", "unknown"]
    assert all("budget" in (r.reason or "") for r in res)
    assert res[0].mcc_line() == "FORMULA r CANNOT_COMPUTE"


def timed_net() -> Net:
    b = NetBuilder("timed")
    b.place("idle", 1)
    b.place("busy", 0)
    b.transition("WORK", {"idle": 1}, {"busy": 1})
    b.transition("DONE", {"busy": 1}, {"idle": 1}, timing=Timing(TimingKind.FIXED, 2))
    return b.build()


def test_timed_net_keeps_only_the_answers_that_carry_over() -> None:
    net = timed_net()
    texts = [
        "AG idle + busy <= 1",  # holds on the abstraction: holds
        "EF (idle == 0 and busy == 0)",  # a candidate only (DONE in progress)
        "EF busy == 2",  # unreachable on the abstraction: violated
        "AG busy == 0",  # violated on the abstraction: a candidate only
        "AF busy == 1",  # not a nesting of invariants: unknown
    ]
    res = check_queries(net, [q(net, t) for t in texts])
    assert [r.status for r in res] == ["holds", "unknown", "violated", "unknown", "unknown"]
    assert res[1].witness == ["WORK", "DONE:start"] and "may exclude" in (res[1].reason or "")
    assert "does not carry over" in (res[4].reason or "")
    (u,) = check_queries(net, [q(net, "AF busy == 1")], QueryOptions(untimed=True))
    assert u.status == "holds"


def test_ltl_query_lasso_replays() -> None:
    net = timed_net()
    (r,) = check_queries(net, [q(net, "G F idle == 0")], QueryOptions(untimed=True))
    assert r.status == "holds"
    (r,) = check_queries(net, [q(net, "F G idle == 1")], QueryOptions(untimed=True))
    assert r.status == "violated" and r.loop is not None and r.witness
    replay(net, r.witness, untimed=True)


PNL = """net N {
    place idle = 1, busy;
    transition WORK: idle -> busy;
    transition DONE: busy -> idle;
    property home: ctl AG EF idle == 1;
    property turns: ltl G (busy > 0 -> F idle > 0);
    property never: ctl EF busy == 2;
}
"""


def test_cli_queries_formats_and_exit_codes(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    m = tmp_path / "n.pnl"
    m.write_text(PNL)
    assert main(["verify", str(m), "--query", "AG EF idle == 1", "--query", "EG idle == 1"]) == 1
    out = capsys.readouterr().out
    assert "query AG EF idle == 1\n  formula A G E F idle == 1\n  holds" in out
    assert main(["verify", str(m), "--query", "EF busy == 1", "--format", "json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    (qj,) = doc["queries"]
    assert {"id", "formula", "logic", "status", "value", "witness", "reason"} <= set(qj)
    assert qj["status"] == "holds" and qj["witness"] == ["WORK"]
    assert main(["verify", str(m), "--replay", ",".join(qj["witness"])]) == 0
    capsys.readouterr()
    assert main(["verify", str(m), "--format", "mcc"]) == 1  # the model's properties
    lines = capsys.readouterr().out.splitlines()
    assert lines == [
        "FORMULA home TRUE TECHNIQUES EXPLICIT CTL_FIXPOINT",
        "FORMULA turns TRUE TECHNIQUES EXPLICIT LTL_BUCHI",
        "FORMULA never FALSE TECHNIQUES EXPLICIT ON_THE_FLY",
    ]
    assert main(["verify", str(m), "--query", "AG nope == 1"]) == 2
    assert "unknown place 'nope'" in capsys.readouterr().err
    assert main(["verify", str(m), "--query", "EF busy == 1", "--max-states", "1"]) == 3


def test_cli_mcc_file_matches_oracle(corpus: Path, capsys: pytest.CaptureFixture[str]) -> None:
    d = corpus / "mcc" / "ResAllocation-PT-R002C002"
    model, props = str(d / "model.pnml"), str(d / "UpperBounds.xml")
    assert main(["verify", model, "--queries", props, "--format", "mcc"]) == 0
    got = {}
    for line in capsys.readouterr().out.splitlines():
        parts = line.split()
        got[parts[1].replace("-2025-", "-").replace("-2024-", "-")] = int(parts[2])
    oracle = read_oracle(oracle_path(d, "UpperBounds"))
    assert len(got) == 16 and all(oracle[k] == v for k, v in got.items())
    bad = Path(d.parent.parent) / "does-not-exist.xml"
    assert main(["verify", model, "--queries", str(bad)]) == 2


def test_pnl_ctl_and_ltl_properties_in_the_report() -> None:
    net = pnl.loads(PNL)
    v = {n: x.status for n, _, x in verify(net).properties}
    assert v == {"home": "holds", "turns": "holds", "never": "violated"}


def test_exists_finally_on_state_formula_at_initial() -> None:
    net = chain(3)
    f = Exists(Finally(Atom(Compare(((0, 1),), "==", 0))))
    (r,) = check_queries(net, [Query("z", f, "ctl")])
    assert r.status == "holds" and r.witness == []


def test_state_formula_is_decided_at_the_initial_marking() -> None:
    net = chain(10**6)  # far too many markings to explore
    res = check_queries(net, [q(net, "c == 0 and not deadlock"), q(net, "flag == 1")])
    assert [(r.status, r.techniques) for r in res] == [
        ("holds", ("INITIAL_STATE",)),
        ("violated", ("INITIAL_STATE",)),
    ]
