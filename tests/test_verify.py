"""Unit tests of the verifier: explorer vs the reference firing rule, abstraction, verdicts."""

from __future__ import annotations

import json
import random

import numpy as np
import pytest
from builders import reference_space, seeded_net, shortest_paths, untimed

import pnl
from pnl.build import NetBuilder
from pnl.cli import main
from pnl.compiler.analysis.abstraction import abstract
from pnl.compiler.analysis.coverability import coverability
from pnl.compiler.analysis.invariants import incidence, invariants
from pnl.compiler.analysis.statespace import Budget, compile_net, explore
from pnl.compiler.analysis.verify import Options, replay, verify
from pnl.ir import Net, Timing, TimingKind

INHIBITOR_NETS = untimed(
    capacities=True,
    max_places=5,
    max_transitions=6,
    max_post_arcs=2,
    max_post_weight=2,
    max_inhibit_weight=3,
)
"""Capacities, weights, inhibitor and read arcs."""


def random_inhibitor_net(seed: int) -> Net:
    return seeded_net(seed, INHIBITOR_NETS, f"i{seed}")


@pytest.mark.parametrize("seed", range(40))
def test_explorer_matches_reference_firing_rule(seed: int) -> None:
    net = random_inhibitor_net(seed)
    # bounded by construction? not always: skip the unbounded ones via a budget
    found = reference_space(net, 3000)
    if found is None:
        pytest.skip("unbounded sample")
    ref, edges, dead = found
    from pnl.compiler.analysis.statespace import VectorExplorer

    both = VectorExplorer(loop_max_transitions=0).explore(compile_net(net), Budget())
    ss = explore(compile_net(net), Budget(max_states=5000), explorer=None)
    assert ss.complete and both.complete
    assert {both.marking(i) for i in range(both.n_states)} == ref
    assert both.n_edges == edges and both.dead.size == dead
    assert {ss.marking(i) for i in range(ss.n_states)} == ref
    assert ss.n_edges == edges
    assert ss.dead.size == dead
    for i in ss.dead.tolist():  # shortest paths replay and end where they claim
        assert replay(net, [ss.net.labels[t] for t in ss.path(i)])[-1] == ss.marking(i)


def test_small_chunks_give_the_same_space() -> None:
    from pnl.compiler.analysis.statespace import VectorExplorer

    net = random_inhibitor_net(3)
    a = explore(compile_net(net))
    b = VectorExplorer(chunk=2).explore(compile_net(net), Budget())
    assert a.n_states == b.n_states and a.n_edges == b.n_edges
    assert np.array_equal(np.sort(a.markings, axis=0), np.sort(b.markings, axis=0))


@pytest.mark.parametrize("seed", range(12))
def test_paths_are_shortest_across_chunks(seed: int) -> None:
    """Chunks that straddle BFS layers must still give shortest firing sequences."""
    from pnl.compiler.analysis.statespace import VectorExplorer

    net = random_inhibitor_net(seed)
    paths = shortest_paths(net, 3000)
    if paths is None:
        pytest.skip("unbounded sample")
    dist = {m: len(p) for m, p in paths.items()}
    for chunk, loop in ((1, 40), (3, 0), (2, 40)):
        ss = VectorExplorer(chunk=chunk, loop_max_transitions=loop).explore(
            compile_net(net), Budget()
        )
        for i in range(ss.n_states):
            assert len(ss.path(i)) == dist[ss.marking(i)]
        assert ss.depth == max(dist.values())


def _chain(n: int) -> Net:
    b = NetBuilder("chain")
    b.place("A", n)
    b.place("B")
    b.transition("T", pre={"A": 1}, post={"B": 1})
    b.transition("U", pre={"B": 1}, post={"A": 1})
    return b.build()


def test_budget_gives_partial_unknown() -> None:
    r = verify(_chain(50), Options(max_states=10))
    assert not r.space.complete and r.states is None
    assert r.space.n_states == 10
    assert "budget" in (r.space.reason or "")
    # structurally bounded by the P-invariant A + B
    assert r.bounded.status == "holds" and r.upper_bounds["A"] == 50
    # deadlock freedom: the state equation has no dead marking (A + B = 50 keeps T or U
    # enabled); without the reductions the budget leaves it open
    assert r.deadlock_free.status == "holds"
    assert "without exploring" in (r.deadlock_free.reason or "")
    plain = verify(_chain(50), Options(max_states=10, reduction=False))
    assert plain.deadlock_free.status == "unknown"


@pytest.mark.parametrize("limit", [3, 4, 100, 7000])
def test_fields_widen_on_demand(limit: int) -> None:
    """A place without a proven bound starts with a 2-bit field and is widened as needed."""
    from pnl.compiler.analysis.statespace import VectorExplorer

    b = NetBuilder("widen")
    b.place("A", 1)
    b.place("B")
    b.place("C", 2)
    b.transition("grow", pre={"A": 1}, post={"A": 1, "B": 7}, inhibit={"B": limit})
    b.transition("move", pre={"B": 1, "C": 1}, post={"C": 1})
    net = b.build()
    found = reference_space(net, 200_000)
    assert found is not None
    ref, edges, dead = found
    for chunk in (16384, 2):
        ss = VectorExplorer(chunk=chunk).explore(compile_net(net), Budget())
        assert ss.complete and {ss.marking(i) for i in range(ss.n_states)} == ref
        assert ss.n_edges == edges and ss.dead.size == dead
        assert int(ss.column(1).max()) == max(m[1] for m in ref)
        if chunk == 2:
            break


def test_memory_budget_gives_partial_unknown() -> None:
    b = NetBuilder("grow")
    b.place("A", 1)
    b.place("B")
    b.transition("T", pre={"A": 1}, post={"A": 1, "B": 1})
    b.transition("U", pre={"B": 2}, post={"A": 1})
    ss = explore(compile_net(b.build()), Budget(max_bytes=100_000))
    assert not ss.complete and "memory budget" in (ss.reason or "")


def test_exact_bounds_and_liveness() -> None:
    r = verify(_chain(3))
    assert r.states == 4 and r.edges == 6
    assert r.bounds == {"A": 3, "B": 3}
    assert r.live.status == "holds" and r.reversible.status == "holds"
    assert r.exit_code() == 0
    g = r.graph()
    assert g.number_of_nodes() == 4 and g.number_of_edges() == 6


def test_tarjan_matches_scipy_or_networkx() -> None:
    import networkx as nx

    from pnl.compiler.analysis.liveness import _tarjan

    rng = random.Random(7)
    for _ in range(20):
        n = rng.randint(1, 40)
        edges = [(rng.randrange(n), rng.randrange(n)) for _ in range(rng.randint(0, 80))]
        src = np.array([e[0] for e in edges], dtype=np.int64)
        dst = np.array([e[1] for e in edges], dtype=np.int64)
        comp = _tarjan(n, src, dst)
        g = nx.DiGraph()
        g.add_nodes_from(range(n))
        g.add_edges_from(edges)
        expected = {frozenset(c) for c in nx.strongly_connected_components(g)}
        got: dict[int, set[int]] = {}
        for v, c in enumerate(comp.tolist()):
            got.setdefault(c, set()).add(v)
        assert {frozenset(c) for c in got.values()} == expected


def test_invariants_are_invariant() -> None:
    for seed in range(20):
        net = random_inhibitor_net(seed)
        inv = invariants(net)
        c = incidence(net)
        for y in inv.p or []:
            assert all(
                sum(y.get(p, 0) * c[p][t] for p in range(len(c))) == 0
                for t in range(len(net.transitions))
            )
            assert all(v > 0 for v in y.values())
        for x in inv.t or []:
            assert all(
                sum(c[p][t] * x.get(t, 0) for t in range(len(net.transitions))) == 0
                for p in range(len(c))
            )


def test_karp_miller_exact_on_inhibitor_free() -> None:
    b = NetBuilder("km")
    b.place("A", 1)
    b.place("B")
    b.place("C", 1)
    b.transition("grow", pre={"A": 1}, post={"A": 1, "B": 1})
    b.transition("stop", pre={"A": 1, "C": 1})
    r = coverability(b.build())
    assert r.complete and r.unbounded == frozenset({1})
    assert r.bounds == {0: 1, 2: 1}


def test_inhibitor_blocks_unsound_pump() -> None:
    # B grows, but an inhibitor on B stops the growth at 3: bounded, no pump allowed
    b = NetBuilder("inh")
    b.place("A", 1)
    b.place("B")
    b.transition("grow", pre={"A": 1}, post={"A": 1, "B": 1}, inhibit={"B": 3})
    net = b.build()
    r = verify(net)
    assert r.bounded.status == "holds" and r.bounds["B"] == 3
    assert r.states == 4


def test_timed_split_is_sound_for_intermediate_states() -> None:
    # A -> B takes 5 ticks: while in progress neither A nor B is marked.
    b = NetBuilder("timed")
    b.place("A", 1)
    b.place("B")
    b.transition("T", pre={"A": 1}, post={"B": 1}, timing=Timing(TimingKind.FIXED, delay=5))
    net = b.build()
    a = abstract(net)
    assert not a.exact and [t.name for t in a.net.transitions] == ["T:start", "T:finish"]
    r = verify(net)
    assert r.states == 3  # A, in progress, B
    assert verify(net, Options(untimed=True)).states == 2


def test_model_properties_from_pnl() -> None:
    src = """
    net M {
        place A = 1, B, C;
        transition T: A -> B;
        transition U: B -> C;
        property safe: invariant A + B + C == 1;
        property cap: bound B <= 0;
        property reach: reachable C == 1;
        property never: reachable A == 2;
        property dl: deadlock_free;
        final done: C == 1;
    }
    """
    net = pnl.loads(src, "m.pnl")
    r = verify(net)
    v = {name: verdict for name, _, verdict in r.properties}
    assert v["safe"].status == "holds"
    assert v["cap"].status == "violated" and v["cap"].witness == ["T"]
    assert v["reach"].status == "holds" and v["reach"].witness == ["T", "U"]
    assert v["never"].status == "violated"
    assert v["dl"].status == "holds"  # the only dead marking is final
    assert r.exit_code() == 1
    step = v["cap"].extra["witness_steps"][0]
    assert step["step"] == "T" and step["origin"].startswith("m.pnl:4:")


def test_inexact_abstraction_reports_unknown_not_violated() -> None:
    src = """
    net M {
        place A = 1, B;
        transition T: A -> B delay 3;
        property never_b: invariant B == 0;
    }
    """
    net = pnl.loads(src, "m.pnl")
    r = verify(net)
    ((_, _, v),) = r.properties
    assert v.status == "unknown" and v.witness == ["T:start", "T:finish"]
    assert replay(net, v.witness)[-1] == (0, 1)
    assert verify(net, Options(untimed=True)).properties[0][2].status == "violated"


def test_cli_json_and_exit_codes(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    ok = tmp_path / "ok.pnl"
    ok.write_text("net N { place A = 1, B; transition T: A -> B; transition U: B -> A; }\n")
    assert main(["verify", str(ok), "--format", "json"]) == 0
    j = json.loads(capsys.readouterr().out)
    for key in ("states", "edges", "complete", "bounded", "deadlock_free", "live", "properties"):
        assert key in j
    assert j["bounded"]["bounds"] == {"A": 1, "B": 1}
    bad = tmp_path / "bad.pnl"
    bad.write_text("net N { place A = 1; transition T: A -> Q; }\n")
    assert main(["verify", str(bad)]) == 2
    assert main(["verify", str(ok), "--max-states", "0"]) == 2
    assert main(["verify", str(ok), "--replay", "T,U,T"]) == 0
    assert main(["verify", str(ok), "--replay", "U"]) == 1
    big = tmp_path / "big.pnl"
    big.write_text("net N { place A = 1, B; transition T: A -> A, B; }\n")
    assert main(["verify", str(big), "--max-states", "50"]) == 1  # unbounded: violated
    capsys.readouterr()


@pytest.mark.parametrize("argv", [[], ["--query", "E F B >= 1"]])
def test_cli_out_of_memory_is_a_usage_error(tmp_path, capsys, monkeypatch, argv) -> None:  # type: ignore[no-untyped-def]
    """The report and the queries alike: a MemoryError becomes exit code 2 and a message."""
    from pnl.commands import verify as command

    def exhausted(*args: object) -> None:
        raise MemoryError

    monkeypatch.setattr(command, "verify", exhausted)
    monkeypatch.setattr(command, "check_queries", exhausted)
    ok = tmp_path / "ok.pnl"
    ok.write_text("net N { place A = 1, B; transition T: A -> B; }\n")
    assert main(["verify", str(ok), *argv]) == 2
    assert "out of memory: lower --max-states" in capsys.readouterr().err
