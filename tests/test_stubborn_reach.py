"""Reachability-preserving stubborn sets (:mod:`pnl.compiler.analysis.stubborn_reach`).

A target is reachable in the reduced space exactly when a marking of the full reachability
set (the plain search on :mod:`pnl.firing`) satisfies it, and the reduced witness replays
on the net to such a marking: on random nets with weights, inhibitor and read arcs and
capacities, with random targets (linear atoms of every comparison, ``fireable``,
``deadlock``, under ``not``/``and``/``or``), one goal at a time and several at once; then
the query engine with and without the reduction, on the corpus and the robot models.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from builders import reference_space, untimed_nets
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pnl import load, loads
from pnl.compiler.analysis.atoms import AtomContext
from pnl.compiler.analysis.query import QueryOptions, check_queries
from pnl.compiler.analysis.reach import ReachGoal
from pnl.compiler.analysis.statespace import compile_net
from pnl.compiler.analysis.stubborn_reach import ReachStubborn, search_reduced
from pnl.firing import capacities, fire, is_enabled
from pnl.formula import parse_query
from pnl.ir import Compare, Net
from pnl.temporal import And, Atom, Deadlock, Fireable, Formula, Not, Or

OPS = ["==", "!=", "<", "<=", ">", ">="]


@st.composite
def targets(draw: st.DrawFn, net: Net, depth: int = 2) -> Formula:
    n_p, n_t = len(net.places), len(net.transitions)
    kind = draw(st.sampled_from(["lin", "lin", "lin", "fire", "dead"] + ["op"] * (depth > 0)))
    if kind == "lin":
        ps = draw(st.lists(st.integers(0, n_p - 1), min_size=1, max_size=2, unique=True))
        terms = tuple(sorted((p, draw(st.sampled_from([1, 1, 2, -1]))) for p in ps))
        return Atom(Compare(terms, draw(st.sampled_from(OPS)), draw(st.integers(0, 4))))
    if kind == "fire":
        return Fireable((draw(st.integers(0, n_t - 1)),))
    if kind == "dead":
        return Deadlock()
    op = draw(st.sampled_from(["not", "and", "or"]))
    if op == "not":
        return Not(draw(targets(net, depth - 1)))
    items = tuple(draw(st.lists(targets(net, depth - 1), min_size=2, max_size=3)))
    return And(items) if op == "and" else Or(items)


def _replay(net: Net, steps: list[int]) -> tuple[int, ...]:
    caps = capacities(net)
    m = net.initial_marking()
    for t in steps:
        tr = net.transitions[t]
        assert is_enabled(tr, m, caps), f"{tr.name} is not enabled in {m}"
        m = fire(tr, m)
    return m


def _check(net: Net, fs: list[Formula]) -> None:
    ref = reference_space(net, limit=3000)
    if ref is None:
        return
    space = sorted(ref[0])
    cn = compile_net(net)
    ctx = AtomContext(cn, {t: (t,) for t in range(len(net.transitions))})
    rows = np.array(space, dtype=np.int64).reshape(len(space), len(net.places))
    goals = [ReachGoal(f, ctx) for f in fs]
    ss = search_reduced(cn, goals)
    for f, g in zip(fs, goals, strict=True):
        expected = bool(ctx.evaluate(f, rows).any())
        assert g.decided == expected or ss.complete, "stopped before every goal was decided"
        assert (g.first is not None) == expected, f
        if g.first is not None:
            end = _replay(net, ss.path(g.first))
            got = ctx.evaluate(f, np.array([end], dtype=np.int64))
            assert bool(got[0]), (f, end)
    # every marking the reduced search stored is reachable
    stored = {tuple(int(v) for v in r) for r in ss.rows(np.arange(ss.n_states))}
    assert stored <= ref[0]


@settings(max_examples=400, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.data())
def test_one_target_is_reached_exactly_when_it_is_reachable(data: st.DataObject) -> None:
    net = data.draw(untimed_nets(capacities=True, max_places=5, max_transitions=6))
    _check(net, [data.draw(targets(net))])


@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.data())
def test_several_targets_at_once(data: st.DataObject) -> None:
    net = data.draw(untimed_nets(capacities=True, max_places=5, max_transitions=6))
    _check(net, data.draw(st.lists(targets(net), min_size=2, max_size=4)))


def test_independent_progress_is_explored_in_one_order() -> None:
    """Ten independent counters, the target on one of them: the reduced search fires only
    the transitions that raise that counter (11 markings instead of 2^10)."""
    from pnl.build import NetBuilder

    b = NetBuilder("n")
    for i in range(10):
        b.place(f"a{i}", 1)
        b.place(f"b{i}")
        b.transition(f"t{i}", pre={f"a{i}": 1}, post={f"b{i}": 1})
    net = b.build()
    cn = compile_net(net)
    ctx = AtomContext(cn, {})
    never = ReachGoal(Atom(Compare(((1, 1), (3, 1)), "==", 3)), ctx)
    ss = search_reduced(cn, [never])
    assert ss.complete and never.first is None and ss.n_states == 4


def test_the_cache_follows_the_goals_still_open() -> None:
    net = loads("net n { place A = 1, B; transition T: A -> B; transition U: B -> A; }")
    cn = compile_net(net)
    ctx = AtomContext(cn, {})
    g1 = ReachGoal(Atom(Compare(((1, 1),), "==", 1)), ctx)
    g2 = ReachGoal(Atom(Compare(((0, 1),), "==", 2)), ctx)
    sb = ReachStubborn(cn, [g1, g2])
    assert sb.active == (0, 1)
    g1.decided = True
    sb.signature(np.zeros((1, 2), dtype=np.int64))
    assert sb.active == (1,) and not sb.cache


def test_the_engine_searches_the_reduced_space_past_the_plain_budget() -> None:
    """2^12 markings, a budget of 100: the plain search cannot decide ``A G`` (nor the
    first look), the reduced space (4 markings) proves it; an ``E F`` with a witness deep in
    the plain order is found on it too, and the witness replays."""
    from pnl.build import NetBuilder

    b = NetBuilder("n")
    for i in range(12):
        b.place(f"a{i}", 1)
        b.place(f"b{i}")
        b.transition(f"t{i}", pre={f"a{i}": 1}, post={f"b{i}": 1})
    net = b.build()
    small = QueryOptions(max_states=100, state_equation=False, structural=False)
    queries = [parse_query("AG b0 + b1 <= 2", net), parse_query("EF b5 + b9 + b11 == 3", net)]
    plain = check_queries(net, queries, replace(small, reduction=False))
    assert [r.status for r in plain] == ["unknown", "unknown"]
    red = check_queries(net, queries, small)
    assert [r.status for r in red] == ["holds", "holds"]
    assert all("STUBBORN_SETS" in r.techniques for r in red)
    end = _replay(net, [net.transition_index(n) for n in red[1].witness or []])
    assert end[11] + end[19] + end[23] == 3


# ---------------------------------------------------------------- through verify


def _with_properties(net: Net, seed: int) -> Net:
    """``net`` with two random invariant/reachable/bound properties on its places."""
    import random

    from pnl.ir import NO_SPAN, Property, PropertyKind

    rnd = random.Random(seed)
    props = []
    for i in range(2):
        p = rnd.sample(range(len(net.places)), min(2, len(net.places)))
        kind = rnd.choice([PropertyKind.INVARIANT, PropertyKind.REACHABLE, PropertyKind.BOUND])
        op = "<=" if kind is PropertyKind.BOUND else rnd.choice(OPS)
        pred = Compare(tuple(sorted((q, 1) for q in p)), op, rnd.randint(0, 3))
        props.append(Property(f"prop{i}", kind, pred, NO_SPAN))
    return replace(net, properties=tuple(props))


@pytest.mark.parametrize("untimed", [False, True])
def test_safety_only_gives_the_verdicts_of_the_full_space(untimed: bool) -> None:
    """Timed, guarded, host-connected random models: deadlock freedom and every property
    answered on reduced spaces equal the answers on the full space; witnesses replay."""
    from builders import random_model

    from pnl.compiler.analysis.verify import Options, replay, verify

    compared = 0
    for seed in range(60):
        net = _with_properties(random_model(seed), seed)
        base = Options(max_states=5_000, liveness=False, untimed=untimed)
        full = verify(net, replace(base, reduction=False))
        if not full.space.complete:
            continue
        red = verify(net, replace(base, safety_only=True))
        assert red.states is None and not red.full
        assert red.deadlock_free.status == full.deadlock_free.status, seed
        for (n, _, f), (_, _, r) in zip(full.properties, red.properties, strict=True):
            assert r.status == f.status, (seed, n, f, r)
            if r.witness is not None:
                replay(net, r.witness, untimed=untimed)
        if red.bounded.status != "unknown":
            assert red.bounded.status == full.bounded.status, seed
        compared += 1
    assert compared > 30


def test_robot3_safety_on_a_few_percent_of_the_markings() -> None:
    """Deadlock freedom and the three declared properties of Robot 3 (whose full space has
    2,818,008 markings) with at most 5 % of them stored in all."""
    from pnl.compiler.analysis.verify import Options, verify

    r = verify(load("models/dual_arm/robot3.pnl"), Options(safety_only=True))
    assert [v.status for _, _, v in r.properties] == ["holds"] * 4
    assert r.deadlock_free.status == "holds" and r.states is None
    stored = r.reduction_json()["stored"]
    assert stored is not None and stored <= 0.05 * 2_818_008
    assert r.exit_code() == 0 and "stubborn-deadlock" in r.applied
    assert r.bounded.status == "holds"  # the arms' places by inductive invariants


def test_cli_safety_only(capsys: pytest.CaptureFixture[str]) -> None:
    import json

    from pnl.cli import main

    assert main(["verify", "models/dual_arm/robot2.pnl", "--safety-only", "--format", "json"]) == 0
    j = json.loads(capsys.readouterr().out)
    assert j["states"] is None and j["reduction"]["stored"] > 0
    assert {p["status"] for p in j["properties"]} == {"holds"}
    assert main(["verify", "models/dual_arm/robot2.pnl", "--safety-only", "--no-reduction"]) == 2
    assert main(["verify", "models/dual_arm/robot2.pnl", "--safety-only", "--deadlock-only"]) == 2
