"""LTLCardinality of the MCC corpus: every formula of the models with small state spaces
must get the contest's answer (``bench/bench_ltl.py`` runs them all).

The models chosen include several with deadlocks (Eratosthenes, ResAllocation,
DoubleExponent, Angiogenesis, Sudoku, HouseConstruction, NeoElection), where the contest's
semantics (a deadlock repeats forever) decides many answers.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from ltl_corpus import ltl_queries, model_space

from pnl.compiler.analysis.ltl import check_ltl

MODELS = [
    "Eratosthenes-PT-010",
    "ResAllocation-PT-R002C002",
    "ERK-PT-000001",
    "DoubleExponent-PT-001",
    "CircadianClock-PT-000001",
    "Angiogenesis-PT-01",
    "DatabaseWithMutex-PT-02",
    "Sudoku-PT-AN01",
    "CircularTrains-PT-012",
    "RobotManipulation-PT-00001",
    "Philosophers-PT-000005",
    "HouseConstruction-PT-00002",
    "NeoElection-PT-2",
]


@pytest.mark.parametrize("model", MODELS)
def test_ltl_cardinality_matches_oracle(corpus: Path, model: str) -> None:
    d = corpus / "mcc" / model
    ss = model_space(d)
    assert ss.complete
    wrong = []
    for label, q, expected in ltl_queries(d):
        assert q.formula is not None
        r = check_ltl(ss, q.formula)
        assert r.status in ("holds", "violated"), (label, r.reason)
        if (r.status == "holds") != expected:
            wrong.append(f"{label}: {r.status}, the contest says {expected}")
    assert not wrong, "\n".join(wrong)
