"""pnlc verify against published answers for nets nobody here wrote (tests/corpus/).

MCC models: reachable markings, edges, deadlock verdict, token maxima, OneSafe,
QuasiLiveness, Liveness, StableMarking from ``mcc/ANSWERS.tsv``.  TAPAAL nets: states, edges,
bounds and dead markings from ``tapaal/ANSWERS.tsv``; the unbounded ones must be proved
unbounded.  The large tier (about 2 million states: Kanban-PT-00005, Railroad-PT-010,
SharedMemory-PT-000010) is left to ``bench/bench_verify.py``.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest
from conftest import CORPUS

from pnl.cli import main
from pnl.compiler.analysis.verify import Options, replay, verify
from pnl.compiler.formats.pnml_read import load_pnml

ROOT = Path(__file__).resolve().parent.parent

LARGE = {"Kanban-PT-00005", "Railroad-PT-010", "SharedMemory-PT-000010"}


def _rows(path: Path) -> list[dict[str, str]]:
    if not path.is_file():
        return []
    with path.open() as fh:
        return list(csv.DictReader(fh, delimiter="\t"))


MCC = [r for r in _rows(CORPUS / "mcc" / "ANSWERS.tsv") if r["model"] not in LARGE]
TAPAAL = _rows(CORPUS / "tapaal" / "ANSWERS.tsv")


@pytest.mark.slow
@pytest.mark.parametrize("row", MCC, ids=[r["model"] for r in MCC])
def test_mcc_published_answers(row: dict[str, str]) -> None:
    net = load_pnml(str(CORPUS / "mcc" / row["model"] / "model.pnml"))
    assert len(net.places) == int(row["places"])
    assert len(net.transitions) == int(row["transitions"])
    r = verify(net, Options(max_states=500_000, max_stored_edges=5_000_000))
    assert r.states == int(row["states"])
    assert r.edges == int(row["rg_edges"])
    assert max(v for v in r.bounds.values() if v is not None) == int(row["max_tokens_in_place"])
    per_marking = int(r.space.markings.astype("int64").sum(axis=1).max())
    assert per_marking == int(row["max_tokens_per_marking"])
    deadlock = row["ReachabilityDeadlock"] == "TRUE"
    assert r.deadlock_free.status == ("violated" if deadlock else "holds")
    assert r.deadlock_free.extra["dead_markings"] == int(row["n_deadlock_markings(ours)"])
    if deadlock:  # the witness is a real run to a dead marking
        m = replay(net, r.deadlock_free.witness or [])[-1]
        assert not any(r.space.net.enabled(t, m) for t in range(len(net.transitions)))
    assert (max(r.bounds.values()) <= 1) == (row["OneSafe"] == "TRUE")  # type: ignore[operator]
    assert (r.quasi_live.status == "holds") == (row["QuasiLiveness"] == "TRUE")
    assert (r.live.status == "holds") == (row["Liveness"] == "TRUE")
    mk = r.space.markings
    stable = bool((mk.min(axis=0) == mk.max(axis=0)).any())
    assert stable == (row["StableMarking"] == "TRUE")


BOUNDED = [r for r in TAPAAL if r["folder"] == "verified"]
UNBOUNDED = [r for r in TAPAAL if r["folder"] == "unbounded"]


@pytest.mark.parametrize("row", BOUNDED, ids=[r["net"] for r in BOUNDED])
def test_tapaal_bounded(row: dict[str, str]) -> None:
    net = load_pnml(str(CORPUS / "tapaal" / "verified" / row["net"] / "model.pnml"))
    assert net.has_inhibitors == (row["inhibitor_arcs"] == "True")
    r = verify(net)
    assert r.states == int(row["states"])
    assert r.edges == int(row["rg_edges"])
    assert max(v for v in r.bounds.values() if v is not None) == int(row["max_in_place"])
    assert r.deadlock_free.extra["dead_markings"] == int(row["deadlock_markings"])


@pytest.mark.parametrize("row", UNBOUNDED, ids=[r["net"] for r in UNBOUNDED])
def test_tapaal_unbounded(row: dict[str, str]) -> None:
    net = load_pnml(str(CORPUS / "tapaal" / "unbounded" / row["net"] / "model.pnml"))
    r = verify(net, Options(max_states=5_000))
    assert r.bounded.status == "violated"
    pump = r.bounded.extra["pump"]
    # the pump really pumps: prefix, then the cycle three times, strictly increasing
    seen = replay(net, pump["prefix"])
    start = seen[-1]
    ms = [start]
    for _ in range(3):
        ms.append(replay(net, pump["prefix"] + pump["cycle"] * len(ms))[-1])
    names = net.place_names
    for p in pump["places"]:
        i = names.index(p)
        assert ms[0][i] < ms[1][i] < ms[2][i] < ms[3][i]
    assert r.states is None and not r.space.complete


def test_corpus_cli_json_contract() -> None:
    path = CORPUS / "mcc" / "Philosophers-PT-000005" / "model.pnml"
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(["verify", str(path), "--format", "json"])
    j = json.loads(buf.getvalue())
    assert code == 1  # deadlock
    assert (j["states"], j["edges"], j["complete"]) == (243, 945, True)
    assert j["bounded"]["status"] == "holds" and j["bounded"]["bounds"]["Fork_1"] == 1
    assert j["deadlock_free"]["status"] == "violated"
    assert len(j["deadlock_free"]["witness"]) == 5
    assert j["live"]["status"] == "violated"
    assert j["properties"] == []


def test_other_dialects_agree() -> None:
    """cc2 from APT in LoLA's and PIPE's PNML: the same net, the same state space."""
    lola = load_pnml(str(CORPUS / "apt" / "crashkurs-cc2-net.lola.pnml"))
    pipe = load_pnml(str(CORPUS / "apt" / "crashkurs-cc2-net.pipe.pnml"))
    a, b = verify(lola), verify(pipe)
    assert a.states == b.states and a.states is not None
    assert a.edges == b.edges
    assert sorted(lola.place_names) == sorted(pipe.place_names)


def test_empty_and_unmarked_nets() -> None:
    empty = load_pnml(str(CORPUS / "apt" / "empty-net.pnml"))
    assert len(empty.places) == 0
    r = verify(empty)
    assert r.states == 1 and r.deadlock_free.status == "violated"
    piscine = load_pnml(str(CORPUS / "apt" / "Piscine.pnml"))  # parse only
    assert len(piscine.places) > 0


def test_pm4py_workflow_final_marking() -> None:
    net = load_pnml(str(CORPUS / "pm4py" / "running-example.pnml"))
    assert len(net.finals) == 1 and len(net.places) == 9
    r = verify(net)
    # the only dead marking is the declared final one: no deadlock
    assert r.deadlock_free.status == "holds"
    assert r.deadlock_free.extra["final_dead_markings"] == 1


def _meddly_counts() -> dict[int, int]:
    path = CORPUS / "meddly" / "kanban_meddly_expected.txt"
    out: dict[int, int] = {}
    for line in path.read_text().splitlines():
        parts = [x.strip() for x in line.split(":")]
        if len(parts) == 2 and parts[0].isdigit() and parts[1].isdigit():
            out[int(parts[0])] = int(parts[1])
    return out


def test_mist_kanban_is_meddly_n1() -> None:
    net = load_pnml(str(CORPUS / "coverability" / "mist_PN_kanban" / "model.pnml"))
    r = verify(net)
    assert r.states == _meddly_counts()[1] == 160
    assert r.edges == 616
    assert r.bounded.status == "holds" and r.deadlock_free.status == "holds"


@pytest.mark.parametrize("n, edges", [(3, 446_400), (4, 3_979_850)])
def test_kanban_n_pools(n: int, edges: int) -> None:
    """The MCC Kanban model with its four pool places set to N (corpus README)."""
    import dataclasses

    from pnl.compiler.analysis.invariants import invariants
    from pnl.compiler.analysis.statespace import Budget, compile_net, explore

    net = load_pnml(str(CORPUS / "mcc" / "Kanban-PT-00005" / "model.pnml"))
    places = tuple(dataclasses.replace(p, initial=n if p.initial else 0) for p in net.places)
    net = dataclasses.replace(net, places=places)
    assert sum(1 for p in net.places if p.initial) == 4
    sb = invariants(net).structural_bounds(net)
    cn = compile_net(net, bounds=[sb.get(p) for p in range(len(net.places))])
    ss = explore(cn, Budget(keep_edges=False))
    assert ss.complete
    assert ss.n_states == _meddly_counts()[n]
    assert ss.n_edges == edges
    assert ss.dead.size == 0
