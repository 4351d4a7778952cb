"""Structural reductions under the query engine: the contest's answers on the reduced nets.

Every ReachabilityCardinality, ReachabilityFireability, UpperBounds and CTLCardinality
formula of the MCC corpus models with fewer than 10,000 markings, and every TAPAAL test query
(inhibitor arcs, weights), asked of the net that
:func:`pnl.compiler.analysis.reduce.reduce_for_query`
made for it: the answer must be the oracle's, and a witness, lifted, must replay on the
original net (for a reachability query, ending in a marking that decides it there too).
"""

from __future__ import annotations

import csv
import re
from pathlib import Path

import pytest
from conftest import CORPUS

from pnl.compiler.analysis.predicates import holds_on
from pnl.compiler.analysis.query import QueryResult, check_queries
from pnl.compiler.analysis.reduce import reduce_for_query
from pnl.compiler.analysis.statespace import Budget, compile_net, explore
from pnl.compiler.formats.mcc_oracle import oracle_path, read_oracle
from pnl.compiler.formats.mcc_xml import read_labelled_properties, read_properties
from pnl.compiler.formats.pnml_read import load_pnml, read_pnml_ids
from pnl.firing import enabled_transitions, replay
from pnl.ir import Net
from pnl.temporal import Atom, Deadlock, Fireable, Formula, Not, Query, reachability

EXAMS = ["ReachabilityCardinality", "ReachabilityFireability", "UpperBounds", "CTLCardinality"]


def _small_models() -> list[str]:
    with (CORPUS / "mcc" / "ANSWERS.tsv").open(encoding="utf-8") as f:
        rows = list(csv.DictReader(f, delimiter="\t"))
    return sorted(r["model"] for r in rows if int(r["states"]) < 10_000)


def state_value(net: Net, f: Formula, m: tuple[int, ...]) -> bool:
    """A state formula in one marking of ``net``."""
    import numpy as np

    from pnl.temporal import And, Const, Or

    if isinstance(f, Atom):
        return bool(holds_on(f.pred, np.array([m]))[0])
    if isinstance(f, Fireable):
        on = set(enabled_transitions(net, m))
        return any(t in on for t in f.transitions)
    if isinstance(f, Deadlock):
        return not enabled_transitions(net, m)
    if isinstance(f, Const):
        return f.value
    if isinstance(f, Not):
        return not state_value(net, f.item, m)
    assert isinstance(f, And | Or)
    values = [state_value(net, g, m) for g in f.items]
    return all(values) if isinstance(f, And) else any(values)


def answer(net: Net, q: Query) -> tuple[QueryResult, str]:
    """The engine's answer on the reduced net, checked witness, and the reduction's summary."""
    r = reduce_for_query(net, q)
    (res,) = check_queries(r.net, [r.translate_query(q)])
    if res.witness is not None:
        m = replay(net, r.lift(res.witness))[-1]  # raises if a step is not enabled
        reach = reachability(q.formula) if q.formula is not None else None
        if reach is not None and res.loop is None:
            kind, p = reach
            assert state_value(net, p, m) == (kind == "EF"), (q.id, res.formula)
    return res, r.summary()


@pytest.mark.slow
@pytest.mark.parametrize("model", _small_models())
def test_reduced_nets_answer_like_the_oracle(corpus: Path, model: str) -> None:
    d = corpus / "mcc" / model
    net = load_pnml(str(d / "model.pnml"))
    problems: list[str] = []
    for exam in EXAMS:
        path = d / f"{exam}.xml"
        if not path.is_file():
            continue
        oracle = read_oracle(oracle_path(d, exam))
        for label, q in read_labelled_properties(path, net):
            res, summary = answer(net, q)
            got = res.value if q.logic == "bound" else res.status == "holds"
            if res.status == "unknown" or got != oracle.get(label):
                problems.append(
                    f"{label}: {got} ({res.reason}), oracle {oracle.get(label)}; {summary}"
                )
    assert not problems, "\n".join(problems)


def test_the_explorer_on_a_reduced_net(corpus: Path) -> None:
    """A 1-safe net of 169 places with 2,476 reachable markings (a plain BFS on pnl.firing
    counts them) on which ``explore`` raised HashCollision with all three hashes while the
    keys of several words were a plain weighted sum (now each word is mixed first): IBM319
    reduced for its CTLCardinality-15."""
    d = corpus / "mcc" / "IBM319-PT-none"
    net = load_pnml(str(d / "model.pnml"))
    (q,) = [
        q
        for label, q in read_labelled_properties(d / "CTLCardinality.xml", net)
        if label.endswith("-15")
    ]
    r = reduce_for_query(net, q)
    assert (len(r.net.places), len(r.net.transitions)) == (169, 178)
    assert explore(compile_net(r.net), Budget(keep_edges=False)).n_states == 2476


def _tapaal_nets() -> list[str]:
    d = CORPUS / "tapaal" / "verified"
    return sorted(p.name for p in d.iterdir() if (p / "query.xml").is_file())


@pytest.mark.parametrize("name", _tapaal_nets())
def test_tapaal_queries_on_reduced_nets(corpus: Path, name: str) -> None:
    d = corpus / "tapaal" / "verified" / name
    (model,) = [p for p in d.iterdir() if p.suffix in (".pnml", ".xml") and p.name != "query.xml"]
    net, ids = read_pnml_ids(str(model))
    wrong = []
    for q in read_properties(d / "query.xml", net, ids):
        res, summary = answer(net, q)
        m = re.search(r"\.(TRUE|FALSE)\b", q.id)
        assert m is not None, q.id
        if res.status != ("holds" if m[1] == "TRUE" else "violated"):
            wrong.append(f"{q.id}: {res.status} ({res.reason}): {res.formula}; {summary}")
    assert not wrong, "\n".join(wrong)
