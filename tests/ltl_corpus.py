"""Helpers for the LTL oracle test and bench: a corpus model's state space and its
LTLCardinality queries with the contest's answers."""

from __future__ import annotations

from pathlib import Path

from pnl.compiler.analysis.abstraction import abstract
from pnl.compiler.analysis.invariants import invariants
from pnl.compiler.analysis.statespace import Budget, StateSpace, compile_net, explore
from pnl.compiler.formats.mcc_oracle import oracle_path, read_oracle
from pnl.compiler.formats.mcc_xml import read_labelled_properties
from pnl.compiler.formats.pnml_read import read_pnml_ids
from pnl.temporal import Query


def model_space(model_dir: Path, max_states: int = 3_000_000) -> StateSpace:
    """The reachability graph (edges kept) of ``model_dir/model.pnml``, explored as
    ``pnl.compiler.analysis.verify`` does (abstraction, P-semiflow bounds for the packing)."""
    net, _ = read_pnml_ids(str(model_dir / "model.pnml"))
    a = abstract(net)
    sb = invariants(a.net, timeout=2.0).structural_bounds(a.net)
    cn = compile_net(a.net, a.uncapped, bounds=[sb.get(p) for p in range(len(a.net.places))])
    return explore(cn, Budget(max_states=max_states, keep_edges=True))


def ltl_queries(model_dir: Path) -> list[tuple[str, Query, bool]]:
    """(oracle label, query, the contest's answer) for every LTLCardinality formula."""
    net, ids = read_pnml_ids(str(model_dir / "model.pnml"))
    answers = read_oracle(oracle_path(model_dir, "LTLCardinality"))
    out = []
    for label, q in read_labelled_properties(model_dir / "LTLCardinality.xml", net, ids):
        expected = answers[label]
        assert isinstance(expected, bool)
        out.append((label, q, expected))
    return out
