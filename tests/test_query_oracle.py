"""The query engine on the MCC corpus against the contest's answers.

Every formula of ReachabilityCardinality, ReachabilityFireability, UpperBounds and
CTLCardinality of the corpus models with fewer than 10,000 reachable markings (the corpus's
``ANSWERS.tsv``) must be answered (no ``unknown``) and agree with the oracle; a wrong answer
fails the test; so must every TAPAAL test query of the corpus.  Both run three ways: the
defaults (on spaces this small the first look of 20,000 markings decides most), every
reduction forced (no first look: the state equation, the structural reductions and the
stubborn sets answer what they can), and no reduction at all.  ``bench/bench_queries.py``
runs every file, large tier included.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from builders import small_mcc_models
from conftest import CORPUS

from pnl.compiler.analysis.query import QueryOptions, check_queries
from pnl.compiler.formats.mcc_oracle import oracle_path, read_oracle
from pnl.compiler.formats.mcc_xml import read_labelled_properties, read_properties
from pnl.compiler.formats.pnml_read import load_pnml, read_pnml_ids

EXAMS = ["ReachabilityCardinality", "ReachabilityFireability", "UpperBounds", "CTLCardinality"]
MAX_STATES = 10_000
MODES = {
    "default": QueryOptions(),
    "reductions": QueryOptions(state_equation_after=0),
    "plain": QueryOptions(reduction=False, state_equation=False),
}


@pytest.mark.slow
@pytest.mark.parametrize("mode", list(MODES))
@pytest.mark.parametrize("model", small_mcc_models(MAX_STATES))
def test_queries_match_oracle(corpus: Path, model: str, mode: str) -> None:
    d = corpus / "mcc" / model
    net = load_pnml(str(d / "model.pnml"))
    problems: list[str] = []
    n = 0
    for exam in EXAMS:
        path = d / f"{exam}.xml"
        if not path.is_file():
            continue
        labelled = read_labelled_properties(path, net)
        oracle = read_oracle(oracle_path(d, exam))
        results = check_queries(net, [q for _, q in labelled], MODES[mode])
        for (label, q), r in zip(labelled, results, strict=True):
            n += 1
            if r.status == "unknown":
                problems.append(f"{label}: unknown ({r.reason})")
                continue
            got = r.value if q.logic == "bound" else r.status == "holds"
            if label not in oracle:
                problems.append(f"{label}: no oracle answer")
            elif got != oracle[label]:
                problems.append(f"{label}: {got}, the contest says {oracle[label]}: {r.formula}")
    assert n > 0
    assert not problems, "\n".join(problems)


def _tapaal_nets() -> list[str]:
    d = CORPUS / "tapaal" / "verified"
    return sorted(p.name for p in d.iterdir() if (p / "query.xml").is_file()) if d.is_dir() else []


@pytest.mark.parametrize("mode", list(MODES))
@pytest.mark.parametrize("name", _tapaal_nets())
def test_tapaal_queries_match_their_expected_answers(corpus: Path, name: str, mode: str) -> None:
    """TAPAAL's CTL and reachability test queries (inhibitor arcs, weights): the expected
    answer is the suffix of each property id (``name.TRUE-k``)."""
    d = corpus / "tapaal" / "verified" / name
    (model,) = [p for p in d.iterdir() if p.suffix in (".pnml", ".xml") and p.name != "query.xml"]
    net, ids = read_pnml_ids(str(model))
    queries = read_properties(d / "query.xml", net, ids)
    wrong = []
    for q, r in zip(queries, check_queries(net, queries, MODES[mode]), strict=True):
        m = re.search(r"\.(TRUE|FALSE)\b", q.id)
        assert m is not None, q.id
        if r.status != ("holds" if m[1] == "TRUE" else "violated"):
            wrong.append(f"{q.id}: {r.status} ({r.reason}): {r.formula}")
    assert queries and not wrong, "\n".join(wrong)
