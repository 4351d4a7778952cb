"""Runs of the public corpus nets against their published answers.

The corpus nets are untimed, so every run takes place in instant 0 and its
firings form an atomic firing sequence.  For each net and a few seeds:

* the sequence replays with :func:`pnl.firing.replay` (the reference rule);
* no marking exceeds the published ``max_tokens_in_place`` /
  ``max_tokens_per_marking`` (and ``OneSafe`` nets stay 1-safe);
* a run that ends dead requires a published reachable deadlock, and a net
  published deadlock-free never ends dead.

The corpus ships with the repository (``tests/corpus/``, see ``tests/corpus_files.py``;
``$PNL_CORPUS`` names another copy).
"""

from __future__ import annotations

import csv
from pathlib import Path

import pytest
from conftest import CORPUS

from pnl.firing import replay
from pnl.ir import Net
from pnl.runtime import MemoryTrace, Simulator

FIRINGS = 1500
MAX_TRANSITIONS = 400  # keeps the kernel set-up of the run bounded (TokenRing-010 is left out)


def _rows(table: Path) -> list[dict[str, str]]:
    if not table.is_file():
        return []
    with table.open(newline="") as fh:
        return list(csv.DictReader(fh, delimiter="\t"))


MCC = [r for r in _rows(CORPUS / "mcc" / "ANSWERS.tsv") if int(r["transitions"]) <= MAX_TRANSITIONS]
TAPAAL = [r for r in _rows(CORPUS / "tapaal" / "ANSWERS.tsv") if r["folder"] == "verified"]


def _load(path: Path) -> Net:
    from pnl.compiler.formats.pnml_read import load_pnml

    if not path.is_file():
        pytest.skip(f"{path} is not in the corpus")
    net: Net = load_pnml(str(path))
    return net


def _check_run(
    net: Net, seed: int, policy: str, max_in_place: int, max_per_marking: int, deadlock: bool
) -> None:
    trace = MemoryTrace()
    sim = Simulator(net, seed=seed, policy=policy, max_firings_per_instant=FIRINGS + 1, trace=trace)
    result = sim.run(max_firings=FIRINGS)
    names = [r["transition"] for r in trace.records if r["event"] == "fire"]
    assert len(names) == result.firings  # untimed: every firing is a zero-time "fire"
    markings = replay(net, names)
    assert markings[-1] == sim.marking
    assert max(max(m) for m in markings) <= max_in_place
    assert max(sum(m) for m in markings) <= max_per_marking
    if result.reason == "quiescent":
        assert deadlock, f"{net.name}: the run died but the net is published deadlock-free"
    else:
        assert result.reason == "max_firings"


@pytest.mark.parametrize("row", MCC, ids=[r["model"] for r in MCC])
def test_mcc_runs_respect_published_answers(row: dict[str, str]) -> None:
    net = _load(CORPUS / "mcc" / row["model"] / "model.pnml")
    deadlock = row["ReachabilityDeadlock"] == "TRUE"
    in_place = int(row["max_tokens_in_place"])
    if row["OneSafe"] == "TRUE":
        assert in_place == 1
    for seed, policy in ((1, "random"), (2, "random"), (0, "order")):
        _check_run(net, seed, policy, in_place, int(row["max_tokens_per_marking"]), deadlock)


@pytest.mark.parametrize("row", TAPAAL, ids=[r["net"] for r in TAPAAL])
def test_tapaal_runs_respect_published_answers(row: dict[str, str]) -> None:
    net = _load(CORPUS / "tapaal" / "verified" / row["net"] / "model.pnml")
    deadlock = int(row["deadlock_markings"]) > 0
    for seed, policy in ((1, "random"), (2, "random"), (0, "order")):
        _check_run(
            net, seed, policy, int(row["max_in_place"]), int(row["max_per_marking"]), deadlock
        )
